#pragma once
// The gesture database: one SQLite file holding clusters, their examples (motion data as
// float BLOBs), the examples' skeletons and the stroke metadata. docs/gestures.md has the
// schema. Every write is one transaction (BEGIN IMMEDIATE ... COMMIT): an error or a crash in
// the middle leaves the file as it was. The schema version (PRAGMA user_version) is checked on
// open; a newer version, a file that is not SQLite, or one without the gesture tables gives
// an error naming the file. Version 1 files are read as they are and migrated to version 2
// (one transaction) when opened for writing.
//
// Every change (add, refine, replace, remove, settings) records in a bounded journal, in its
// own transaction, what restores the state before it: undo_last_change() goes back one change
// at a time. A writer waits for another process's write (busy timeout, 5 s by default) and
// then fails with "locked by another process".
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/gesture/cluster.hpp"
#include "deixis/gesture/stroke.hpp"

namespace dx {

constexpr int kGestureSchemaVersion = 2;
// Undo depth: the journal keeps the last this many changes.
constexpr int kGestureJournalLength = 32;
constexpr std::chrono::milliseconds kGestureDbBusyTimeout{5000};

enum class DbOpenMode {
  kReadOnly,   // the file must exist
  kReadWrite,  // the file must exist
  kCreate,     // read-write; creates the file (and the schema) when missing
};

struct ExampleInfo {
  std::string name;
  double stroke_time_s = 0.0;    // in the example's own (source) timing
  double duration_s = 0.0;       // of the source motion
  size_t frame_count = 0;        // of the source motion
  float frame_rate = 30.0f;
  PointingFrame stroke;          // wrist position/rotation, fingertip, direction at the stroke
  int demonstrations = 1;        // how many demonstrations the example averages (refine_example)
};

struct ClusterInfo {
  std::string name;
  std::string gesture;
  Arm arm = Arm::kRight;
  std::string skeleton_name;
  size_t joint_count = 0;
  // Common (aligned) timing.
  float frame_rate = 30.0f;
  size_t frame_count = 0;
  double stroke_time_s = 0.0;
  double duration_s = 0.0;
  PointingOptions pointing;
  std::vector<ExampleInfo> examples;
};

// What add_example stores: the cluster it goes to (created on first use) and the example.
struct ExampleInput {
  std::string cluster;
  std::string gesture = "point";  // must match an existing cluster's
  Arm arm = Arm::kRight;          // must match an existing cluster's
  std::string name;               // unique in the cluster
  std::string skeleton_name;      // e.g. the source file's stem
  const Skeleton* skeleton = nullptr;  // same joint names and parents as the cluster's
  const Motion* motion = nullptr;
  PointingOptions pointing;       // used when the cluster is new; an existing cluster keeps its own
  StrokeOptions stroke;
  // The stroke when it is already known (a demonstrated candidate, found by the segmenter), in
  // the motion's time: detection is skipped; it must lie strictly inside the motion.
  std::optional<double> stroke_time_s;
};

// The merge refine_example stores: `candidate` time-warped piecewise linearly onto the
// example's own timing (start -> stroke -> end, as TimeWarpJob), then averaged frame by frame
// with weight 1 / (demonstrations + 1) for the candidate: joint rotations by slerp on the
// example's hemisphere, root translations linearly. The result has the example's frame rate,
// frame count and stroke time. Fails when a stroke is not strictly inside its motion or the
// joint counts differ.
Result<Motion> merge_demonstration(const Motion& example, double example_stroke_s, int demonstrations,
                                   const Motion& candidate, double candidate_stroke_s);

class GestureDatabase {
 public:
  static Result<GestureDatabase> open(const std::string& path, DbOpenMode mode);
  GestureDatabase(GestureDatabase&&) noexcept;
  GestureDatabase& operator=(GestureDatabase&&) noexcept;
  ~GestureDatabase();

  const std::string& path() const;

  Result<std::vector<ClusterInfo>> list_clusters() const;
  // The whole cluster: skeletons, source motions, the stroke metadata, and the motions
  // time-aligned to the cluster's common timing.
  Result<GestureCluster> load_cluster(std::string_view name) const;

  // Detects the stroke (unless input.stroke_time_s gives it), then stores the example (and the
  // cluster, when new) and the cluster's new common timing in one transaction. A motion
  // without a clear stroke, a skeleton that does not match the cluster's, or a duplicate name
  // is refused with the reason.
  Result<ExampleInfo> add_example(const ExampleInput& input);
  // Merges a demonstration into an example (merge_demonstration): demonstrations + 1, the stroke
  // metadata recomputed at the example's stroke time, the cluster's timing updated; one
  // transaction. `skeleton` is the candidate's (same joints as the cluster's).
  Result<ExampleInfo> refine_example(std::string_view cluster, std::string_view example, const Skeleton& skeleton,
                                     const Motion& candidate, double candidate_stroke_s);
  // Replaces example `example` of cluster input.cluster by the input (stroke detected or
  // given, as add_example); it keeps its place and its name unless input.name names another
  // one that is free. Demonstrations start again at 1. One transaction.
  Result<ExampleInfo> replace_example(std::string_view example, const ExampleInput& input);
  Status remove_example(std::string_view cluster, std::string_view example);
  Status remove_cluster(std::string_view cluster);

  // Per-cluster settings, a JSON object (e.g. segmentation parameters); "{}" when never set.
  // Stored compacted (keys in the given order). A cluster that does not exist is an error.
  Result<std::string> cluster_settings(std::string_view cluster) const;
  Status set_cluster_settings(std::string_view cluster, std::string_view json);

  // Undoes the newest change in the journal (whoever made it) in one transaction and says
  // what it undid: "undid refine of 'ex3' in cluster 'point'". An error when there is none.
  Result<std::string> undo_last_change();
  // The journal, newest first: "refine of 'ex3' in cluster 'point'", ...
  Result<std::vector<std::string>> recent_changes() const;
  // Empties the journal in one transaction: nothing before this can be undone. A database
  // built by a tool and shipped starts so, or a user's first Undo would remove shipped examples.
  Status clear_history();

  // How long a write waits for another connection's write before failing (default
  // kGestureDbBusyTimeout).
  void set_busy_timeout(std::chrono::milliseconds timeout);

  // Rewrites the file compactly (VACUUM): deterministic bytes for the same content.
  Status vacuum();

 private:
  struct Impl;
  explicit GestureDatabase(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dx

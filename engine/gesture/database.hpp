#pragma once
// The gesture database: one SQLite file holding clusters, their examples (motion data as
// float BLOBs), the examples' skeletons and the stroke metadata. docs/gestures.md has the
// schema. Every write is one transaction (BEGIN IMMEDIATE ... COMMIT): an error or a crash in
// the middle leaves the file as it was. The schema version (PRAGMA user_version) is checked on
// open; a newer version, a file that is not SQLite, or one without the gesture tables gives
// an error naming the file.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/gesture/cluster.hpp"
#include "deixis/gesture/stroke.hpp"

namespace dx {

constexpr int kGestureSchemaVersion = 1;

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
};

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

  // Detects the stroke, then stores the example (and the cluster, when new) and the
  // cluster's new common timing in one transaction. A motion without a clear stroke, a
  // skeleton that does not match the cluster's, or a duplicate name is refused with the reason.
  Result<ExampleInfo> add_example(const ExampleInput& input);
  Status remove_example(std::string_view cluster, std::string_view example);
  Status remove_cluster(std::string_view cluster);

  // Rewrites the file compactly (VACUUM): deterministic bytes for the same content.
  Status vacuum();

 private:
  struct Impl;
  explicit GestureDatabase(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dx

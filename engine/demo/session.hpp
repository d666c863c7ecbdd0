#pragma once
// The demonstration session: the paper's loop of "demonstrate, look, store". The mapped
// motion stream goes in (push), the segmenter (segmentation.hpp) cuts it into candidates
// while recording, and commands (the Wii remote's buttons, keys, UI buttons or --auto) turn
// the candidate into gesture-database changes, each one SQLite transaction:
//
//   A      toggle_recording   start / stop recording demonstrations
//   B      play_candidate     show the candidate on the character (the UI plays it)
//   Plus   create             a new example in the cluster from the candidate
//   1      refine             merge the candidate into the example nearest in stroke direction
//   2      replace            replace the selected (or the nearest) example with the candidate
//   Minus  delete             delete the selected example (a second press confirms)
//   Home   discard            drop the candidate
//   Up/Down     previous/next cluster;  Left/Right  previous/next example
//   (no button) undo          the last change (a key and a UI button)
//
// The session is plain state and database calls: no ECS, no device, no window. The runtime's
// demonstration systems feed it, send its feedback to the remote (LEDs by state, a rumble per
// stored change) and reload the synthesis when generation() moves.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/demo/segmentation.hpp"
#include "deixis/gesture/cluster.hpp"
#include "deixis/gesture/database.hpp"

namespace dx::demo {

enum class Command : uint8_t {
  ToggleRecording,
  PlayCandidate,
  Create,
  Refine,
  Replace,
  Delete,
  Discard,
  Undo,
  PreviousCluster,
  NextCluster,
  PreviousExample,
  NextExample,
};
const char* to_string(Command command);           // "toggle_recording", "create", ...
std::optional<Command> parse_command(std::string_view name);
// The paper's remote: the codes of the wiimote plugin's `buttons` channel (wiiuse's
// WIIMOTE_BUTTON_* masks, docs/devices/wiimote.md): A 0x0008, B 0x0004, Plus 0x1000,
// One 0x0002, Two 0x0001, Minus 0x0010, Home 0x0080, Up 0x0800, Down 0x0400, Left 0x0100,
// Right 0x0200. Other codes: nothing.
std::optional<Command> command_for_button(uint32_t code);

// What every accepted segment does by itself (--auto).
enum class AutoAction : uint8_t { None, Create, Refine };
const char* to_string(AutoAction action);
Result<AutoAction> parse_auto_action(std::string_view name);  // none | create | refine

enum class SessionState : uint8_t { Ready, Recording, CandidateWaiting, Error };
const char* to_string(SessionState state);  // ready | recording | candidate | error

// How far a candidate had to be warped onto the cluster's common timing.
struct Alignment {
  double stroke_shift_s = 0;  // candidate stroke time - the cluster's stroke time
  double warp_ratio = 1;      // largest stretch of the two phases (>= 1; 1: no warp)
};

// One segment the session saw, and what became of it (deixis demonstrate --json).
struct SegmentRecord {
  double start_s = 0, stroke_s = 0, end_s = 0;  // seconds since the session began
  bool accepted = false;
  std::string reason;                    // why it was rejected, or why its action failed
  std::string action = "none";           // candidate | create | refine | none
  std::string example;                   // the example it created or refined
  std::optional<Alignment> alignment;    // accepted segments, against the cluster as it was
};

// The cluster's skeleton when the stream is mapped onto another character: every accepted
// segment is carried onto it (by humanoid roles; the app converts through motion.retarget)
// before it is compared with the examples or stored. The candidate the UI plays stays on the
// stream's skeleton.
struct StoredSkeleton {
  std::shared_ptr<const Skeleton> skeleton;
  std::function<Result<Motion>(const Motion&)> convert;
};

struct SessionOptions {
  std::string db_path;                   // created when missing
  std::string cluster = "point";
  std::string gesture = "point";         // for a new cluster
  Arm arm = Arm::kRight;                 // the demonstrated arm
  std::string skeleton_name = "demonstrator";
  AutoAction auto_action = AutoAction::None;
  // Segmentation parameters: given ones are used and stored in the cluster's settings;
  // otherwise the cluster's stored ones, or the defaults.
  std::optional<SegmentationOptions> segmentation;
  double delete_confirm_s = 3.0;         // the second Minus must come within this time
  bool record_at_start = false;          // recording from the first sample (headless --auto)
  std::optional<double> time_origin_s;   // stream time 0 of the records (default: the first sample)
  std::optional<StoredSkeleton> stored_as;  // unset: the stream's skeleton is the cluster's
};

class DemonstrationSession {
 public:
  // Opens (or creates) the database; `skeleton` is the character the stream is mapped onto,
  // and must outlive the session. Errors name the file, the cluster or the missing arm role.
  static Result<std::unique_ptr<DemonstrationSession>> open(const SessionOptions& options, const Skeleton& skeleton);
  ~DemonstrationSession();

  // One sample of the mapped stream (times in seconds, increasing). Segments are cut while
  // recording; accepted ones become the candidate (and, with --auto, a change).
  void push(double time_s, const Pose& pose);
  // Runs a command at stream time `time_s`. Returns what happened in one line (also
  // message()); an error leaves the database as it was and the state at Error until the next
  // successful command.
  Result<std::string> command(Command command, double time_s);

  SessionState state() const;
  const std::string& message() const { return message_; }
  // The last database call that failed (a write refused, the file locked or gone), "" when
  // none did; commands refused before touching the database (no candidate) do not count.
  const std::string& database_error() const { return database_error_; }
  bool recording() const { return recording_; }
  const std::optional<Segment>& candidate() const { return candidate_; }
  std::optional<Alignment> candidate_alignment() const;
  // Moves on every stored change (create, refine, replace, delete, undo): the synthesis
  // reloads the cluster then. stored_changes() counts them (a rumble each).
  uint64_t generation() const { return generation_; }
  const std::vector<SegmentRecord>& records() const { return records_; }

  const std::string& cluster() const { return cluster_; }
  std::vector<std::string> cluster_names() const;
  const std::optional<ClusterInfo>& cluster_info() const { return info_; }
  size_t example_count() const { return info_ ? info_->examples.size() : 0; }
  int selected_example() const { return selected_; }  // -1: none
  std::string selected_example_name() const;
  // The cluster's coverage: each example's stroke direction (unit, model space of the
  // cluster's skeleton), in example order.
  std::vector<glm::vec3> coverage() const;
  // The rest pose's upper-arm joint of the demonstrated arm (model space) and the arm's
  // length: the coverage sphere's centre and radius.
  glm::vec3 shoulder_rest() const;
  float arm_length() const { return rig_.arm_length; }
  const SegmentationOptions& segmentation() const;
  // Changes the segmentation parameters (the UI, --segmentation); stored in the cluster's
  // settings when the cluster exists.
  Status set_segmentation(const SegmentationOptions& options);
  const std::string& db_path() const { return options_.db_path; }

 private:
  DemonstrationSession(SessionOptions options, const Skeleton& skeleton, PointerRig rig, GestureDatabase db);
  Status reload_cluster_info();
  void on_segment(Segment segment);
  Result<std::string> store(Command command, double time_s);
  Result<std::string> create_example();
  Result<std::string> refine_nearest();
  Result<std::string> replace_example();
  Result<std::string> delete_selected(double time_s);
  Result<std::string> select_cluster(int step);
  Result<std::string> select_example(int step);
  int nearest_example(const glm::vec3& direction) const;
  bool carry_to_stored_skeleton(Segment& segment);
  const Skeleton& stored_skeleton() const;
  const Motion& stored_motion() const;       // the candidate on the stored skeleton
  const glm::vec3& stored_direction() const;  // its stroke direction there
  std::string next_example_name() const;
  void stored(const std::string& what);
  Error database_failed(std::string_view what, const std::string& why);

  SessionOptions options_;
  const Skeleton* skeleton_;
  PointerRig rig_;
  GestureDatabase db_;
  std::string cluster_;
  std::optional<ClusterInfo> info_;
  std::unique_ptr<StreamSegmenter> segmenter_;
  double start_time_s_ = -1;
  bool recording_ = false;
  bool error_ = false;
  std::optional<Segment> candidate_;
  std::optional<PointerRig> stored_rig_;  // with options_.stored_as: the cluster skeleton's arm
  Motion stored_motion_;                  // ... and the candidate carried onto it
  PointingFrame stored_stroke_;
  size_t candidate_record_ = 0;   // its index in records_
  int selected_ = -1;
  std::optional<double> delete_armed_at_;
  uint64_t generation_ = 0;
  std::string message_;
  std::string database_error_;
  std::vector<SegmentRecord> records_;
};

}  // namespace dx::demo

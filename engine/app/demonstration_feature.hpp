#pragma once
// Programming by demonstration as systems of the runtime (`deixis run --demonstrate`, and the
// headless `deixis demonstrate`), around a dx::demo::DemonstrationSession:
//   input    demonstration_commands  button presses of any device (the Wii remote's map,
//                                    session.hpp), keys and UI buttons -> session commands;
//                                    the remote's LEDs follow the state, a rumble per change
//   animate  demonstration_capture   the vest-driven pose of the first calibrated character ->
//                                    session.push() (once per new device sample); while the
//                                    candidate plays (B) it replaces that pose, and a second
//                                    copy of the character beside it performs what synthesis
//                                    makes of the candidate's stroke direction (compare_with)
//   present  demonstration_debug     the coverage sphere around the shoulder: one point per
//                                    example's stroke direction, the candidate's in yellow
// plus the "Demonstration" panel. Register it before the pointing feature, so the capture
// sees the vest's pose before a gesture replaces it.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "deixis/app/pointing_session.hpp"
#include "deixis/demo/session.hpp"
#include "deixis/device/device_manager.hpp"
#include "deixis/ecs/world.hpp"
#include "deixis/render/scene.hpp"

namespace dx::app {

// LED patterns per state (the remote's four LEDs, "leds" command) and the rumble per change.
struct DemonstrationFeedback {
  bool enabled = true;
  double rumble_s = 0.2;
};
const char* leds_for(demo::SessionState state);
// One segment as `deixis demonstrate --json` and the run report write it:
// {"start_s", "stroke_s", "end_s", "accepted", "reason", "action", "example"[, "alignment"]}.
nlohmann::ordered_json segment_json(const demo::SegmentRecord& record);  // "1 0 0 0" ready ... "0 0 0 1" error

class DemonstrationFeature {
 public:
  // Adds the systems to `world`; `devices` sends the feedback. Both, and this object, must
  // outlive the world's steps.
  DemonstrationFeature(ecs::World& world, DeviceManager& devices, std::unique_ptr<demo::DemonstrationSession> session,
                       DemonstrationFeedback feedback = {});

  demo::DemonstrationSession& session() { return *session_; }
  const demo::DemonstrationSession& session() const { return *session_; }
  // A command from a key or the panel, run at the next input step.
  void queue(demo::Command command) { queued_.push_back(command); }
  // Called after every stored change (the pointing feature reloads the cluster).
  void on_changed(std::function<void()> callback) { on_changed_ = std::move(callback); }
  // B plays the candidate and, beside it, what `synthesize` makes of a target in the candidate's
  // stroke direction (kComparisonReach from the shoulder), moved with a copy of the character
  // kComparisonOffset to its left: the demonstrator sees at once whether the cluster already
  // points that way. The report's "target" is the candidate's (not moved).
  using Synthesize = std::function<SynthesisPreview(const glm::vec3& target_world, const PointingCharacter& character)>;
  void compare_with(Synthesize synthesize) { synthesize_ = std::move(synthesize); }
  static constexpr float kComparisonReach = 2.0f;   // metres from the shoulder
  static constexpr float kComparisonOffset = 1.0f;  // metres to the character's left
  // Feedback commands sent so far ("leds 1 1 0 0", "rumble 0.2"), for tests and reports.
  const std::vector<std::string>& feedback_log() const { return feedback_log_; }
  // {"state", "message", "cluster", "examples", "recording", "segments": [...], "feedback": [...]
  //  [, "comparison": {"status", "reason", "target"}]}: segments as `deixis demonstrate --json`
  // writes them; comparison: the last B's synthesis (status as the pointing report has it).
  nlohmann::ordered_json report_json() const;
  void draw_panel();
  void draw_debug(render::DebugDraw& debug, const glm::mat4& character_transform) const;

 private:
  void run_commands(ecs::World& world, const ecs::Tick& tick);
  void capture(ecs::World& world, const ecs::Tick& tick);
  void start_comparison(ecs::World& world);
  void play_comparison(ecs::World& world, double t);
  void end_comparison(ecs::World& world);
  void send_feedback();
  void log_feedback(const char* command, const std::string& args);
  void handle_keys();
  void draw_segmentation_editor();

  DeviceManager* devices_;
  std::unique_ptr<demo::DemonstrationSession> session_;
  DemonstrationFeedback feedback_;
  std::vector<demo::Command> queued_;
  std::function<void()> on_changed_;
  int remote_ = -1;                          // device slot whose buttons came last
  std::optional<demo::SessionState> shown_;  // the state the LEDs show
  uint64_t seen_generation_ = 0;
  uint64_t last_sample_ns_ = 0;
  std::optional<double> play_start_s_;       // the candidate plays from this time
  Synthesize synthesize_;
  std::optional<SynthesisPreview> comparison_;  // the last B's synthesis
  glm::vec3 comparison_target_{0.0f};
  ecs::Entity comparison_entity_;            // the copy performing it while the candidate plays
  std::vector<std::string> feedback_log_;
  std::string segmentation_error_;
};

}  // namespace dx::app

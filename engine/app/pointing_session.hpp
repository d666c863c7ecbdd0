#pragma once
// Pointing in `deixis run`: selecting an object makes the trainer perform the gesture
// synthesized by inverse blending towards the object's anchor, through the operation
// "blend.inverse" of the plugin host (engine/ops; "motion.mirror" for the other arm).
// The session loads the gesture cluster once; the runtime's pointing systems
// (pointing_systems.hpp) call it in their phases:
//   select()     input: a new selection -> solve, the motion starts now;
//   pose()       animate: the motion's pose at the current time;
//   draw_debug() present: the cone, finger ray, target marker and hand trajectory (each
//                toggled in the panel);
//   draw_panel() the "Pointing" panel (status, reason, arm, weights, iterations, errors).
// A database that cannot be loaded is not fatal: the app runs and the panel says why.
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "deixis/ops/arm_limits.hpp"
#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/ops/retarget.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "deixis/anim/motion.hpp"
#include "deixis/asset/scenario.hpp"
#include "deixis/render/scene.hpp"

namespace dx::app {

struct PointingOptions {
  std::string db_path;          // resolved path of the gesture database
  std::string cluster = "point";
  bool hold_stroke = false;     // stay in the stroke posture instead of returning to rest
  bool turn = true;             // turn in place towards objects the examples do not cover
  bool gaze = true;             // the head looks at the object around the stroke
  // The character that points (resolved path), "" for the cluster's own skeleton: the cluster is
  // retargeted to it by humanoid roles (motion.retarget, docs/retargeting.md) when it differs.
  std::string character_path;
  std::string humanoid_mapping; // its humanoid mapping file, "" for none
  // Its arm limits for the final IK (the scenario character's `ik_limits`, or --ik-limits);
  // none: the humanoid table.
  std::optional<CharacterArmLimits> ik_limits;
};

// The character that points on a stage (`deixis run`, `deixis render sequence`): `character`
// (a resolved --character path) when given, else `scenario`'s model with its humanoid mapping
// and arm limits (`scenario` may be null); neither: the cluster's own skeleton.
void choose_stage_character(PointingOptions& options, const std::string& character, const Scenario* scenario);
// The help of --ik-limits where a stage's character points (`run`, `render sequence`); the file
// is applied with ops::apply_ik_limits_option after choose_stage_character.
inline constexpr const char* kStageIkLimitsHelp =
    "The pointing character's arm joint limits (JSON: fields that differ from the humanoid table, docs/ik.md; "
    "default: the scenario character's ik_limits, when that character points)";

// A synthesis that is not the session's own (the demonstration's comparison, B): the status as
// PointingState has it, the reason, and the motion (empty unless the solve produced one).
struct SynthesisPreview {
  std::string status;
  std::string reason;
  Motion motion;
};

// The character the session points with.
struct PointingCharacter {
  glm::mat4 transform{1.0f};    // model space -> world
  size_t joint_count = 0;
};

// What the last selection gave; also what `deixis run --report` writes.
struct PointingState {
  std::string status = "none";  // none | unavailable | ok | unreachable | insufficient_examples | error
  std::string reason;
  std::string object;           // selected object's name
  glm::vec3 target_world{0.0f};
  std::optional<ops::BlendOutcome> result;
  const ops::ClusterSource* source = nullptr;
  std::vector<glm::vec3> hand_path_world;  // wrist over the whole motion (trajectory)
  std::optional<double> start_time;        // world time of the motion's first frame
  double played_s = 0.0;                   // motion time at the last update
  ops::Ray drawn_ray_world;                // finger ray of the last drawn pose
  bool drawn = false;
  float posed_yaw_deg = 0.0f;              // body yaw of the last pose() (the turn; + left)
};

class PointingSession {
 public:
  // Loads the cluster (the demonstrated arm) through `host`'s operations; on failure the
  // session stays unavailable and load_error() says why. `host` must outlive the session.
  PointingSession(const PluginHost& host, PointingOptions options);

  const std::string& load_error() const { return load_error_; }
  // The character (PointingOptions::character_path) could not be read or lacks a humanoid role
  // the retargeting needs: load_error() names the file and the role.
  bool character_error() const { return character_error_; }
  // Loads the cluster again (the demonstration changed it): the next selection uses it.
  void reload();
  // The character's arm limits from now on (the next selection solves with them): `run --edit`
  // follows the edited scenario's `ik_limits`.
  void set_ik_limits(const std::optional<CharacterArmLimits>& limits) { options_.ik_limits = limits; }
  bool available() const { return load_error_.empty(); }
  const PointingState& state() const { return state_; }

  nlohmann::ordered_json report_json() const;

  // Solves towards objects[object].anchor (-1 or out of range: clears); the gesture starts at
  // time_s. Selecting the same object again replays it.
  void select(std::span<const render::ObjectDraw> objects, int object, const PointingCharacter& character,
              double time_s);
  // The gesture's pose at time_s (clamped to the motion), or nothing when no gesture plays.
  std::optional<Pose> pose(double time_s);
  // A gesture towards target_world for `character`, leaving the selection and its gesture alone.
  SynthesisPreview synthesize(const glm::vec3& target_world, const PointingCharacter& character);
  // Cone, finger ray, target and trajectory for the pose of the last pose() call.
  void draw_debug(render::DebugDraw& debug, const glm::mat4& character_transform);
  void draw_panel();

 private:
  void load();
  Result<std::unique_ptr<ops::ClusterSource>> load_source();
  Result<const ops::ClusterSource*> source_for(dx::Arm arm);
  const ops::BlendClient& client_for(const ops::ClusterSource& source);
  void solve(const render::ObjectDraw& target, const PointingCharacter& character);
  // blend.inverse towards a world point; `source_used` is the (maybe mirrored) cluster it used.
  Result<ops::BlendOutcome> blend_towards(const glm::vec3& target_world, const PointingCharacter& character,
                                          const ops::ClusterSource*& source_used);

  PointingOptions options_;
  std::string load_error_;
  bool character_error_ = false;
  const PluginHost* host_;
  std::optional<ops::RetargetCharacter> character_;  // options_.character_path, loaded once
  ops::RetargetedClusters retargeted_;               // the cluster on character_, per content
  std::vector<std::unique_ptr<ops::ClusterSource>> sources_;  // one per arm, loaded on demand
  // One prepared cluster (blend.prepare) per source, so each selection solves without copying.
  std::vector<std::unique_ptr<ops::BlendClient>> clients_;
  PointingState state_;
  bool replay_requested_ = false;  // the panel's Replay button: restart at the next pose()
  bool show_cone_ = true;
  bool show_ray_ = true;
  bool show_trajectory_ = true;
  bool show_target_ = true;
};

}  // namespace dx::app

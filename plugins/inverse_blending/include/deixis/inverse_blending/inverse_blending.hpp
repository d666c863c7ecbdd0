#pragma once
// Inverse blending of pointing gestures (Huang & Kallmann; Kallmann's inverse blending).
//
// Given a cluster of time-aligned example motions of one pointing gesture on one skeleton and
// a target point, find blending weights w and a final IK correction so that the index finger
// points exactly at the target at the stroke while the motion keeps the examples' character:
//
//   1. cone: initial weights from the examples whose stroke wrist position p_i lies inside a
//      cone from the pointing origin (shoulder or eyes) towards the target;
//   2. iterate: blend the stroke posture, FK, aim the finger ray at the target, solve the arm
//      by IK keeping the blend's swivel angle, move the weights so the blend comes closer to
//      the IK posture (non-negative least squares on the simplex); stop when weights settle;
//   3. blend the whole motion once, make the stroke posture the IK posture and fade the
//      per-joint correction out before and after the stroke with a C2 (quintic) weight.
//
// Everything works in the skeleton's model space and units (metres or centimetres; say which
// through SolveOptions::units_per_metre). docs/inverse_blending.md has the details.
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"

namespace dx::blend {

// Joints of the pointing arm (skeleton indices, -1 when absent).
struct ArmJoints {
  int clavicle = -1;      // optional; blended, never changed by IK
  int upper_arm = -1;     // shoulder joint (3 DoF), required
  int forearm = -1;       // elbow, required, child of upper_arm
  int hand = -1;          // wrist, required, child of forearm
  int pointer_base = -1;  // optional: an index-finger joint; with pointer_tip it gives the ray
  int pointer_tip = -1;   // optional: the index fingertip joint (a descendant of hand)
  int head = -1;          // optional: origin of the "eyes" cone
  glm::vec3 hand_axis{0.0f};  // no finger: the pointing axis in the hand's frame; zero = bone axis

  bool has_finger() const { return pointer_base >= 0 && pointer_tip >= 0; }
  // Names the missing or inconsistent joint.
  Status validate(const Skeleton& skeleton) const;
};

// ---------------------------------------------------------------------------------------------
// Blending.

// One frame of several time-aligned motions, blended: per joint the hemisphere-aligned
// weighted quaternion average (dx::blend_rotations), the root translation interpolated.
struct BlendPoseJob {
  std::span<const Motion* const> motions;  // input, equal joint counts
  std::span<const float> weights;          // input, >= 0, one per motion (need not sum to 1)
  size_t frame = 0;                        // input, clamped to each motion's last frame
  glm::vec3* out_root_translation = nullptr;  // output
  std::span<glm::quat> out_rotations;         // output, joint_count entries

  bool Validate() const;
  bool Run() const;
};

// Every frame of several time-aligned motions, blended (frame count: the shortest motion).
struct BlendMotionJob {
  std::span<const Motion* const> motions;  // input
  std::span<const float> weights;          // input
  Motion* out = nullptr;                   // output, resized

  bool Validate() const;
  bool Run() const;
};

// The rotation vector (axis times angle, radians, angle <= pi) of q: the log map at identity.
glm::vec3 rotation_log(glm::quat q);

// ---------------------------------------------------------------------------------------------
// The finger ray.

struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0.0f, 0.0f, 1.0f};  // unit
};

// The pointing ray in model space. With a finger: from pointer_base through pointer_tip,
// starting at the tip (plus tip_offset along it). Without: the hand bone's axis (the
// forearm->hand rest direction, expressed in the hand's frame), starting tip_offset along it
// from the wrist; tip_offset < 0 means 0.75 x the forearm length (a hand's length).
Ray pointer_ray(const Skeleton& skeleton, const ArmJoints& arm, std::span<const glm::mat4> model,
                float tip_offset);

// Distance from `target` to the half-line, and the angle between the ray and the direction
// from its origin to the target (degrees). Skeleton units.
struct PointingError {
  float distance = 0.0f;
  float angle_deg = 0.0f;
};
PointingError pointing_error(const Ray& ray, const glm::vec3& target);

// ---------------------------------------------------------------------------------------------
// Initial weights from the cone.

// A cone with apex `apex` and axis towards `target`. Example i is inside when the angle of
// p_i - apex from the axis is at most the half-angle; its weight is (1 - r/R)^2, r its
// distance from the axis and R the cone's radius at its depth, so it falls from 1 on the axis
// to 0 at the cone's surface. Weights are normalised. When no example has a positive weight,
// the half-angle grows by widen_step_deg until one does or max_half_angle_deg is passed.
struct ConeWeightsJob {
  glm::vec3 apex{0.0f};                   // input
  glm::vec3 target{0.0f, 0.0f, 1.0f};     // input
  float half_angle_deg = 25.0f;           // input
  float widen_step_deg = 5.0f;            // input
  float max_half_angle_deg = 90.0f;       // input
  std::span<const glm::vec3> positions;   // input, p_i
  std::span<float> out_weights;           // output, one per position
  float* out_half_angle_deg = nullptr;    // output: the half-angle used
  bool* out_widened = nullptr;            // output: whether it had to be widened
  int* out_inside = nullptr;              // output: examples with a positive weight

  bool Validate() const;
  bool Run() const;  // false also when even the widest cone holds no example
};

// "left-high", "centre-middle", "behind-right"...: the direction `dir` in the character's
// frame (faces +Z, left is +X, Y up). Used in the reason of insufficient_examples.
std::string direction_label(const glm::vec3& dir);

// ---------------------------------------------------------------------------------------------
// Arm IK.

// A wrist goal for the arm of `pose`: the IK changes the local rotations of upper_arm,
// forearm and hand so the wrist reaches (wrist_position, wrist_rotation) in model space,
// keeping the swivel angle (the elbow's angle on its circle about the shoulder-wrist axis)
// and the elbow's bend side of the posture it starts from.
struct ArmIkRequest {
  const Skeleton* skeleton = nullptr;
  ArmJoints arm;
  glm::vec3 root_translation{0.0f};
  std::span<glm::quat> local_rotations;  // in/out
  glm::vec3 wrist_position{0.0f};
  glm::quat wrist_rotation{1.0f, 0.0f, 0.0f, 0.0f};
  bool unlimited = false;  // no joint limits whatever the solver's (a leg: StepJob)
  // true: when the limits keep the wrist from its goal, say which (ArmIkOutcome::limit; the
  // plugin's solver then solves once more without limits). Only the final correction asks.
  bool explain = false;
};
struct ArmIkOutcome {
  bool reached = false;          // false: the closest posture was returned
  float position_error = 0.0f;   // skeleton units
  // With explain, when not reached because of a joint limit: which limit, its value and what the
  // goal needs, e.g. "elbow flexion limited to 19 deg (elbow_flexion_max_deg 5, widened to the
  // blend's own), the goal needs 52 deg"; "" otherwise (reached, beyond the arm's length, not asked).
  std::string limit;
};
using ArmIkSolver = std::function<ArmIkOutcome(const ArmIkRequest&)>;

// ArmIkOutcome::limit's text, from the elbow bend a limited solve reached (`limited_deg`) and
// the bend the same goal takes without limits (`needed_deg`): the bound it met is
// elbow_flexion_max_deg when the goal needs more bend, elbow_flexion_min_deg when it needs
// less; `given_min_deg` / `given_max_deg` are the character's limits, NaN for the humanoid
// table. ik.arm widens the limits to hold the blend's own bend, so when the bound reached is
// not the one given (by 0.5 deg or more) the text says so. "" when the bends differ by less
// than 0.5 deg: no limit to blame.
std::string elbow_limit_text(float limited_deg, float needed_deg, float given_min_deg, float given_max_deg);

// The library has no arm IK of its own: the solver is the ik plugin's "ik.arm" (the plugin
// module wraps the operation; tests wrap deixis_ik). Without one, solve() is an error.
inline constexpr const char* kNoIkSolver =
    "no arm IK solver given (SolveOptions::ik is empty; blend.inverse uses the operation 'ik.arm')";

// ---------------------------------------------------------------------------------------------
// Correction fade.

// The quintic smoothstep 6t^5 - 15t^4 + 10t^3 on [0, 1]: zero first and second derivatives
// at both ends, so a correction faded with it adds no jump in angular velocity or acceleration.
float smootherstep(float t);

// Applies corrections[k] (a local delta: corrected = original * delta) to joints[k] of
// `motion`, fully in [stroke - hold_before, stroke + hold_after] and faded with smootherstep
// to nothing over fade_in frames before and fade_out frames after that plateau.
struct CorrectionFadeJob {
  std::span<const int> joints;           // input
  std::span<const glm::quat> corrections;  // input, one per joint
  size_t stroke_frame = 0;               // input
  size_t hold_before = 0;                // input, frames
  size_t hold_after = 0;                 // input, frames
  size_t fade_in = 0;                    // input, frames (0: the correction starts at the plateau)
  size_t fade_out = 0;                   // input, frames
  Motion* motion = nullptr;              // in/out

  bool Validate() const;
  bool Run() const;
  // The fade weight at `frame` (1 on the plateau).
  float weight(size_t frame) const;
};

// ---------------------------------------------------------------------------------------------
// Turning (docs/inverse_blending.md, "Turning towards targets anywhere").

// `p` turned by yaw_deg about the vertical (+Y) axis through `pivot`; + turns +Z towards +X
// (the character's left).
glm::vec3 turn_point(const glm::vec3& p, const glm::vec3& pivot, float yaw_deg);

// The yaw (degrees) after which `target`, seen from `apex` carried along by the turn about
// `pivot`, lies at azimuth `azimuth_deg` (atan2(x, z) of the direction, the character's frame).
// Fixed-point iterations; the apex is off the axis, so the answer is not a plain difference.
float yaw_towards(const glm::vec3& pivot, const glm::vec3& apex, const glm::vec3& target, float azimuth_deg);

// Turns the whole body in place about the vertical axis through `pivot`: per frame the root
// joints' local rotations and the root translation are turned by turn_deg * weight(frame).
// The weight rises with smootherstep from 0 at frame 0 to 1 at turn_in_end, stays 1 up to
// turn_out_start and, with turn_back, falls back to 0 at the last frame (else stays 1).
struct TurnJob {
  const Skeleton* skeleton = nullptr;  // input
  glm::vec3 pivot{0.0f};               // input, model space (y is ignored)
  float turn_deg = 0.0f;               // input
  size_t turn_in_end = 0;              // input, frame; 0: the full turn from the first frame
  size_t turn_out_start = 0;           // input, frame, >= turn_in_end
  bool turn_back = true;               // input
  Motion* motion = nullptr;            // in/out

  bool Validate() const;
  bool Run() const;
  float weight(size_t frame) const;
};

// The legs that step during a turn (humanoid roles upperLeg, lowerLeg, foot; -1 when absent).
struct LegJoints {
  int upper = -1;
  int lower = -1;
  int foot = -1;
  bool valid() const { return upper >= 0 && lower >= 0 && foot >= 0; }
};
struct StepJoints {
  LegJoints legs[2];  // 0: left, 1: right
  bool valid() const { return legs[0].valid() && legs[1].valid(); }
};
// Both legs with their three joints in a chain (upper -> lower -> foot), else invalid.
StepJoints find_step_joints(const Skeleton& skeleton);

// Keeps the feet of a turning body planted: run after a TurnJob on its motion. Each foot stays
// where it stands (the unturned motion's foot turned by the yaw of its last step) and steps,
// lifted, to its next place; steps alternate, the foot on the turn's side first, each at most
// max_step_deg of turn, and a last step brings the other foot alongside. The legs are solved
// by `ik` (unlimited: a leg is not an arm) and the hips dip a little while the feet are apart,
// so a leg never has to be longer than it is; at the stroke (the turn complete) nothing changes.
struct StepJob {
  const Skeleton* skeleton = nullptr;  // input
  StepJoints joints;                   // input
  const Motion* unturned = nullptr;    // input: the motion before the TurnJob
  const TurnJob* turn = nullptr;       // input: the turn applied (pivot, angle, weights)
  ArmIkSolver ik;                      // input
  float max_step_deg = 45.0f;          // input
  float lift = 0.05f;                  // input, skeleton units: the stepping foot's height
  float dip = 0.02f;                   // input, skeleton units: the hips' dip while stepping
  Motion* motion = nullptr;            // in/out: the turned motion
  float* out_slide = nullptr;          // output, may be null: the largest horizontal drift of a planted foot

  bool Validate() const;
  bool Run() const;
};

struct TurnOptions {
  bool enabled = true;    // turn when the target lies outside the examples' coverage
  bool turn_back = true;  // turn back to the front after the stroke
  bool step = true;       // feet planted, stepping (StepJob) when the skeleton has legs; else a pivot
  float settle_s = 0.25f; // the turn ends this long before the stroke; the turn back starts this long after
};

// ---------------------------------------------------------------------------------------------
// Gaze (docs/inverse_blending.md, "Gaze").

// Joints that look at the target (-1 when absent). Never an ancestor of the pointing arm, so
// the gaze cannot move the finger ray.
struct GazeJoints {
  int neck = -1;
  int head = -1;
  int left_eye = -1;
  int right_eye = -1;
  int chest = -1;                                  // the neck's (or head's) parent: the limits' frame
  glm::quat chest_rest_rotation{1.0f, 0.0f, 0.0f, 0.0f};  // its model rotation at rest
  glm::vec3 head_forward_local{0.0f, 0.0f, 1.0f};  // the model's +Z at rest, in the head's frame
  glm::vec3 eye_forward_local[2]{{0, 0, 1}, {0, 0, 1}};

  bool has_head() const { return head >= 0; }
};
// The head is arm.head or the humanoid "head"; the neck the humanoid "neck" or the head's
// parent; the eyes the humanoid "leftEye" / "rightEye" (children of the head).
GazeJoints find_gaze_joints(const Skeleton& skeleton, const ArmJoints& arm);

// Neck and head together, relative to the chest (the neck's parent), degrees. Head turning is
// about 70-80 deg each side, flexion 50, extension 40-60 in adults; the eyes 30 more.
struct GazeLimits {
  float yaw_deg = 70.0f;
  float up_deg = 40.0f;
  float down_deg = 50.0f;
  float eye_deg = 30.0f;
  float neck_share = 0.4f;  // of the head's rotation, taken by the neck
};

struct GazeOptions {
  bool enabled = true;
  GazeLimits limits;
  float hold_before_s = 0.1f;  // looking exactly at the target on [stroke - before, stroke + after]
  float hold_after_s = 0.3f;
  float fade_in_s = 0.5f;      // then faded with smootherstep into the examples' own head motion
  float fade_out_s = 0.5f;
};

struct GazeOutcome {
  bool applied = false;
  float error_deg = 0.0f;       // head forward to the target direction at the stroke
  float correction_deg = 0.0f;  // the head's rotation by the gaze at the stroke
  bool limited = false;         // the target lies beyond the neck's limits
};

// Makes the head (and eyes) look at `target` around the stroke: the rotation that turns the
// head's forward axis onto the target direction (clamped to the limits, relative to the chest)
// is computed at the stroke, shared between neck and head, and faded like the IK correction.
struct GazeJob {
  const Skeleton* skeleton = nullptr;  // input
  GazeJoints joints;                   // input
  glm::vec3 target{0.0f};              // input, model space
  size_t stroke_frame = 0;             // input
  GazeOptions options;                 // input
  Motion* motion = nullptr;            // in/out
  GazeOutcome* out = nullptr;          // output, may be null

  bool Validate() const;
  bool Run() const;
};

// Head forward in model space for the model matrices `model`.
glm::vec3 head_forward(const GazeJoints& joints, std::span<const glm::mat4> model);

// Looking at a point while standing (the operation gaze.look, a sequence's look_at_camera):
// `motion` holds the standing pose in every frame; the gaze turns to `point` (model space) over
// fade_s, holds it, and turns back over fade_s to end where it started (GazeJob on the middle
// frame, the same limits). Shorter motions fade faster. False when GazeJob refuses the input.
struct LookAtPointJob {
  const Skeleton* skeleton = nullptr;  // input
  GazeJoints joints;                   // input
  glm::vec3 point{0.0f};               // input, model space
  float fade_s = 0.4f;                 // input
  GazeLimits limits;                   // input
  Motion* motion = nullptr;            // in/out, at least one frame
  GazeOutcome* out = nullptr;          // output, may be null

  bool Run() const;
};

// ---------------------------------------------------------------------------------------------
// The cluster and the solver.

// A cluster prepared for solving: motions time-aligned (equal frame counts, one stroke frame),
// and per example what the solver reads at the stroke, computed once.
struct PreparedCluster {
  const Skeleton* skeleton = nullptr;
  ArmJoints arm;
  std::vector<const Motion*> motions;
  size_t stroke_frame = 0;
  size_t frame_count = 0;
  std::vector<glm::vec3> stroke_wrist;      // p_i, model space
  std::vector<glm::quat> stroke_wrist_rot;  // q_i
  std::vector<Ray> stroke_ray;              // the finger ray at the stroke
  glm::vec3 shoulder_at_stroke{0.0f};       // mean over the examples: the default cone apex
  glm::vec3 head_at_stroke{0.0f};           // mean head position (the "eyes" apex)
  float tip_offset = -1.0f;                 // as given to prepare_cluster
  glm::vec3 turn_pivot{0.0f};               // mean root position at frame 0, on the ground (y = 0)
  GazeJoints gaze;                          // found by find_gaze_joints
  StepJoints steps;                         // found by find_step_joints
};

// Checks the skeleton, the arm, equal frame counts and the stroke frame; runs FK at the stroke.
Result<PreparedCluster> prepare_cluster(const Skeleton& skeleton, const ArmJoints& arm,
                                        std::vector<const Motion*> motions, size_t stroke_frame,
                                        float tip_offset = -1.0f);

enum class ConeOrigin { Shoulder, Eyes };
// Which point of each example the cone tests.
//   Wrist: p_i, the stroke wrist position (the paper's choice; assumes the wrist lies near the
//          line from the apex to what the example points at);
//   Aim:   the point the example's finger ray reaches at the target's distance from the apex
//          (robust when the wrist is near the shoulder, e.g. a raised hand pointing up).
enum class ConePoints { Aim, Wrist };
// How the blended wrist goal is moved so the finger ray hits the target.
//   Rotate: rotate the wrist position and orientation rigidly about the shoulder (the hand
//           keeps its distance from the shoulder, so a reachable blend stays reachable);
//   Translate: keep q_b and translate p_b across the ray (the paper's wording; for far
//           targets this moves the hand a lot).
enum class AimMode { Rotate, Translate };

// How solve() chooses the weights.
//   Directions: each example is a point in the plane of stroke directions about the target's
//           (the azimuthal-equidistant map of the sphere of directions seen from the apex: an
//           azimuth and elevation with no pole); kernel interpolation there gives the initial
//           weights w0; then the weights that make the plain blend point at the target, pulled
//           towards w0, are found on the blend's own finger ray (see refine_pointing below);
//   Posture: the cone's weights, then the iteration that moves the blend towards the IK
//           posture (the paper's; the default before session 7).
enum class WeightMethod { Directions, Posture };

// Kernel interpolation in the plane of stroke directions (WeightMethod::Directions).
// Defaults tuned by leave-one-out on Bandai raise-up-right-hand takes 001-012 only (the tune
// set; docs/inverse_blending.md reports the other sets).
struct DirectionKernel {
  int neighbours = 9;             // the bandwidth: the angle to the k-th nearest example...
  float scale = 0.5f;             // ...times this...
  float min_bandwidth_deg = 2.0f; // ...at least this
  float support = 3.0f;           // examples beyond support x bandwidth get no weight
  float regularization = 1.0f;    // pull towards w0 (times the kernel's variance) vs pointing
  int pointing_iterations = 3;    // FK measurements of the blend's ray in the refinement
};

struct SolveOptions {
  WeightMethod weight_method = WeightMethod::Directions;
  DirectionKernel kernel;
  ConeOrigin origin = ConeOrigin::Shoulder;
  ConePoints cone_points = ConePoints::Aim;
  AimMode aim = AimMode::Rotate;
  float cone_half_angle_deg = 45.0f;
  float cone_widen_step_deg = 5.0f;
  float cone_max_half_angle_deg = 60.0f;
  // No example within this angle of the target direction (seen from the cone's apex):
  // insufficient_examples.
  float max_direction_gap_deg = 35.0f;
  int max_iterations = 8;
  float weight_tolerance = 1e-3f;   // stop when the L1 change of the weights is below this
  float regularization = 1.0f;      // pull towards the previous weights in the weight update
  float tolerance_mm = 1.0f;        // final pointing error above this: unreachable
  float units_per_metre = 1.0f;     // 100 for centimetre skeletons
  float tip_offset = -1.0f;         // see pointer_ray
  float standoff_m = 0.05f;         // Translate fallback: fingertip stops this short of the target
  float hold_before_s = 0.0f;       // correction plateau around the stroke
  float hold_after_s = 0.0f;
  float fade_in_s = -1.0f;          // < 0: from the first frame to the plateau
  float fade_out_s = -1.0f;         // < 0: from the plateau to the last frame
  bool iterate = true;              // false: cone weights + final IK only
  bool apply_ik = true;             // false: plain blend, no final correction
  ArmIkSolver ik;                   // required when apply_ik (see kNoIkSolver)
  TurnOptions turn;                 // solve() turns towards targets outside the coverage
  GazeOptions gaze;                 // solve() makes the head look at the target
};

enum class SolveStatus { Ok, Unreachable, InsufficientExamples };
const char* to_string(SolveStatus status);

struct IterationRecord {
  float pointing_error_mm = 0.0f;   // plain blend of this iteration
  float pointing_error_deg = 0.0f;
  float posture_error_deg = 0.0f;   // RMS angle between the blended arm and the IK arm
  float weight_change = 0.0f;       // L1 change of the weights after this iteration
};

struct SolveResult {
  SolveStatus status = SolveStatus::Ok;
  std::string reason;               // empty when ok
  std::vector<float> weights;       // one per example, sum 1
  int iterations = 0;               // IK solves in the weight iteration
  std::vector<IterationRecord> history;
  bool cone_widened = false;
  float cone_half_angle_deg = 0.0f;
  glm::vec3 cone_apex{0.0f};
  glm::vec3 cone_axis{0.0f, 0.0f, 1.0f};
  float blend_error_mm = 0.0f;      // pointing error of the plain blend (final weights)
  float blend_error_deg = 0.0f;
  float final_error_mm = 0.0f;      // after the IK correction
  float final_error_deg = 0.0f;
  float max_correction_deg = 0.0f;  // largest IK change to a joint at the stroke
  Ray final_ray;                    // model space, at the stroke
  Motion motion;                    // the synthesized gesture
  double solve_ms = 0.0;             // wall clock
  double solve_cpu_ms = 0.0;         // this thread's CPU time (robust on a loaded machine)
  float turn_deg = 0.0f;            // body yaw at the stroke (+: to the left), 0 when no turn
  glm::vec3 turn_pivot{0.0f};       // the vertical axis of the turn
  bool stepped = false;             // the feet stepped (else the body pivoted on them)
  float foot_slide_mm = 0.0f;       // largest horizontal drift of a planted foot during the turn
  GazeOutcome gaze;
};

// Synthesizes the gesture towards `target` (model space, skeleton units). An invalid cluster
// is an Error; unreachable targets and missing examples are a result with that status.
struct InverseBlendJob {
  const PreparedCluster* cluster = nullptr;  // input
  glm::vec3 target{0.0f};                    // input
  SolveOptions options;                      // input
  SolveResult* out = nullptr;                // output

  bool Validate() const;
  bool Run() const;
};
Result<SolveResult> solve(const PreparedCluster& cluster, const glm::vec3& target,
                          const SolveOptions& options = {});

// Blends the whole motion with fixed `weights` and, when options.apply_ik, applies the final
// aim + IK + fade exactly as solve() does (no cone, no iteration, no turn, no gaze). The
// baselines use it.
SolveResult synthesize_with_weights(const PreparedCluster& cluster, const glm::vec3& target,
                                    std::span<const float> weights, const SolveOptions& options);

// The directions the examples point in, seen from `apex` (the shoulder): each example's
// direction is that of the point its finger ray reaches `reach` from the apex; the axis is
// their normalised mean, half_angle_deg the largest angle of one from it and spread_deg their
// RMS angle from it. A target whose direction lies within half_angle_deg of the axis is inside
// the coverage.
struct Coverage {
  glm::vec3 axis{0.0f, 0.0f, 1.0f};
  float half_angle_deg = 0.0f;
  float spread_deg = 0.0f;
};
Coverage coverage_of(const PreparedCluster& cluster, const glm::vec3& apex, float reach);

// Directions seen from `apex` as points of the plane tangent to the sphere of directions at the
// target's direction t (radians): the log map, so the distance of a point from the origin is
// its angle from t, and neither azimuth nor elevation has a pole there.
struct DirectionPlane {
  glm::vec3 t{0.0f, 0.0f, 1.0f};
  glm::vec3 e1{1.0f, 0.0f, 0.0f}, e2{0.0f, 1.0f, 0.0f};

  DirectionPlane(const glm::vec3& apex, const glm::vec3& target);
  glm::vec2 point(const glm::vec3& direction) const;  // direction need not be unit
};

// The examples' stroke directions (their aim points at the target's distance) in that plane.
std::vector<glm::vec2> example_directions(const PreparedCluster& cluster, const glm::vec3& apex,
                                          const glm::vec3& target, const DirectionPlane& plane);

// Gaussian kernel weights of the points about the origin (the target), bandwidth from the
// k-th nearest; normalised. `out_bandwidth` (radians) may be null.
std::vector<float> kernel_weights(std::span<const glm::vec2> points, const DirectionKernel& kernel,
                                  float* out_bandwidth);

// Minimises |sum_i w_i x_i + bias|^2 + mu |w - w0|^2 over the simplex of `support`
// (projected gradient from w0): the weights whose blend points at the origin, as near w0 as
// the pointing allows.
void pointing_weights(std::span<const glm::vec2> points, const glm::vec2& bias, std::span<const float> w0,
                      std::span<const char> support, float mu, std::span<float> weights);

// Projection of v onto the probability simplex restricted to `support` (others become 0).
void project_to_simplex(std::span<float> v, std::span<const char> support);

}  // namespace dx::blend

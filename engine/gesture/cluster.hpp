#pragma once
// Gesture clusters. A cluster is a named set of example motions of one gesture type (e.g.
// "point") for one arm, on one skeleton. Every example carries its stroke: the time the hand
// reaches the gesture's extreme (DetectStrokeJob, stroke.hpp), and by FK at that time the wrist
// position p_i and orientation q_i, the index fingertip and the pointing direction. All
// examples of a cluster are time-warped (TimeWarpJob, time_warp.hpp) to one stroke time and
// one duration, so frame k of every aligned motion is the same phase of the gesture.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/anim/humanoid.hpp"
#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/core/math.hpp"

namespace dx {

enum class Arm { kRight, kLeft };
const char* arm_name(Arm arm);                  // "right" or "left"
Result<Arm> parse_arm(std::string_view text);   // "right" / "left"

// Joint indices of one arm. Found by humanoid roles (rightShoulder, rightUpperArm,
// rightLowerArm, rightHand, rightIndexProximal/Intermediate/Distal).
struct GestureArmJoints {
  int shoulder = -1;            // clavicle; -1 when the skeleton has none
  int upper_arm = -1;
  int lower_arm = -1;
  int hand = -1;                // the wrist
  int index_proximal = -1;      // -1 on skeletons without fingers
  int index_intermediate = -1;  // may be -1 even with fingers
  int index_distal = -1;
  int index_tip = -1;           // an end joint below index_distal, -1 when absent
  bool has_index_finger() const { return index_proximal >= 0 && index_distal >= 0; }
};
// By map_humanoid (engine/anim/humanoid.hpp); arm roles it leaves out come from local name
// patterns (UpperArm_R, RightForeArm, Index2R...). Optional joints that do not hang below
// the hand are dropped; an index tip is an only child of the distal joint. Fails, naming the
// missing role, when the skeleton has no such arm.
Result<GestureArmJoints> find_arm_chain(const Skeleton& skeleton, Arm arm, const HumanoidOptions& humanoid = {});

// How the pointing ray is found on a skeleton.
struct PointingOptions {
  // Skeletons without index finger joints: the pointing axis is the hand bone's axis (the
  // direction from the forearm joint to the hand joint in the rest pose, fixed in the hand's
  // frame) unless `hand_axis` (hand's local frame, non-zero) overrides it, and the fingertip
  // lies `hand_tip_offset` (skeleton units) along it from the wrist. A negative offset means
  // 0.45 x the rest forearm length, which works in metres and centimetres alike.
  glm::vec3 hand_axis{0.0f};
  float hand_tip_offset = -1.0f;
  // Skeletons with fingers but no tip joint: the tip lies beyond the distal joint by this
  // fraction of the intermediate-to-distal length (the distal phalanx is about as long).
  float distal_extension = 1.0f;
  bool use_fingers = true;  // false: use the hand axis even when finger joints exist
};

// Wrist and finger at one posture, in model space of the posture's FK (root translation included).
struct PointingFrame {
  glm::vec3 wrist_position{0.0f};                // p_i
  glm::quat wrist_rotation{1.0f, 0.0f, 0.0f, 0.0f};  // q_i, model-space rotation of the hand joint
  glm::vec3 fingertip{0.0f};
  glm::vec3 direction{0.0f, 0.0f, 1.0f};         // unit: the finger ray is fingertip + s * direction
};

// The arm chain plus the pointing-ray model of one skeleton, resolved once.
struct PointerRig {
  GestureArmJoints chain;
  Arm arm = Arm::kRight;
  bool uses_finger = false;       // ray from the index finger (else from the hand axis)
  glm::vec3 hand_axis_local{1.0f, 0.0f, 0.0f};  // unit, hand frame (used without finger)
  float hand_tip_offset = 0.0f;   // skeleton units (used without finger)
  float distal_extension = 1.0f;
  float arm_length = 0.0f;        // rest upper arm + forearm length, skeleton units (unit scale)

  // The pointing frame of a posture given as model-space joint matrices (LocalToModelJob).
  // Finger: the tip is the tip joint (or the extended distal joint), the direction runs from
  // the index proximal joint to the tip. Hand axis: direction = hand rotation * axis.
  PointingFrame evaluate(std::span<const glm::mat4> model) const;
};
Result<PointerRig> make_pointer_rig(const Skeleton& skeleton, Arm arm, const PointingOptions& options = {},
                                    const HumanoidOptions& humanoid = {});

// FK of `motion` sampled at `time_s`, then the rig's pointing frame.
PointingFrame pointing_at(const Skeleton& skeleton, const PointerRig& rig, const Motion& motion, double time_s);

struct GestureExample {
  std::string name;
  Skeleton skeleton;             // the example's own skeleton (same joints as the cluster's)
  Motion source;                 // as imported, its own timing
  double source_stroke_time_s = 0.0;  // stroke time in `source`
  Motion motion;                 // time-aligned: stroke at the cluster's stroke time, cluster duration
  PointingFrame stroke;          // at the stroke, on `skeleton` (same posture in source and motion)
};

struct GestureCluster {
  std::string name;
  std::string gesture = "point";
  Arm arm = Arm::kRight;
  std::string skeleton_name;
  Skeleton skeleton;             // the reference skeleton (the first example's)
  PointingOptions pointing;      // how the stroke metadata's finger ray was found (make_pointer_rig)
  // Common timing of the aligned motions.
  float frame_rate = 30.0f;
  size_t frame_count = 0;
  size_t stroke_frame = 0;
  double stroke_time_s() const { return stroke_frame / double(frame_rate); }
  double duration_s() const { return frame_count > 1 ? (frame_count - 1) / double(frame_rate) : 0.0; }
  std::vector<GestureExample> examples;

  const GestureExample* find(std::string_view example_name) const;
};

}  // namespace dx

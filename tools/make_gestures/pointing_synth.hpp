#pragma once
// Offline synthesis of pointing demonstrations on a humanoid in a T-pose rest with identity
// rest rotations (the default trainer): rest with the arms down, a minimum-jerk rise to a
// stroke posture whose index finger ray passes through the target, a hold, and the return.
// The torso leans and turns a little, the clavicle rises for high targets, the head turns to
// the target (a little ahead of the arm), the index finger extends and the others curl.
#include <cstdint>
#include <string>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/gesture/cluster.hpp"

namespace dx::gestures {

// One demonstration: where to point and how (timing in seconds, style factors).
struct PointingSpec {
  std::string name;
  glm::vec3 target{0.0f, 1.2f, 2.0f};  // model space of the character (metres)
  float frame_rate = 30.0f;
  double lead = 0.3;       // rest before the rise
  double rise = 0.8;       // rest -> stroke
  double hold = 0.4;       // at the stroke
  double back = 0.9;       // stroke -> rest
  double tail = 0.3;       // rest after the return
  double head_lead = 0.1;  // the head starts (and arrives) this much before the arm
  float elbow_flexion_deg = 15.0f;  // elbow bend at the stroke
  float swivel_deg = 0.0f;          // elbow turned out (+) or in (-) from hanging down
  float torso = 1.0f;               // torso participation factor
  float clavicle = 1.0f;            // clavicle participation factor
  float arm_hang_deg = 78.0f;       // rest: upper arms down from the T-pose by this much
};

// The joints the synthesis moves, found by name on the trainer (VRM-style names).
struct TrainerJoints {
  int hips = -1, spine = -1, chest = -1, upper_chest = -1, neck = -1, head = -1;
  int shoulder[2] = {-1, -1}, upper_arm[2] = {-1, -1}, lower_arm[2] = {-1, -1}, hand[2] = {-1, -1};  // [right, left]
  std::vector<int> index[2];          // proximal, intermediate, distal
  std::vector<int> curled_fingers[2]; // middle, ring, little: every phalanx
  std::vector<int> thumb[2];          // metacarpal, proximal, distal
  static Result<TrainerJoints> find(const Skeleton& skeleton);
};

struct SynthesizePointingJob {
  const Skeleton* skeleton = nullptr;     // input: T-pose rest, identity rest rotations
  const TrainerJoints* joints = nullptr;  // input
  const PointerRig* rig = nullptr;        // input: right arm pointing rig (finger ray)
  PointingSpec spec;                      // input
  Motion* out_motion = nullptr;           // output
  float* out_ray_miss_m = nullptr;        // optional output: finger ray to target distance at the stroke

  bool Validate() const;
  bool Run() const;
};

}  // namespace dx::gestures

#pragma once
// Retargeting motions between skeletons by humanoid roles. Library deixis_retarget; include as
// "motion_retarget.hpp"; the `retarget` plugin exposes it as operation "motion.retarget".
// docs/retargeting.md explains the method.
//
//   auto plan = dx::plan_retarget(source, target, roles);   // once per pair of skeletons
//   dx::Motion on_target = dx::retarget_motion(*plan, source, target, motion);
//
// Each role's model-space rotation relative to its rest pose is carried over in a common frame
// whose axes are the characters' own left, up and forward (each snapped to the nearest model
// axis, so two characters that face the same way share their model space). The rest poses are
// aligned bone by bone first: the target bone's rest direction is turned onto the source
// bone's rest direction, so a T-pose source drives an A-pose target and differing joint frames
// do not matter. World-space bone directions of the result are then those of the source. The
// root moves the target's hips by the source hips' offset from rest times the ratio of leg
// lengths (upper + lower leg, both sides averaged).
#include <span>
#include <string>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"

namespace dx {

struct RetargetRole {
  std::string role;  // VRM 1.0 humanBone name
  int source = -1;   // joint index on the source skeleton
  int target = -1;   // joint index on the target skeleton
};

// What plan_retarget needs of both skeletons: hips, upper arms, upper and lower legs, feet.
std::span<const std::string_view> retarget_frame_roles();

struct RetargetPlan {
  // target joint -> index into `drive` (-1: keeps its rest rotation)
  std::vector<int> target_role;
  struct Drive {
    int source = -1;
    glm::quat post{1.0f, 0.0f, 0.0f, 0.0f};  // target model rotation = frame * source model rotation * post
  };
  std::vector<Drive> drive;
  glm::quat frame{1.0f, 0.0f, 0.0f, 0.0f};   // source model space -> target model space (axes snapped)
  int source_hips = -1, target_hips = -1;
  glm::vec3 source_hips_rest{0.0f}, target_hips_rest{0.0f};  // model space, rest pose
  float translation_scale = 1.0f;            // target leg length / source leg length
};

// Checks the roles (known names, joints in range, each joint once per side, the frame roles
// present) and precomputes the per-role rotations. Errors name the role.
Result<RetargetPlan> plan_retarget(const Skeleton& source, const Skeleton& target, std::span<const RetargetRole> roles);

// `motion` (on `source`) as a motion of `target`: same frame count and rate.
Motion retarget_motion(const RetargetPlan& plan, const Skeleton& source, const Skeleton& target, const Motion& motion);

}  // namespace dx

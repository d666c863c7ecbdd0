// The built-in closed-form arm solver that keeps the swivel angle of its starting posture.
#include <algorithm>
#include <cmath>
#include <vector>

#include "deixis/core/quat.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

namespace {

glm::vec3 any_perpendicular(const glm::vec3& v) {
  glm::vec3 p = glm::cross(v, glm::vec3(0, 0, 1));
  if (glm::dot(p, p) < 1e-8f) p = glm::cross(v, glm::vec3(0, 1, 0));
  return glm::normalize(p);
}

// Model-space matrices of the arm's parent chain and the arm joints only: the solver needs
// no other joint, and walking just the chain keeps a solve well under a microsecond per joint.
glm::mat4 chain_model(const Skeleton& skeleton, glm::vec3 root_translation, std::span<const glm::quat> local,
                      int joint) {
  int chain[256];
  int depth = 0;
  for (int j = joint; j >= 0 && depth < 256; j = skeleton.parents[j]) chain[depth++] = j;
  glm::mat4 m(1.0f);
  for (int k = depth - 1; k >= 0; --k) {
    const int j = chain[k];
    glm::mat4 l = glm::mat4_cast(local[j]);
    const glm::vec3& s = skeleton.rest_local[j].scale;
    l[0] *= s.x;
    l[1] *= s.y;
    l[2] *= s.z;
    l[3] = glm::vec4(skeleton.parents[j] < 0 ? root_translation : skeleton.rest_local[j].translation, 1.0f);
    m = m * l;
  }
  return m;
}

}  // namespace

float swivel_angle(const glm::vec3& shoulder, const glm::vec3& elbow, const glm::vec3& wrist) {
  const glm::vec3 axis_raw = wrist - shoulder;
  const float axis_length = glm::length(axis_raw);
  if (axis_length < 1e-9f) return 0.0f;
  const glm::vec3 axis = axis_raw / axis_length;
  glm::vec3 reference(0.0f, -1.0f, 0.0f);
  if (std::fabs(glm::dot(reference, axis)) > 0.99f) reference = glm::vec3(0.0f, 0.0f, 1.0f);
  const glm::vec3 u = glm::normalize(reference - glm::dot(reference, axis) * axis);
  const glm::vec3 v = glm::cross(axis, u);
  const glm::vec3 e = elbow - shoulder;
  return std::atan2(glm::dot(e, v), glm::dot(e, u));
}

ArmIkOutcome solve_arm_keep_swivel(const ArmIkRequest& request) {
  const Skeleton& skeleton = *request.skeleton;
  const ArmJoints& arm = request.arm;
  const std::span<glm::quat> local = request.local_rotations;
  const int parent = skeleton.parents[arm.upper_arm];
  const glm::mat4 parent_model =
      parent >= 0 ? chain_model(skeleton, request.root_translation, local, parent) : glm::mat4(1.0f);
  const glm::quat parent_rotation = parent >= 0 ? rotation_of(parent_model) : glm::quat(1, 0, 0, 0);

  // Current arm in model space (the chain walk includes scales, as FK does).
  const glm::mat4 upper_model = chain_model(skeleton, request.root_translation, local, arm.upper_arm);
  const glm::mat4 fore_model = chain_model(skeleton, request.root_translation, local, arm.forearm);
  const glm::quat upper_rotation = glm::normalize(parent_rotation * local[arm.upper_arm]);
  const glm::quat fore_rotation = glm::normalize(upper_rotation * local[arm.forearm]);
  const glm::vec3 shoulder = position_of(upper_model);
  const glm::vec3 elbow = position_of(fore_model);
  const glm::vec3 wrist = glm::vec3(fore_model * glm::vec4(skeleton.rest_local[arm.hand].translation, 1.0f));

  const glm::vec3 upper_vec = elbow - shoulder;
  const glm::vec3 lower_vec = wrist - elbow;
  const float l1 = glm::length(upper_vec);
  const float l2 = glm::length(lower_vec);
  const glm::vec3 goal_vec = request.wrist_position - shoulder;
  const float goal_distance = glm::length(goal_vec);
  const float reach_min = std::fabs(l1 - l2) * 1.0001f + 1e-6f * (l1 + l2);
  const float reach_max = (l1 + l2) * 0.9999f;
  const float distance = std::clamp(goal_distance, reach_min, reach_max);
  ArmIkOutcome outcome;

  // 1. Elbow: the bend that gives the shoulder-wrist distance (law of cosines), about the
  //    current bend's axis, so the elbow keeps its hinge direction.
  const float cos_bend_goal =
      std::clamp((distance * distance - l1 * l1 - l2 * l2) / (2.0f * l1 * l2), -1.0f, 1.0f);
  const float bend_goal = std::acos(cos_bend_goal);
  const float bend_now = std::acos(std::clamp(glm::dot(upper_vec, lower_vec) / (l1 * l2), -1.0f, 1.0f));
  glm::vec3 hinge = glm::cross(upper_vec, lower_vec);
  hinge = glm::dot(hinge, hinge) > 1e-10f * l1 * l1 * l2 * l2 ? glm::normalize(hinge) : any_perpendicular(upper_vec);
  const glm::quat bend = glm::angleAxis(bend_goal - bend_now, hinge);
  const glm::quat fore_bent = glm::normalize(bend * fore_rotation);
  const glm::vec3 wrist_bent = elbow + bend * lower_vec;

  // 2. Point the shoulder-wrist axis at the goal, then 3. restore the original swivel.
  const float swivel_before = swivel_angle(shoulder, elbow, wrist);
  glm::quat align(1, 0, 0, 0);
  if (goal_distance > 1e-9f) align = rotation_between(glm::normalize(wrist_bent - shoulder), goal_vec / goal_distance);
  const glm::vec3 axis = goal_distance > 1e-9f ? goal_vec / goal_distance : glm::normalize(wrist_bent - shoulder);
  const glm::vec3 elbow_aligned = shoulder + align * upper_vec;
  const glm::vec3 wrist_aligned = shoulder + align * (wrist_bent - shoulder);
  const float swivel_after = swivel_angle(shoulder, elbow_aligned, wrist_aligned);
  const glm::quat restore = glm::angleAxis(swivel_before - swivel_after, axis);
  const glm::quat whole = glm::normalize(restore * align);

  const glm::quat upper_new = glm::normalize(whole * upper_rotation);
  const glm::quat fore_new = glm::normalize(whole * fore_bent);
  local[arm.upper_arm] = glm::normalize(glm::inverse(parent_rotation) * upper_new);
  local[arm.forearm] = glm::normalize(glm::inverse(upper_new) * fore_new);
  local[arm.hand] = glm::normalize(glm::inverse(fore_new) * request.wrist_rotation);

  const glm::vec3 reached = shoulder + whole * (wrist_bent - shoulder);
  outcome.position_error = glm::length(reached - request.wrist_position);
  outcome.reached = outcome.position_error <= 1e-4f * (l1 + l2);
  return outcome;
}

}  // namespace dx::blend

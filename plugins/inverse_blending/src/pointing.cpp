// The finger ray, pointing errors, the cone of initial weights, direction labels.
#include <algorithm>
#include <cmath>

#include "deixis/core/quat.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

namespace {

bool is_descendant(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = joint; j >= 0; j = skeleton.parents[j])
    if (j == ancestor) return true;
  return false;
}

}  // namespace

Status ArmJoints::validate(const Skeleton& skeleton) const {
  const int n = static_cast<int>(skeleton.size());
  auto in_range = [n](int j) { return j >= 0 && j < n; };
  if (!in_range(upper_arm)) return make_error("arm: upper_arm joint {} is not in the skeleton", upper_arm);
  if (!in_range(forearm)) return make_error("arm: forearm joint {} is not in the skeleton", forearm);
  if (!in_range(hand)) return make_error("arm: hand joint {} is not in the skeleton", hand);
  if (skeleton.parents[forearm] != upper_arm)
    return make_error("arm: forearm '{}' is not a child of upper_arm '{}'", skeleton.joint_names[forearm],
                      skeleton.joint_names[upper_arm]);
  if (skeleton.parents[hand] != forearm)
    return make_error("arm: hand '{}' is not a child of forearm '{}'", skeleton.joint_names[hand],
                      skeleton.joint_names[forearm]);
  if (clavicle >= 0 && (!in_range(clavicle) || !is_descendant(skeleton, upper_arm, clavicle)))
    return make_error("arm: clavicle joint {} is not an ancestor of the upper arm", clavicle);
  if ((pointer_base >= 0) != (pointer_tip >= 0))
    return make_error("arm: pointer_base and pointer_tip must be given together");
  if (has_finger()) {
    if (!in_range(pointer_base) || !in_range(pointer_tip) || pointer_base == pointer_tip)
      return make_error("arm: finger joints {} / {} are not valid", pointer_base, pointer_tip);
    if (!is_descendant(skeleton, pointer_tip, hand) || !is_descendant(skeleton, pointer_base, hand))
      return make_error("arm: finger joint '{}' does not hang off the hand '{}'",
                        skeleton.joint_names[pointer_tip], skeleton.joint_names[hand]);
  }
  if (head >= 0 && !in_range(head)) return make_error("arm: head joint {} is not in the skeleton", head);
  const glm::vec3 upper = skeleton.rest_local[forearm].translation;
  const glm::vec3 lower = skeleton.rest_local[hand].translation;
  if (glm::length(upper) < 1e-6f || glm::length(lower) < 1e-6f)
    return make_error("arm: upper arm or forearm of '{}' has zero length", skeleton.joint_names[hand]);
  return {};
}

Ray pointer_ray(const Skeleton& skeleton, const ArmJoints& arm, std::span<const glm::mat4> model,
                float tip_offset) {
  Ray ray;
  if (arm.has_finger()) {
    const glm::vec3 base = position_of(model[arm.pointer_base]);
    const glm::vec3 tip = position_of(model[arm.pointer_tip]);
    glm::vec3 dir = tip - base;
    const float length = glm::length(dir);
    ray.direction = length > 1e-9f ? dir / length : glm::vec3(0, 0, 1);
    ray.origin = tip + std::max(tip_offset, 0.0f) * ray.direction;
    return ray;
  }
  // No finger: the hand bone continues the forearm at rest. That rest direction, taken into
  // the hand's own frame, is the hand's axis; it turns with the wrist.
  const Transform& rest = skeleton.rest_local[arm.hand];
  const float forearm_length = glm::length(rest.translation);
  const glm::vec3 axis_local = glm::length(arm.hand_axis) > 0.0f
                                   ? glm::normalize(arm.hand_axis)
                                   : glm::inverse(rest.rotation) * (rest.translation / forearm_length);
  const glm::quat hand_rotation = rotation_of(model[arm.hand]);
  ray.direction = glm::normalize(hand_rotation * axis_local);
  const float offset = tip_offset < 0.0f ? 0.75f * forearm_length : tip_offset;
  ray.origin = position_of(model[arm.hand]) + offset * ray.direction;
  return ray;
}

PointingError pointing_error(const Ray& ray, const glm::vec3& target) {
  const glm::vec3 to_target = target - ray.origin;
  const float along = glm::dot(to_target, ray.direction);
  PointingError error;
  // Distance to the half-line: behind its origin the nearest point is the origin itself.
  error.distance = along > 0.0f ? glm::length(to_target - along * ray.direction) : glm::length(to_target);
  const float length = glm::length(to_target);
  if (length > 1e-9f) {
    const float sine = glm::length(glm::cross(ray.direction, to_target)) / length;
    error.angle_deg = degrees(std::atan2(sine, along / length));
  }
  return error;
}

bool ConeWeightsJob::Validate() const {
  return out_weights.size() == positions.size() && !positions.empty() && half_angle_deg > 0.0f &&
         widen_step_deg > 0.0f && glm::length(target - apex) > 1e-9f;
}

bool ConeWeightsJob::Run() const {
  if (!Validate()) return false;
  const glm::vec3 axis = glm::normalize(target - apex);
  float half = half_angle_deg;
  bool widened = false;
  int inside = 0;
  for (;;) {
    // Beyond 89 degrees the cone's radius is undefined; clamp so tan stays finite.
    const float tan_half = std::tan(radians(std::min(half, 89.0f)));
    float sum = 0.0f;
    inside = 0;
    for (size_t i = 0; i < positions.size(); ++i) {
      const glm::vec3 v = positions[i] - apex;
      const float depth = glm::dot(v, axis);
      float w = 0.0f;
      if (depth > 0.0f) {
        const float radius = depth * tan_half;
        const float off_axis = glm::length(v - depth * axis);
        if (off_axis < radius) {
          const float x = 1.0f - off_axis / radius;
          w = x * x;
        }
      }
      out_weights[i] = w;
      sum += w;
      inside += w > 0.0f;
    }
    if (sum > 0.0f) {
      for (float& w : out_weights) w /= sum;
      break;
    }
    if (half >= max_half_angle_deg) break;
    half = std::min(half + widen_step_deg, max_half_angle_deg);
    widened = true;
  }
  if (out_half_angle_deg) *out_half_angle_deg = half;
  if (out_widened) *out_widened = widened;
  if (out_inside) *out_inside = inside;
  return inside > 0;
}

std::string direction_label(const glm::vec3& dir) {
  const glm::vec3 d = glm::normalize(dir);
  const float azimuth = degrees(std::atan2(d.x, d.z));  // + is the character's left
  const float elevation = degrees(std::asin(std::clamp(d.y, -1.0f, 1.0f)));
  std::string label;
  if (std::fabs(azimuth) > 110.0f) label = "behind-";
  label += azimuth > 20.0f ? "left" : azimuth < -20.0f ? "right" : "centre";
  label += elevation > 15.0f ? "-high" : elevation < -15.0f ? "-low" : "-middle";
  return label;
}

}  // namespace dx::blend

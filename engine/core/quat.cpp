#include "deixis/core/quat.hpp"

#include <algorithm>
#include <cmath>

namespace dx {

float rotation_distance_deg(const glm::quat& q1, const glm::quat& q2) {
  const glm::quat delta = glm::inverse(q1) * q2;
  // atan2 of the vector and scalar parts is accurate for tiny angles, unlike acos(w).
  const float vector_norm = std::sqrt(delta.x * delta.x + delta.y * delta.y + delta.z * delta.z);
  const float half_angle = std::atan2(vector_norm, std::fabs(delta.w));
  return degrees(2.0f * half_angle);
}

glm::quat blend_rotations(std::span<const glm::quat> rotations, std::span<const float> weights) {
  const size_t n = std::min(rotations.size(), weights.size());
  size_t reference = 0;
  for (size_t i = 1; i < n; ++i)
    if (weights[i] > weights[reference]) reference = i;
  glm::quat sum(0.0f, 0.0f, 0.0f, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    if (weights[i] <= 0.0f) continue;
    const float sign = glm::dot(rotations[i], rotations[reference]) < 0.0f ? -1.0f : 1.0f;
    sum.x += sign * weights[i] * rotations[i].x;
    sum.y += sign * weights[i] * rotations[i].y;
    sum.z += sign * weights[i] * rotations[i].z;
    sum.w += sign * weights[i] * rotations[i].w;
  }
  const float length = std::sqrt(glm::dot(sum, sum));
  if (length < 1e-12f) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  return sum * (1.0f / length);
}

SwingTwist swing_twist(const glm::quat& q, const glm::vec3& axis) {
  const glm::vec3 v(q.x, q.y, q.z);
  const glm::vec3 projected = glm::dot(v, axis) * axis;
  glm::quat twist(q.w, projected.x, projected.y, projected.z);
  const float length = std::sqrt(glm::dot(twist, twist));
  if (length < 1e-9f) {
    twist = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);  // 180-degree swing: twist is undefined, pick none
  } else {
    twist = twist * (1.0f / length);
  }
  const glm::quat swing = q * glm::inverse(twist);
  return {swing, twist};
}

glm::quat rotation_between(const glm::vec3& from, const glm::vec3& to) {
  const float d = glm::dot(from, to);
  if (d < -0.999999f) {
    glm::vec3 orthogonal = glm::cross(glm::vec3(1, 0, 0), from);
    if (glm::dot(orthogonal, orthogonal) < 1e-6f) orthogonal = glm::cross(glm::vec3(0, 1, 0), from);
    orthogonal = glm::normalize(orthogonal);
    return glm::quat(0.0f, orthogonal.x, orthogonal.y, orthogonal.z);
  }
  const glm::vec3 c = glm::cross(from, to);
  return glm::normalize(glm::quat(1.0f + d, c.x, c.y, c.z));
}

}  // namespace dx

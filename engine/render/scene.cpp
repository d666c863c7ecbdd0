#include "deixis/render/scene.hpp"

namespace dx::render {

glm::mat4 Camera::projection(float aspect) const {
  glm::mat4 p = glm::perspective(glm::radians(fov_y_deg), aspect, near_m, far_m);
  // GL clip space (z -1..1, y up) to Vulkan (z 0..1, y down).
  glm::mat4 to_vulkan(1.0f);
  to_vulkan[1][1] = -1.0f;
  to_vulkan[2][2] = 0.5f;
  to_vulkan[3][2] = 0.5f;
  return to_vulkan * p;
}

const char* debug_layer_name(DebugLayer layer) {
  switch (layer) {
    case DebugLayer::Cone: return "Pointing cone";
    case DebugLayer::Target: return "Target marker";
    case DebugLayer::FingerRay: return "Finger ray";
    case DebugLayer::Trajectory: return "Hand trajectory";
    case DebugLayer::Bounds: return "Object bounds";
    case DebugLayer::Misc: return "Other lines";
    case DebugLayer::Count: break;
  }
  return "?";
}

void DebugDraw::clear() {
  for (auto& layer : lines) layer.clear();
}

void DebugDraw::line(const glm::vec3& a, const glm::vec3& b, const glm::vec4& color, DebugLayer layer) {
  auto& out = lines[size_t(layer)];
  out.push_back({a, color});
  out.push_back({b, color});
}

void DebugDraw::polyline(std::span<const glm::vec3> points, const glm::vec4& color, DebugLayer layer) {
  for (size_t i = 1; i < points.size(); ++i) line(points[i - 1], points[i], color, layer);
}

void DebugDraw::cone(const glm::vec3& apex, const glm::vec3& direction, float length, float half_angle,
                     const glm::vec4& color, DebugLayer layer) {
  const float d = glm::length(direction);
  if (d < 1e-9f) return;
  const glm::vec3 axis = direction / d;
  const glm::vec3 helper = std::abs(axis.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  const glm::vec3 u = glm::normalize(glm::cross(axis, helper));
  const glm::vec3 v = glm::cross(axis, u);
  const glm::vec3 centre = apex + axis * length;
  const float radius = length * std::tan(half_angle);
  const int segments = 24;
  glm::vec3 previous{};
  for (int s = 0; s <= segments; ++s) {
    const float theta = 2.0f * kPi * s / segments;
    const glm::vec3 p = centre + radius * (std::cos(theta) * u + std::sin(theta) * v);
    if (s > 0) line(previous, p, color, layer);
    if (s % 6 == 0 && s < segments) line(apex, p, color, layer);
    previous = p;
  }
  line(apex, centre, color, layer);
}

void DebugDraw::marker(const glm::vec3& position, float size, const glm::vec4& color, DebugLayer layer) {
  for (int axis = 0; axis < 3; ++axis) {
    glm::vec3 offset(0.0f);
    offset[axis] = size;
    line(position - offset, position + offset, color, layer);
  }
  const int segments = 20;
  for (int s = 0; s < segments; ++s) {
    const float a = 2.0f * kPi * s / segments, b = 2.0f * kPi * (s + 1) / segments;
    line(position + size * glm::vec3(std::cos(a), 0, std::sin(a)), position + size * glm::vec3(std::cos(b), 0, std::sin(b)),
         color, layer);
  }
}

void DebugDraw::box(const glm::mat4& transform, const glm::vec4& color, DebugLayer layer) {
  glm::vec3 corners[8];
  for (int i = 0; i < 8; ++i)
    corners[i] = glm::vec3(transform * glm::vec4((i & 1) ? 0.5f : -0.5f, (i & 2) ? 0.5f : -0.5f, (i & 4) ? 0.5f : -0.5f, 1.0f));
  for (int i = 0; i < 8; ++i)
    for (int bit : {1, 2, 4})
      if (!(i & bit)) line(corners[i], corners[i | bit], color, layer);
}

size_t DebugDraw::segment_count() const {
  size_t count = 0;
  for (const auto& layer : lines) count += layer.size() / 2;
  return count;
}

}  // namespace dx::render

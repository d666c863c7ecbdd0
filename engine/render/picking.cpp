#include "deixis/render/picking.hpp"

#include <algorithm>
#include <limits>

namespace dx::render {

Ray camera_ray(const Camera& camera, float width, float height, float x, float y) {
  const glm::mat4 inverse = glm::inverse(camera.projection(width / height) * camera.view());
  const float nx = 2.0f * x / width - 1.0f;
  const float ny = 2.0f * y / height - 1.0f;  // Vulkan NDC: y down, like pixels
  const glm::vec4 near_point = inverse * glm::vec4(nx, ny, 0.0f, 1.0f);
  const glm::vec4 far_point = inverse * glm::vec4(nx, ny, 1.0f, 1.0f);
  const glm::vec3 a = glm::vec3(near_point) / near_point.w;
  const glm::vec3 b = glm::vec3(far_point) / far_point.w;
  return {camera.position, glm::normalize(b - a)};
}

std::optional<float> intersect_box(const Ray& ray, const glm::mat4& transform, const glm::vec3& lo, const glm::vec3& hi) {
  // Slab test in the box's local space; t stays in world units because the direction is not
  // renormalised after the inverse transform.
  const glm::mat4 inverse = glm::inverse(transform);
  const glm::vec3 origin(inverse * glm::vec4(ray.origin, 1.0f));
  const glm::vec3 direction(inverse * glm::vec4(ray.direction, 0.0f));
  float t_min = 0.0f, t_max = std::numeric_limits<float>::max();
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(direction[axis]) < 1e-12f) {
      if (origin[axis] < lo[axis] || origin[axis] > hi[axis]) return std::nullopt;
      continue;
    }
    float t0 = (lo[axis] - origin[axis]) / direction[axis];
    float t1 = (hi[axis] - origin[axis]) / direction[axis];
    if (t0 > t1) std::swap(t0, t1);
    t_min = std::max(t_min, t0);
    t_max = std::min(t_max, t1);
    if (t_min > t_max) return std::nullopt;
  }
  return t_min;
}

int pick_object(const Scene& scene, const Ray& ray) {
  int best = -1;
  float best_t = std::numeric_limits<float>::max();
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectDraw& o = scene.objects[i];
    if (!o.visible || !o.selectable) continue;
    if (auto t = intersect_box(ray, o.transform, o.local_min, o.local_max); t && *t < best_t) {
      best_t = *t;
      best = int(i);
    }
  }
  return best;
}

OrbitCamera OrbitCamera::from(const Camera& camera) {
  OrbitCamera orbit;
  orbit.target = camera.target;
  const glm::vec3 offset = camera.position - camera.target;
  orbit.distance = std::max(glm::length(offset), 0.05f);
  orbit.yaw = std::atan2(offset.x, offset.z);
  orbit.pitch = std::asin(std::clamp(offset.y / orbit.distance, -1.0f, 1.0f));
  return orbit;
}

void OrbitCamera::orbit(float dx, float dy) {
  yaw -= dx * 0.006f;
  pitch = std::clamp(pitch + dy * 0.006f, -1.5f, 1.5f);
}

void OrbitCamera::pan(float dx, float dy, float view_height) {
  const glm::vec3 forward = -glm::vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0, 1, 0)));
  const glm::vec3 up = glm::cross(right, forward);
  const float scale = distance / std::max(view_height, 1.0f);
  target += (-dx * right + dy * up) * scale;
}

void OrbitCamera::zoom(float steps) { distance = std::clamp(distance * std::pow(0.9f, steps), 0.1f, 200.0f); }

void OrbitCamera::apply(Camera& camera) const {
  camera.target = target;
  camera.position = target + distance * glm::vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
}

}  // namespace dx::render

#pragma once
// Click-to-select: camera rays and ray tests against object bounds (oriented boxes: each
// object's local bounds through its transform).
#include <optional>

#include "deixis/render/scene.hpp"

namespace dx::render {

struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // unit length
};

// Ray through pixel (x, y) of a width x height view (origin top-left, pixel centres at +0.5).
Ray camera_ray(const Camera& camera, float width, float height, float x, float y);

// Distance along `ray` to the box [lo, hi] seen through `transform`; nullopt when missed.
std::optional<float> intersect_box(const Ray& ray, const glm::mat4& transform, const glm::vec3& lo, const glm::vec3& hi);

// Nearest visible object hit by `ray`, -1 when none.
int pick_object(const Scene& scene, const Ray& ray);

// Orbit camera for the viewer: yaw/pitch around a target, distance, pan in the view plane.
struct OrbitCamera {
  glm::vec3 target{0.0f, 1.0f, 0.0f};
  float yaw = 0.0f;       // radians, 0 looks along -Z (camera on +Z)
  float pitch = 0.2f;     // radians, positive looks down
  float distance = 3.5f;

  static OrbitCamera from(const Camera& camera);
  void orbit(float dx_pixels, float dy_pixels);
  void pan(float dx_pixels, float dy_pixels, float view_height);
  void zoom(float wheel_steps);
  void apply(Camera& camera) const;
};

}  // namespace dx::render

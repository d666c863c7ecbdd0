#include "deixis/editor/gizmo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dx::editor {
namespace {

constexpr float kArrowStart = 0.2f;   // arrows start this far out (fraction of the length), clear of the origin
constexpr float kScaleBoxAt = 0.55f;  // scale boxes sit here on the object's axes
constexpr float kRingRadius = 1.25f;  // the yaw ring lies outside the arrows
constexpr int kRingSegments = 48;
constexpr float kPointBonus = 4.0f;   // pixels: a box or the anchor dot is that much easier to hit

const glm::vec4 kAxisColors[3] = {{0.92f, 0.16f, 0.14f, 1.0f}, {0.2f, 0.82f, 0.16f, 1.0f}, {0.18f, 0.36f, 0.95f, 1.0f}};
const glm::vec4 kRingColor{0.98f, 0.82f, 0.1f, 1.0f};
const glm::vec4 kAnchorColor{0.95f, 0.2f, 0.9f, 1.0f};

glm::vec3 unit_axis(int i) {
  glm::vec3 axis(0.0f);
  axis[i] = 1.0f;
  return axis;
}

float distance_to_segment(glm::vec2 p, glm::vec2 a, glm::vec2 b) {
  const glm::vec2 ab = b - a;
  const float len2 = glm::dot(ab, ab);
  const float t = len2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
  return glm::length(p - (a + t * ab));
}

// Pixels from `mouse` to the projected shape; infinity when it is behind the camera.
float screen_distance(const HandleShape& shape, const ViewProjection& view, glm::vec2 mouse) {
  float best = std::numeric_limits<float>::infinity();
  std::optional<glm::vec2> previous;
  for (const glm::vec3& point : shape.points) {
    const std::optional<glm::vec2> screen = view.to_screen(point);
    if (screen && shape.points.size() == 1) best = glm::length(mouse - *screen) - kPointBonus;
    if (screen && previous) best = std::min(best, distance_to_segment(mouse, *previous, *screen));
    previous = screen;
  }
  return best;
}

}  // namespace

ViewProjection ViewProjection::of(const render::Camera& camera, glm::vec2 size) {
  ViewProjection view;
  view.size = glm::max(size, glm::vec2(1.0f));
  view.camera = camera;
  view.view_proj = camera.projection(view.size.x / view.size.y) * camera.view();
  return view;
}

std::optional<glm::vec2> ViewProjection::to_screen(const glm::vec3& world) const {
  const glm::vec4 clip = view_proj * glm::vec4(world, 1.0f);
  if (clip.w <= 1e-6f) return std::nullopt;
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;  // Vulkan: y down, like pixels
  return glm::vec2((ndc.x + 1.0f) * 0.5f * size.x, (ndc.y + 1.0f) * 0.5f * size.y);
}

render::Ray ViewProjection::ray(glm::vec2 pixel) const { return render::camera_ray(camera, size.x, size.y, pixel.x, pixel.y); }

const char* handle_name(Handle handle) {
  switch (handle) {
    case Handle::MoveX: return "move_x";
    case Handle::MoveY: return "move_y";
    case Handle::MoveZ: return "move_z";
    case Handle::RotateY: return "rotate_y";
    case Handle::ScaleX: return "scale_x";
    case Handle::ScaleY: return "scale_y";
    case Handle::ScaleZ: return "scale_z";
    case Handle::Anchor: return "anchor";
    default: return "none";
  }
}

GizmoFrame gizmo_frame(const ScenarioTransform& transform, const ViewProjection& view, bool scalable,
                       std::optional<glm::vec3> anchor_world, float arrow_px) {
  GizmoFrame frame;
  frame.origin = transform.position;
  frame.rotation = glm::mat3_cast(transform.rotation());
  frame.scalable = scalable;
  frame.anchor_world = anchor_world;
  const float distance = std::max(glm::length(view.camera.position - frame.origin), 0.05f);
  const float metres_per_pixel = 2.0f * distance * std::tan(glm::radians(view.camera.fov_y_deg) * 0.5f) / view.size.y;
  frame.length = arrow_px * metres_per_pixel;
  return frame;
}

std::vector<HandleShape> handle_shapes(const GizmoFrame& frame) {
  std::vector<HandleShape> shapes;
  const float l = frame.length;
  for (int i = 0; i < 3; ++i) {
    const glm::vec3 axis = unit_axis(i);
    shapes.push_back({Handle(int(Handle::MoveX) + i), {frame.origin + kArrowStart * l * axis, frame.origin + l * axis},
                      kAxisColors[i]});
  }
  HandleShape ring{Handle::RotateY, {}, kRingColor};
  for (int s = 0; s <= kRingSegments; ++s) {
    const float a = 2.0f * glm::pi<float>() * float(s) / kRingSegments;
    ring.points.push_back(frame.origin + kRingRadius * l * glm::vec3(std::cos(a), 0.0f, -std::sin(a)));
  }
  shapes.push_back(std::move(ring));
  if (frame.scalable)
    for (int i = 0; i < 3; ++i)
      shapes.push_back({Handle(int(Handle::ScaleX) + i), {frame.origin + kScaleBoxAt * l * (frame.rotation * unit_axis(i))},
                        kAxisColors[i]});
  if (frame.anchor_world) shapes.push_back({Handle::Anchor, {*frame.anchor_world}, kAnchorColor});
  return shapes;
}

Handle hit_handle(const GizmoFrame& frame, const ViewProjection& view, glm::vec2 mouse, float tolerance_px) {
  Handle best = Handle::None;
  float best_distance = tolerance_px;
  for (const HandleShape& shape : handle_shapes(frame)) {
    const float d = screen_distance(shape, view, mouse);
    if (d <= best_distance) {
      best_distance = d;
      best = shape.handle;
    }
  }
  return best;
}

std::optional<float> closest_on_axis(const render::Ray& ray, const glm::vec3& origin, const glm::vec3& axis) {
  const glm::vec3 w = origin - ray.origin;
  const float b = glm::dot(axis, ray.direction);
  const float denominator = 1.0f - b * b;
  if (denominator < 1e-4f) return std::nullopt;  // the ray runs along the axis
  return (b * glm::dot(ray.direction, w) - glm::dot(axis, w)) / denominator;
}

std::optional<glm::vec3> intersect_plane(const render::Ray& ray, const glm::vec3& point, const glm::vec3& normal) {
  const float facing = glm::dot(ray.direction, normal);
  if (std::abs(facing) < 1e-5f) return std::nullopt;
  const float t = glm::dot(point - ray.origin, normal) / facing;
  if (t < 0.0f) return std::nullopt;
  return ray.origin + t * ray.direction;
}

float snap(float value, float step) { return step > 0.0f ? std::round(value / step) * step : value; }

float yaw_of(const glm::vec3& direction) { return std::atan2(-direction.z, direction.x); }

std::optional<glm::vec3> floor_point(const render::Ray& ray, float height) {
  return intersect_plane(ray, glm::vec3(0.0f, height, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
}

std::optional<HandleDrag> HandleDrag::begin(Handle handle, const GizmoFrame& frame, const ScenarioTransform& start,
                                            const render::Ray& ray, const glm::vec3& eye) {
  HandleDrag drag;
  drag.handle_ = handle;
  drag.frame_ = frame;
  drag.start_ = start;
  if (handle >= Handle::MoveX && handle <= Handle::MoveZ) {
    drag.axis_index_ = int(handle) - int(Handle::MoveX);
    drag.axis_ = unit_axis(drag.axis_index_);
  } else if (handle >= Handle::ScaleX && handle <= Handle::ScaleZ) {
    drag.axis_index_ = int(handle) - int(Handle::ScaleX);
    drag.axis_ = glm::normalize(frame.rotation * unit_axis(drag.axis_index_));
  }
  if (handle == Handle::RotateY) {
    const auto hit = intersect_plane(ray, frame.origin, glm::vec3(0.0f, 1.0f, 0.0f));
    if (!hit) return std::nullopt;
    drag.start_param_ = yaw_of(*hit - frame.origin);
  } else if (handle == Handle::Anchor) {
    if (!frame.anchor_world) return std::nullopt;
    drag.plane_normal_ = glm::normalize(eye - *frame.anchor_world);
    const auto hit = intersect_plane(ray, *frame.anchor_world, drag.plane_normal_);
    if (!hit) return std::nullopt;
    drag.grab_offset_ = *frame.anchor_world - *hit;
  } else if (handle != Handle::None) {
    const auto t = closest_on_axis(ray, frame.origin, drag.axis_);
    if (!t) return std::nullopt;
    // A scale box grabbed at the origin would divide by zero.
    if (handle >= Handle::ScaleX && std::abs(*t) < 1e-3f * frame.length) return std::nullopt;
    drag.start_param_ = *t;
  } else {
    return std::nullopt;
  }
  return drag;
}

ScenarioTransform HandleDrag::transform_at(const render::Ray& ray, const SnapSteps& steps) const {
  ScenarioTransform out = start_;
  if (handle_ == Handle::RotateY) {
    const auto hit = intersect_plane(ray, frame_.origin, glm::vec3(0.0f, 1.0f, 0.0f));
    if (!hit) return out;
    float delta = glm::degrees(yaw_of(*hit - frame_.origin) - start_param_);
    delta = std::remainder(delta, 360.0f);  // the short way round
    out.rotation_deg.y = start_.rotation_deg.y + delta;
    if (steps.enabled) out.rotation_deg.y = snap(out.rotation_deg.y, steps.rotate_deg);
    return out;
  }
  const auto t = closest_on_axis(ray, frame_.origin, axis_);
  if (!t) return out;
  if (handle_ >= Handle::MoveX && handle_ <= Handle::MoveZ) {
    float& coordinate = out.position[axis_index_];
    coordinate = start_.position[axis_index_] + (*t - start_param_);
    if (steps.enabled) coordinate = snap(coordinate, steps.move_m);
  } else if (handle_ >= Handle::ScaleX && handle_ <= Handle::ScaleZ) {
    float& scale = out.scale[axis_index_];
    scale = start_.scale[axis_index_] * std::max(*t / start_param_, 0.02f);  // never through zero
    if (steps.enabled) scale = std::max(snap(scale, steps.scale), steps.scale);
  }
  return out;
}

glm::vec3 HandleDrag::anchor_at(const render::Ray& ray, const SnapSteps& steps) const {
  const glm::vec3 start = frame_.anchor_world.value_or(frame_.origin);
  const auto hit = intersect_plane(ray, start, plane_normal_);
  if (!hit) return start;
  glm::vec3 anchor = *hit + grab_offset_;
  if (steps.enabled)  // anchors are small features: a tenth of the move step
    for (int i = 0; i < 3; ++i) anchor[i] = snap(anchor[i], steps.move_m * 0.1f);
  return anchor;
}

}  // namespace dx::editor

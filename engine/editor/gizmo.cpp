#include "deixis/editor/gizmo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dx::editor {
namespace {

constexpr float kArrowStart = 0.2f;   // arrows start this far out (fraction of the length), clear of the origin
constexpr float kScaleBoxAt = 0.55f;  // scale boxes sit here on the object's axes
constexpr float kRingRadius = 1.25f;  // the rotation rings lie outside the arrows
constexpr int kRingSegments = 48;
constexpr float kPointBonus = 4.0f;   // pixels: a box or the anchor dot is that much easier to hit
constexpr float kRingPenalty = 3.0f;  // pixels: an arrow beats a ring drawn across it
constexpr int kGrabSamples = 8;       // candidates per segment for grab_pixel

const glm::vec4 kAxisColors[3] = {{0.92f, 0.16f, 0.14f, 1.0f}, {0.2f, 0.82f, 0.16f, 1.0f}, {0.18f, 0.36f, 0.95f, 1.0f}};
const glm::vec4 kRingColors[3] = {{1.0f, 0.5f, 0.45f, 1.0f}, {0.55f, 0.95f, 0.45f, 1.0f}, {0.45f, 0.65f, 1.0f, 1.0f}};
const glm::vec4 kAnchorColor{0.95f, 0.2f, 0.9f, 1.0f};

glm::vec3 unit_axis(int i) {
  glm::vec3 axis(0.0f);
  axis[i] = 1.0f;
  return axis;
}

bool is_ring(Handle handle) { return handle >= Handle::RotateX && handle <= Handle::RotateZ; }

// The plane of a ring about unit `axis`: u, v with u x v = axis (u = +X about +Y, so that the
// angle about +Y is yaw_of).
void ring_basis(const glm::vec3& axis, glm::vec3& u, glm::vec3& v) {
  const glm::vec3 reference = std::abs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  u = glm::normalize(reference - glm::dot(reference, axis) * axis);
  v = glm::cross(axis, u);
}

float distance_to_segment(glm::vec2 p, glm::vec2 a, glm::vec2 b) {
  const glm::vec2 ab = b - a;
  const float len2 = glm::dot(ab, ab);
  const float t = len2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
  return glm::length(p - (a + t * ab));
}

// A handle as drawn on screen (nullopt: that point is behind the camera).
struct ScreenShape {
  Handle handle = Handle::None;
  std::vector<std::optional<glm::vec2>> points;
};

std::vector<ScreenShape> project(const GizmoFrame& frame, const ViewProjection& view) {
  std::vector<ScreenShape> projected;
  for (const HandleShape& shape : handle_shapes(frame)) {
    ScreenShape& s = projected.emplace_back(ScreenShape{shape.handle, {}});
    for (const glm::vec3& point : shape.points) s.points.push_back(view.to_screen(point));
  }
  return projected;
}

// Pixels from `mouse` to the projected shape, less a point's bonus; infinity when it is behind
// the camera.
float screen_distance(const ScreenShape& shape, glm::vec2 mouse) {
  float best = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < shape.points.size(); ++i) {
    const std::optional<glm::vec2>& p = shape.points[i];
    if (p && shape.points.size() == 1) best = glm::length(mouse - *p) - kPointBonus;
    if (p && i > 0 && shape.points[i - 1]) best = std::min(best, distance_to_segment(mouse, *shape.points[i - 1], *p));
  }
  return best;
}

// The nearest shape within `tolerance_px`, a ring ranked kRingPenalty further than it is.
Handle nearest_handle(const std::vector<ScreenShape>& shapes, glm::vec2 mouse, float tolerance_px) {
  Handle best = Handle::None;
  float best_rank = std::numeric_limits<float>::infinity();
  for (const ScreenShape& shape : shapes) {
    const float d = screen_distance(shape, mouse);
    const float rank = is_ring(shape.handle) ? d + kRingPenalty : d;
    if (d <= tolerance_px && rank < best_rank) {
      best_rank = rank;
      best = shape.handle;
    }
  }
  return best;
}

// Candidate pixels on `shape`: the point itself, or kGrabSamples along each segment.
std::vector<glm::vec2> samples(const ScreenShape& shape) {
  std::vector<glm::vec2> out;
  if (shape.points.size() == 1 && shape.points[0]) out.push_back(*shape.points[0]);
  for (size_t i = 1; i < shape.points.size(); ++i)
    if (shape.points[i - 1] && shape.points[i])
      for (int k = 0; k < kGrabSamples; ++k)
        out.push_back(glm::mix(*shape.points[i - 1], *shape.points[i], (float(k) + 0.5f) / kGrabSamples));
  return out;
}

// Where `ray` meets ring `axis`'s plane through `origin`, as an angle on it; nullopt when the
// ray misses the plane or runs (nearly) in it (the ring seen edge-on gives no angle).
std::optional<float> ring_angle(const render::Ray& ray, const glm::vec3& origin, const glm::vec3& axis) {
  if (std::abs(glm::dot(ray.direction, axis)) < 1e-3f) return std::nullopt;
  const auto hit = intersect_plane(ray, origin, axis);
  if (!hit || glm::length(*hit - origin) < 1e-6f) return std::nullopt;
  return angle_about(axis, *hit - origin);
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
    case Handle::RotateX: return "rotate_x";
    case Handle::RotateY: return "rotate_y";
    case Handle::RotateZ: return "rotate_z";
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
  for (int k = 0; k < 3; ++k) frame.ring_axes[k] = euler_ring_axis(transform.rotation_deg, k);
  frame.scalable = scalable;
  frame.anchor_world = anchor_world;
  const float distance = std::max(glm::length(view.camera.position - frame.origin), 0.05f);
  const float metres_per_pixel = 2.0f * distance * std::tan(glm::radians(view.camera.fov_y_deg) * 0.5f) / view.size.y;
  frame.length = arrow_px * metres_per_pixel;
  return frame;
}

glm::vec3 euler_ring_axis(const glm::vec3& rotation_deg, int k) {
  const glm::vec3 r = glm::radians(rotation_deg);
  const glm::quat rz = glm::angleAxis(r.z, glm::vec3(0, 0, 1));
  if (k == 0) return glm::normalize(rz * glm::angleAxis(r.y, glm::vec3(0, 1, 0)) * glm::vec3(1, 0, 0));
  if (k == 1) return glm::normalize(rz * glm::vec3(0, 1, 0));
  return glm::vec3(0, 0, 1);
}

// Drawn in this order: rings first, so that the arrows and boxes lie over them.
std::vector<HandleShape> handle_shapes(const GizmoFrame& frame) {
  std::vector<HandleShape> shapes;
  const float l = frame.length;
  for (int k = 0; k < 3; ++k) {
    if (!frame.scalable && k != 1) continue;  // the trainer only turns upright
    glm::vec3 u, v;
    ring_basis(frame.ring_axes[k], u, v);
    HandleShape ring{Handle(int(Handle::RotateX) + k), {}, kRingColors[k]};
    for (int s = 0; s <= kRingSegments; ++s) {
      const float a = 2.0f * glm::pi<float>() * float(s) / kRingSegments;
      ring.points.push_back(frame.origin + kRingRadius * l * (std::cos(a) * u + std::sin(a) * v));
    }
    shapes.push_back(std::move(ring));
  }
  for (int i = 0; i < 3; ++i) {
    const glm::vec3 axis = unit_axis(i);
    shapes.push_back({Handle(int(Handle::MoveX) + i), {frame.origin + kArrowStart * l * axis, frame.origin + l * axis},
                      kAxisColors[i]});
  }
  if (frame.scalable)
    for (int i = 0; i < 3; ++i)
      shapes.push_back({Handle(int(Handle::ScaleX) + i), {frame.origin + kScaleBoxAt * l * (frame.rotation * unit_axis(i))},
                        kAxisColors[i]});
  if (frame.anchor_world) shapes.push_back({Handle::Anchor, {*frame.anchor_world}, kAnchorColor});
  return shapes;
}

Handle hit_handle(const GizmoFrame& frame, const ViewProjection& view, glm::vec2 mouse, float tolerance_px) {
  return nearest_handle(project(frame, view), mouse, tolerance_px);
}

std::optional<glm::vec2> grab_pixel(const GizmoFrame& frame, const ViewProjection& view, Handle handle) {
  constexpr float kTolerance = 7.0f;  // hit_handle's default
  const std::vector<ScreenShape> shapes = project(frame, view);
  std::optional<glm::vec2> best;
  float best_clearance = -1.0f;
  for (const ScreenShape& shape : shapes) {
    if (shape.handle != handle) continue;
    for (const glm::vec2 p : samples(shape)) {
      if (p.x < 0.0f || p.y < 0.0f || p.x >= view.size.x || p.y >= view.size.y) continue;
      if (nearest_handle(shapes, p, kTolerance) != handle) continue;
      float clearance = std::numeric_limits<float>::infinity();
      for (const ScreenShape& other : shapes)
        if (other.handle != handle) clearance = std::min(clearance, screen_distance(other, p));
      if (clearance > best_clearance) best_clearance = clearance, best = p;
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

float angle_about(const glm::vec3& axis, const glm::vec3& direction) {
  glm::vec3 u, v;
  ring_basis(axis, u, v);
  return std::atan2(glm::dot(direction, v), glm::dot(direction, u));
}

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
  if (is_ring(handle)) {
    drag.axis_index_ = int(handle) - int(Handle::RotateX);
    drag.axis_ = frame.ring_axes[drag.axis_index_];
    const auto angle = ring_angle(ray, frame.origin, drag.axis_);
    if (!angle) return std::nullopt;
    drag.start_param_ = *angle;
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
  if (is_ring(handle_)) {
    const auto angle = ring_angle(ray, frame_.origin, axis_);
    if (!angle) return out;
    const float delta = std::remainder(glm::degrees(*angle - start_param_), 360.0f);  // the short way round
    float& turned = out.rotation_deg[axis_index_];
    turned = start_.rotation_deg[axis_index_] + delta;
    if (steps.enabled) turned = snap(turned, steps.rotate_deg);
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

#pragma once
// The editor's on-screen handles and their ray math, without a window: where each handle is
// (3-D polylines the app projects and draws, and hit-tests the mouse against in pixels), and
// how a drag turns mouse rays into a new placement.
//
//   move arrows   one per world axis (X red, Y green, Z blue): the mouse ray's closest point
//                 on the axis line moves the object along it
//   rotation rings one per Euler angle of rotation_deg (X red, Y green, Z blue, lighter than
//                 the arrows): the model matrix is T*Rz*Ry*Rx*S, so angle x turns about the
//                 world axis Rz*Ry*ex (the object's own X), angle y about Rz*ey and angle z
//                 about world Z; ring k lies around exactly the axis angle k turns about, and
//                 the signed angle the ray's hit sweeps on its plane changes angle k alone.
//                 The trainer, which stands upright, has the Y ring only (its facing)
//   scale boxes   one per object axis, on the object's own (rotated) axes: the ratio of the
//                 closest points' distances from the origin scales that axis
//   anchor dot    the point the trainer points at (magenta): dragged in the plane facing the
//                 camera through it
// Handles keep their size on screen (their length grows with the distance to the camera).
#include <optional>
#include <vector>

#include "deixis/asset/scenario.hpp"
#include "deixis/render/picking.hpp"
#include "deixis/render/scene.hpp"

namespace dx::editor {

// A camera's view of a width x height pixel viewport (origin top-left, as mouse pixels).
struct ViewProjection {
  glm::mat4 view_proj{1.0f};
  glm::vec2 size{1.0f};
  render::Camera camera;

  static ViewProjection of(const render::Camera& camera, glm::vec2 size);
  // Pixel position of a world point; nullopt behind the camera.
  std::optional<glm::vec2> to_screen(const glm::vec3& world) const;
  render::Ray ray(glm::vec2 pixel) const;
};

enum class Handle { None, MoveX, MoveY, MoveZ, RotateX, RotateY, RotateZ, ScaleX, ScaleY, ScaleZ, Anchor };
const char* handle_name(Handle handle);  // "move_x", "rotate_y", "scale_z", "anchor", "none"

// Where the handles of one placement are.
struct GizmoFrame {
  glm::vec3 origin{0.0f};
  glm::mat3 rotation{1.0f};    // the object's rotation: the scale boxes' axes
  glm::vec3 ring_axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // euler_ring_axis for x, y, z
  float length = 1.0f;         // world length of an arrow
  bool scalable = true;        // objects scale and tilt (X and Z rings); the trainer does neither
  std::optional<glm::vec3> anchor_world;  // objects only
};
// The world axis that angle `k` (0 x, 1 y, 2 z) of `rotation_deg` turns about, with R = Rz*Ry*Rx:
// Rz*Ry*ex (R's first column), Rz*ey, ez. A positive change of the angle turns right-handed
// about it.
glm::vec3 euler_ring_axis(const glm::vec3& rotation_deg, int k);

// `arrow_px`: the arrows' length on screen, about.
GizmoFrame gizmo_frame(const ScenarioTransform& transform, const ViewProjection& view, bool scalable,
                       std::optional<glm::vec3> anchor_world, float arrow_px = 110.0f);

struct HandleShape {
  Handle handle = Handle::None;
  std::vector<glm::vec3> points;  // a polyline; one point: a box or dot drawn at it
  glm::vec4 color{1.0f};
};
// Every handle of `frame` (what is drawn is what is hit-tested).
std::vector<HandleShape> handle_shapes(const GizmoFrame& frame);
// The handle under `mouse` within `tolerance_px` (boxes and the anchor win over arrows, arrows
// over rings: a ring seen edge-on crosses the arrows), else None.
Handle hit_handle(const GizmoFrame& frame, const ViewProjection& view, glm::vec2 mouse, float tolerance_px = 7.0f);
// A pixel where hit_handle answers `handle`, as far as can be from every other handle (where a
// test, or a script driving the window, grabs it); nullopt when none is on screen.
std::optional<glm::vec2> grab_pixel(const GizmoFrame& frame, const ViewProjection& view, Handle handle);

// Parameter along the line origin + t * axis (unit) of its point closest to `ray`; nullopt when
// the ray runs (nearly) parallel to the line.
std::optional<float> closest_on_axis(const render::Ray& ray, const glm::vec3& origin, const glm::vec3& axis);
std::optional<glm::vec3> intersect_plane(const render::Ray& ray, const glm::vec3& point, const glm::vec3& normal);
// `value` to the nearest multiple of `step` (step <= 0: unchanged).
float snap(float value, float step);

struct SnapSteps {
  bool enabled = false;
  float move_m = 0.1f;
  float rotate_deg = 15.0f;
  float scale = 0.1f;
};

// One drag of one handle, from the press to the release.
class HandleDrag {
 public:
  // Nullopt when the press cannot start a drag (a ray parallel to the axis, a scale box on
  // the origin).
  static std::optional<HandleDrag> begin(Handle handle, const GizmoFrame& frame, const ScenarioTransform& start,
                                         const render::Ray& ray, const glm::vec3& eye);
  Handle handle() const { return handle_; }
  // The placement for the mouse ray now (move, rotate and scale handles); the start's when
  // the ray gives no answer.
  ScenarioTransform transform_at(const render::Ray& ray, const SnapSteps& snap_steps) const;
  // The anchor's new world point (the anchor handle).
  glm::vec3 anchor_at(const render::Ray& ray, const SnapSteps& snap_steps) const;

 private:
  Handle handle_ = Handle::None;
  GizmoFrame frame_;
  ScenarioTransform start_;
  glm::vec3 axis_{1.0f, 0.0f, 0.0f};  // the dragged axis (world)
  int axis_index_ = 0;
  float start_param_ = 0.0f;           // move/scale: along the axis; rotate: angle on the ring's plane (radians)
  glm::vec3 plane_normal_{0.0f, 0.0f, 1.0f};  // anchor: faces the camera
  glm::vec3 grab_offset_{0.0f};        // anchor: from the hit to the anchor
};

// The yaw (radians) of a horizontal direction, counted as rotation_deg.y turns +X: +X is 0,
// -Z is +90 degrees.
float yaw_of(const glm::vec3& direction);
// The angle (radians) of `direction` about the unit `axis`, right-handed, from a reference
// direction on the plane that depends on the axis alone (differences are what count). About
// +Y it is yaw_of.
float angle_about(const glm::vec3& axis, const glm::vec3& direction);

// Where `ray` meets the floor plane y = height; nullopt when it never does (looking up).
std::optional<glm::vec3> floor_point(const render::Ray& ray, float height = 0.0f);

}  // namespace dx::editor

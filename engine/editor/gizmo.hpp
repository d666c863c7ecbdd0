#pragma once
// The editor's on-screen handles and their ray math, without a window: where each handle is
// (3-D polylines the app projects and draws, and hit-tests the mouse against in pixels), and
// how a drag turns mouse rays into a new placement.
//
//   move arrows   one per world axis (X red, Y green, Z blue): the mouse ray's closest point
//                 on the axis line moves the object along it
//   yaw ring      around world Y (yellow): the angle of the ray's hit on the horizontal plane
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

enum class Handle { None, MoveX, MoveY, MoveZ, RotateY, ScaleX, ScaleY, ScaleZ, Anchor };
const char* handle_name(Handle handle);  // "move_x", "rotate_y", "scale_z", "anchor", "none"

// Where the handles of one placement are.
struct GizmoFrame {
  glm::vec3 origin{0.0f};
  glm::mat3 rotation{1.0f};    // the object's rotation: the scale boxes' axes
  float length = 1.0f;         // world length of an arrow
  bool scalable = true;        // objects scale; the trainer does not
  std::optional<glm::vec3> anchor_world;  // objects only
};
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
// The handle under `mouse` within `tolerance_px` (boxes and the anchor win over lines), else None.
Handle hit_handle(const GizmoFrame& frame, const ViewProjection& view, glm::vec2 mouse, float tolerance_px = 7.0f);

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
  float start_param_ = 0.0f;           // move/scale: along the axis; rotate: angle (radians)
  glm::vec3 plane_normal_{0.0f, 0.0f, 1.0f};  // anchor: faces the camera
  glm::vec3 grab_offset_{0.0f};        // anchor: from the hit to the anchor
};

// The yaw (radians) of a horizontal direction, counted as rotation_deg.y turns +X: +X is 0,
// -Z is +90 degrees.
float yaw_of(const glm::vec3& direction);

// Where `ray` meets the floor plane y = height; nullopt when it never does (looking up).
std::optional<glm::vec3> floor_point(const render::Ray& ray, float height = 0.0f);

}  // namespace dx::editor

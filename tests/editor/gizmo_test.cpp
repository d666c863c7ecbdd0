// The handles' ray math: projection and mouse rays agree, each handle is hit where it is drawn,
// and drags along the mouse give the placement the mouse asked for.
#include <gtest/gtest.h>

#include "deixis/editor/gizmo.hpp"

namespace dx::editor {
namespace {

constexpr float kWidth = 1000.0f, kHeight = 720.0f;

ViewProjection front_view() {
  render::Camera camera;
  camera.position = {0.3f, 1.6f, 4.0f};
  camera.target = {0.0f, 0.8f, 0.0f};
  camera.fov_y_deg = 50.0f;
  return ViewProjection::of(camera, {kWidth, kHeight});
}

ScenarioTransform at(glm::vec3 position, float yaw_deg = 0.0f) {
  ScenarioTransform t;
  t.position = position;
  t.rotation_deg.y = yaw_deg;
  return t;
}

glm::vec2 pixel_of(const ViewProjection& view, const glm::vec3& p) {
  auto screen = view.to_screen(p);
  EXPECT_TRUE(screen.has_value());
  return screen.value_or(glm::vec2(-1.0f));
}

TEST(Gizmo, MouseRayPassesThroughTheProjectedPoint) {
  const ViewProjection view = front_view();
  for (const glm::vec3 p : {glm::vec3(0.0f, 1.0f, 0.0f), glm::vec3(-1.2f, 0.2f, 1.0f), glm::vec3(0.8f, 2.0f, -2.0f)}) {
    const render::Ray ray = view.ray(pixel_of(view, p));
    const glm::vec3 to_point = p - ray.origin;
    const float off_ray = glm::length(to_point - glm::dot(to_point, ray.direction) * ray.direction);
    EXPECT_LT(off_ray, 1e-3f) << p.x << "," << p.y << "," << p.z;
  }
  EXPECT_FALSE(view.to_screen({0.3f, 1.6f, 6.0f})) << "behind the camera";
}

TEST(Gizmo, ClosestPointOnAnAxis) {
  const render::Ray ray{{2.0f, 5.0f, 1.0f}, {0.0f, -1.0f, 0.0f}};  // straight down at x=2, z=1
  const auto t = closest_on_axis(ray, {0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 0.0f});
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 2.0f, 1e-5f);
  EXPECT_FALSE(closest_on_axis(ray, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f})) << "the ray runs along the axis";
  EXPECT_FLOAT_EQ(snap(0.26f, 0.1f), 0.3f);
  EXPECT_FLOAT_EQ(snap(-0.74f, 0.5f), -0.5f);
  EXPECT_FLOAT_EQ(snap(0.26f, 0.0f), 0.26f);
}

// Pixels from `pixel` to the projected polyline of `shape`.
float pixels_from_shape(const ViewProjection& view, const HandleShape& shape, glm::vec2 pixel) {
  float best = glm::length(pixel - pixel_of(view, shape.points.front()));
  for (size_t i = 1; i < shape.points.size(); ++i) {
    const glm::vec2 a = pixel_of(view, shape.points[i - 1]), b = pixel_of(view, shape.points[i]);
    const float t = glm::clamp(glm::dot(pixel - a, b - a) / std::max(glm::dot(b - a, b - a), 1e-6f), 0.0f, 1.0f);
    best = std::min(best, glm::length(pixel - (a + t * (b - a))));
  }
  return best;
}

TEST(Gizmo, EachHandleIsHitWhereItIsDrawn) {
  const ViewProjection view = front_view();
  ScenarioTransform tilted = at({0.0f, 1.0f, 0.0f}, 30.0f);
  tilted.rotation_deg.x = 20.0f;
  tilted.rotation_deg.z = -35.0f;
  const GizmoFrame frame = gizmo_frame(tilted, view, true, glm::vec3(0.0f, 1.3f, 0.0f));
  // The arrows keep their length on screen: about 110 pixels here.
  const float arrow_px = glm::length(pixel_of(view, frame.origin + frame.length * glm::vec3(0, 1, 0)) - pixel_of(view, frame.origin));
  EXPECT_NEAR(arrow_px, 110.0f, 15.0f);
  const std::vector<HandleShape> shapes = handle_shapes(frame);
  EXPECT_EQ(shapes.size(), 3u + 3u + 3u + 1u) << "rings, arrows, scale boxes, anchor";
  for (const HandleShape& shape : shapes) {
    const std::optional<glm::vec2> grab = grab_pixel(frame, view, shape.handle);
    ASSERT_TRUE(grab) << handle_name(shape.handle);
    EXPECT_LT(pixels_from_shape(view, shape, *grab), 1.0f) << handle_name(shape.handle) << " grabbed off its drawing";
    EXPECT_EQ(hit_handle(frame, view, *grab), shape.handle) << handle_name(shape.handle);
  }
  EXPECT_EQ(hit_handle(frame, view, pixel_of(view, frame.origin) + glm::vec2(300.0f, 200.0f)), Handle::None);
  const GizmoFrame trainer = gizmo_frame(at({0.0f, 0.0f, 0.0f}), view, false, std::nullopt);
  std::vector<Handle> trainer_handles;
  for (const HandleShape& shape : handle_shapes(trainer)) trainer_handles.push_back(shape.handle);
  EXPECT_EQ(trainer_handles, (std::vector<Handle>{Handle::RotateY, Handle::MoveX, Handle::MoveY, Handle::MoveZ}))
      << "the trainer moves and turns upright: no tilt rings, scale boxes or anchor";
}

TEST(Gizmo, AnArrowWinsOverARingDrawnAcrossIt) {
  const ViewProjection view = front_view();
  // Seen from the front, the untilted X ring (the YZ plane) is nearly edge-on: a line through
  // the origin over the Y arrow.
  const GizmoFrame frame = gizmo_frame(at({0.3f, 1.0f, 0.0f}), view, true, std::nullopt);
  const glm::vec2 on_y_arrow = pixel_of(view, frame.origin + 0.85f * frame.length * glm::vec3(0, 1, 0));
  const std::vector<HandleShape> shapes = handle_shapes(frame);
  ASSERT_EQ(shapes[0].handle, Handle::RotateX);
  ASSERT_LT(pixels_from_shape(view, shapes[0], on_y_arrow), 7.0f) << "the ring does cross the arrow here";
  EXPECT_EQ(hit_handle(frame, view, on_y_arrow), Handle::MoveY);
}

TEST(Gizmo, EachRingTurnsAboutTheAxisItsEulerAngleTurnsAbout) {
  const glm::vec3 angles{25.0f, 40.0f, -30.0f};
  ScenarioTransform t;
  t.rotation_deg = angles;
  const glm::mat3 r = glm::mat3_cast(t.rotation());
  const glm::vec3 rz_ey = glm::mat3_cast(glm::angleAxis(glm::radians(angles.z), glm::vec3(0, 0, 1)))[1];
  const glm::vec3 expected[3] = {r[0], rz_ey, {0, 0, 1}};  // R's first column; Rz's second; world Z
  for (int k = 0; k < 3; ++k) {
    const glm::vec3 axis = euler_ring_axis(angles, k);
    EXPECT_LT(glm::length(axis - expected[k]), 1e-5f) << "angle " << k;
    // Changing angle k alone by 7 degrees turns the whole rotation about that axis by 7 degrees.
    ScenarioTransform changed = t;
    changed.rotation_deg[k] += 7.0f;
    const glm::quat about = glm::angleAxis(glm::radians(7.0f), axis);
    EXPECT_GT(std::abs(glm::dot(changed.rotation(), about * t.rotation())), 1.0f - 1e-6f) << "angle " << k;
  }
}

// A tilted object: dragging ring k along 45 degrees of its own drawing changes angle k alone,
// by 45 degrees, and turns the object about the ring's axis (the drawn ring's normal).
TEST(Gizmo, DraggingATiltedRingChangesOnlyItsAngleByTheSweep) {
  const ViewProjection view = front_view();
  ScenarioTransform start = at({0.0f, 1.0f, 0.0f}, 40.0f);
  start.rotation_deg.x = 25.0f;
  start.rotation_deg.z = -30.0f;
  const GizmoFrame frame = gizmo_frame(start, view, true, std::nullopt);
  const std::vector<HandleShape> shapes = handle_shapes(frame);
  for (int k = 0; k < 3; ++k) {
    const HandleShape& ring = shapes[size_t(k)];
    ASSERT_EQ(ring.handle, Handle(int(Handle::RotateX) + k));
    const glm::vec3 axis = frame.ring_axes[k];
    const glm::vec3 normal = glm::normalize(glm::cross(ring.points[0] - frame.origin, ring.points[12] - frame.origin));
    EXPECT_LT(glm::length(normal - axis), 1e-4f) << handle_name(ring.handle) << " is drawn about another axis";
    const glm::vec3 from = ring.points[3], to = ring.points[9];  // 6 of 48 segments: 45 degrees on
    auto drag = HandleDrag::begin(ring.handle, frame, start, view.ray(pixel_of(view, from)), view.camera.position);
    ASSERT_TRUE(drag) << handle_name(ring.handle);
    const ScenarioTransform turned = drag->transform_at(view.ray(pixel_of(view, to)), {});
    for (int other = 0; other < 3; ++other) {
      const float expected = start.rotation_deg[other] + (other == k ? 45.0f : 0.0f);
      EXPECT_NEAR(turned.rotation_deg[other], expected, other == k ? 0.05f : 0.0f) << handle_name(ring.handle) << " angle " << other;
    }
    EXPECT_EQ(turned.position, start.position);
    const glm::quat about = glm::angleAxis(glm::radians(45.0f), axis);
    EXPECT_GT(std::abs(glm::dot(turned.rotation(), about * start.rotation())), 1.0f - 1e-5f) << handle_name(ring.handle);
    // Snapped, the angle lands on the 15 degree grid (25 + 45 = 70 -> 75 for x).
    const ScenarioTransform snapped = drag->transform_at(view.ray(pixel_of(view, to)), SnapSteps{true, 0.1f, 15.0f, 0.1f});
    EXPECT_FLOAT_EQ(snapped.rotation_deg[k], snap(start.rotation_deg[k] + 45.0f, 15.0f)) << handle_name(ring.handle);
    EXPECT_EQ(std::fmod(std::abs(snapped.rotation_deg[k]), 15.0f), 0.0f);
  }
}

TEST(Gizmo, DraggingTheXArrowMovesAlongXByTheMouseDistance) {
  const ViewProjection view = front_view();
  const ScenarioTransform start = at({0.2f, 1.0f, 0.0f});
  const GizmoFrame frame = gizmo_frame(start, view, true, std::nullopt);
  const glm::vec3 grab = frame.origin + 0.9f * frame.length * glm::vec3(1, 0, 0);
  auto drag = HandleDrag::begin(Handle::MoveX, frame, start, view.ray(pixel_of(view, grab)), view.camera.position);
  ASSERT_TRUE(drag);
  const ScenarioTransform moved = drag->transform_at(view.ray(pixel_of(view, grab + glm::vec3(0.6f, 0, 0))), {});
  EXPECT_NEAR(moved.position.x, 0.8f, 2e-3f);
  EXPECT_FLOAT_EQ(moved.position.y, start.position.y);
  EXPECT_FLOAT_EQ(moved.position.z, start.position.z);
  // The mouse off the axis (straight up on screen) still moves only along X, by its projection.
  const ScenarioTransform off = drag->transform_at(view.ray(pixel_of(view, grab) + glm::vec2(0.0f, -80.0f)), {});
  EXPECT_FLOAT_EQ(off.position.y, start.position.y);
  EXPECT_NEAR(off.position.x, start.position.x, 0.05f);
  SnapSteps snapped{true, 0.25f, 15.0f, 0.1f};
  const ScenarioTransform grid = drag->transform_at(view.ray(pixel_of(view, grab + glm::vec3(0.37f, 0, 0))), snapped);
  EXPECT_FLOAT_EQ(grid.position.x, 0.5f) << "0.57 to the 0.25 m grid";
}

TEST(Gizmo, TheRingTurnsTheYawByTheMouseAngle) {
  const ViewProjection view = front_view();
  const ScenarioTransform start = at({0.0f, 0.5f, 0.0f}, 10.0f);
  const GizmoFrame frame = gizmo_frame(start, view, true, std::nullopt);
  const float r = 1.25f * frame.length;
  const glm::vec3 east = frame.origin + glm::vec3(r, 0, 0), north = frame.origin + glm::vec3(0, 0, -r);
  auto drag = HandleDrag::begin(Handle::RotateY, frame, start, view.ray(pixel_of(view, east)), view.camera.position);
  ASSERT_TRUE(drag);
  const ScenarioTransform turned = drag->transform_at(view.ray(pixel_of(view, north)), {});
  EXPECT_NEAR(turned.rotation_deg.y, 100.0f, 0.05f) << "+X towards -Z is +90 degrees of rotation_deg.y";
  // The turned object's +X now points where the mouse is.
  const glm::vec3 x_axis = turned.rotation() * glm::vec3(1, 0, 0);
  EXPECT_NEAR(glm::degrees(yaw_of(x_axis)), 100.0f, 0.05f);
  EXPECT_FLOAT_EQ(turned.position.x, start.position.x);
}

TEST(Gizmo, AScaleBoxScalesItsObjectAxisByTheRatioOfDistances) {
  const ViewProjection view = front_view();
  const ScenarioTransform start = at({0.0f, 1.0f, 0.0f}, 90.0f);  // its +X is world -Z
  const GizmoFrame frame = gizmo_frame(start, view, true, std::nullopt);
  const glm::vec3 axis = frame.rotation * glm::vec3(1, 0, 0);
  EXPECT_NEAR(axis.z, -1.0f, 1e-5f);
  const glm::vec3 box = frame.origin + 0.55f * frame.length * axis;
  EXPECT_EQ(hit_handle(frame, view, pixel_of(view, box)), Handle::ScaleX);
  auto drag = HandleDrag::begin(Handle::ScaleX, frame, start, view.ray(pixel_of(view, box)), view.camera.position);
  ASSERT_TRUE(drag);
  const glm::vec3 twice = frame.origin + 1.1f * frame.length * axis;
  const ScenarioTransform scaled = drag->transform_at(view.ray(pixel_of(view, twice)), {});
  EXPECT_NEAR(scaled.scale.x, 2.0f, 0.01f);
  EXPECT_FLOAT_EQ(scaled.scale.y, 1.0f);
  const ScenarioTransform through = drag->transform_at(view.ray(pixel_of(view, frame.origin - axis * frame.length)), {});
  EXPECT_GT(through.scale.x, 0.0f) << "dragged past the origin the scale stays positive";
}

TEST(Gizmo, TheAnchorMovesInThePlaneFacingTheCamera) {
  const ViewProjection view = front_view();
  const ScenarioTransform start = at({0.0f, 1.0f, 0.0f});
  const glm::vec3 anchor{0.0f, 1.2f, 0.1f};
  const GizmoFrame frame = gizmo_frame(start, view, true, anchor);
  const glm::vec2 grab = pixel_of(view, anchor) + glm::vec2(2.0f, 1.0f);  // a little off the dot's centre
  auto drag = HandleDrag::begin(Handle::Anchor, frame, start, view.ray(grab), view.camera.position);
  ASSERT_TRUE(drag);
  const glm::vec2 moved_px = grab + glm::vec2(40.0f, -25.0f);
  const glm::vec3 moved = drag->anchor_at(view.ray(moved_px), {});
  EXPECT_NEAR(glm::dot(moved - anchor, glm::normalize(view.camera.position - anchor)), 0.0f, 1e-4f);
  EXPECT_LT(glm::length(pixel_of(view, moved) - (pixel_of(view, anchor) + glm::vec2(40.0f, -25.0f))), 0.5f)
      << "the dot follows the mouse, keeping where it was grabbed";
}

TEST(Gizmo, FloorPointUnderTheMouse) {
  const ViewProjection view = front_view();
  const glm::vec3 spot{0.7f, 0.0f, 1.1f};
  const auto hit = floor_point(view.ray(pixel_of(view, spot)));
  ASSERT_TRUE(hit);
  EXPECT_LT(glm::length(*hit - spot), 1e-3f);
  EXPECT_FALSE(floor_point(render::Ray{{0.0f, 1.0f, 0.0f}, {0.0f, 1.0f, 0.0f}})) << "looking up";
}

}  // namespace
}  // namespace dx::editor

#pragma once
// What the renderer draws each frame: plain data the caller owns and edits. The renderer
// keeps only GPU copies of models (Renderer::add_model); everything else is read from the
// Scene passed to Renderer::draw, so a feature (pointing, gestures) changes a pose, a debug
// line or the selection by editing this struct.
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "deixis/core/math.hpp"
#include "deixis/render/mesh_data.hpp"

namespace dx::render {

using ModelId = int;  // from Renderer::add_model

struct Camera {
  glm::vec3 position{0.0f, 1.4f, 3.5f};
  glm::vec3 target{0.0f, 1.0f, 0.0f};
  float fov_y_deg = 45.0f;
  float near_m = 0.05f;
  float far_m = 100.0f;

  glm::mat4 view() const { return glm::lookAt(position, target, glm::vec3(0, 1, 0)); }
  // Vulkan clip space: depth 0..1, y down.
  glm::mat4 projection(float aspect) const;
};

struct Lighting {
  glm::vec3 key_direction = glm::normalize(glm::vec3(-0.45f, -1.0f, -0.55f));  // light travels along it
  glm::vec3 key_color{1.0f, 0.96f, 0.9f};
  float key_intensity = 3.0f;
  glm::vec3 sky_color{0.62f, 0.7f, 0.82f};     // hemisphere ambient from above
  glm::vec3 ground_color{0.32f, 0.28f, 0.24f};  // and from below
  float ambient_intensity = 0.6f;
  glm::vec3 background{0.58f, 0.62f, 0.68f};
};

// A skinned (or rigid) glTF model placed in the world.
struct CharacterDraw {
  ModelId model = -1;
  glm::mat4 transform{1.0f};            // model space to world
  // Model-space matrix of every skeleton joint (LocalToModelJob output, without `transform`);
  // empty: the rest pose. This is how animation and pointing set the pose each frame.
  std::vector<glm::mat4> joint_model;
  bool visible = true;
};

// A scenario object: a built-in shape (unit size, scaled by transform) or a glTF model.
struct ObjectDraw {
  std::string name;
  Shape shape = Shape::Box;
  ModelId model = -1;                   // >= 0: draw this model instead of `shape`
  glm::mat4 transform{1.0f};
  glm::vec4 color{0.7f, 0.7f, 0.7f, 1.0f};  // base colour factor, linear RGBA (as in scenario files)
  glm::vec3 local_min{-0.5f};            // bounds before `transform`, for picking and the
  glm::vec3 local_max{0.5f};             // selection box (unit cube for shapes)
  bool visible = true;
  bool selectable = true;                // false: scenery (floor, walls), never picked
  glm::vec3 anchor{0.0f};                // world point the trainer points at (scenario anchor)
};

// Debug layers, each toggled from the UI (Scene::debug.enabled).
enum class DebugLayer { Cone, Target, FingerRay, Trajectory, Bounds, Misc, Count };
const char* debug_layer_name(DebugLayer layer);

struct LineVertex {
  glm::vec3 position;
  glm::vec4 color;
};

// Lines and markers drawn over the scene (no depth test, always visible). Clear and refill
// each frame; `enabled` persists.
struct DebugDraw {
  static constexpr size_t kLayers = size_t(DebugLayer::Count);
  std::array<std::vector<LineVertex>, kLayers> lines;  // two vertices per segment
  std::array<bool, kLayers> enabled{true, true, true, true, true, true};

  void clear();
  void line(const glm::vec3& a, const glm::vec3& b, const glm::vec4& color, DebugLayer layer = DebugLayer::Misc);
  void polyline(std::span<const glm::vec3> points, const glm::vec4& color, DebugLayer layer = DebugLayer::Trajectory);
  // Wire cone from `apex` along `direction`, `length` long, half-angle in radians.
  void cone(const glm::vec3& apex, const glm::vec3& direction, float length, float half_angle,
            const glm::vec4& color, DebugLayer layer = DebugLayer::Cone);
  // Three axis crosses plus a ring: a target marker of radius `size`.
  void marker(const glm::vec3& position, float size, const glm::vec4& color, DebugLayer layer = DebugLayer::Target);
  // Wire box: the unit cube [-0.5, 0.5]^3 through `transform`.
  void box(const glm::mat4& transform, const glm::vec4& color, DebugLayer layer = DebugLayer::Bounds);
  size_t segment_count() const;
};

struct Scene {
  Camera camera;
  Lighting lighting;
  std::vector<CharacterDraw> characters;
  std::vector<ObjectDraw> objects;
  int selected = -1;                 // index into objects, highlighted; -1 none
  bool ground = true;                // ground plane with the shadow
  float ground_size = 12.0f;
  DebugDraw debug;
};

}  // namespace dx::render

#pragma once
// Private to engine/editor: the state behind EditorFeature, shared by editor_feature.cpp
// (world sync, view input, handles, keys, close guard) and editor_panel.cpp (the panel).
#include <imgui.h>

#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include "deixis/editor/editor_feature.hpp"
#include "deixis/editor/gizmo.hpp"
#include "deixis/runtime/components.hpp"

namespace dx::editor {
namespace detail {

constexpr float kClickSlopPx = 4.0f;  // a press that moves less is a click, as in the frontend
constexpr ScenarioShape kShapes[] = {ScenarioShape::kBox, ScenarioShape::kSphere, ScenarioShape::kCylinder,
                                     ScenarioShape::kCone};

enum class PlaceMode { None, Shape, Prop, Trainer };

inline ImU32 to_imgui(const glm::vec4& c) { return ImGui::ColorConvertFloat4ToU32(ImVec4(c.x, c.y, c.z, c.w)); }

inline std::string format_vec3(const glm::vec3& v) { return fmt::format("{:.4f} {:.4f} {:.4f}", v.x, v.y, v.z); }

// Copies `text` into a fixed ImGui input buffer.
template <size_t N>
void fill(char (&buffer)[N], const std::string& text) {
  std::snprintf(buffer, N, "%s", text.c_str());
}

}  // namespace detail

using detail::PlaceMode;

struct EditorFeature::Impl {
  Impl(runtime::App& a, EditSession s) : app(a), session(std::move(s)) {}

  // ---- the world kept in step with the scenario (a Present-phase system) ----
  void sync(ecs::World& world);
  void rebuild_world(ecs::World& world);
  render::ModelId mesh_model(const ScenarioObject& object);
  void sync_pointing(ecs::World& world);

  // ---- the ImGui frame ----
  void draw();
  runtime::CameraView* camera_view();
  std::optional<GizmoFrame> selection_frame(const ViewProjection& view) const;
  void view_input(const ViewProjection& view);
  void press(int button, glm::vec2 mouse, const ViewProjection& view);
  void move(glm::vec2 mouse, const ViewProjection& view);
  void release(glm::vec2 mouse, const ViewProjection& view);
  void apply_drag(const render::Ray& ray);
  void click(const render::Ray& ray);
  void pick(const render::Ray& ray);
  void place_at(const render::Ray& ray);
  void draw_handles(const ViewProjection& view);
  void keys();
  void panel();
  void file_section();
  void selection_section();
  void object_fields(size_t index);
  void add_section();
  void trainer_camera_section();
  void arm_limits_section();
  void lights_section();
  void prompt();
  void trace(const ViewProjection& view);
  bool close_now(bool requested);

  // An edit's outcome: errors stay on the panel until the next action.
  void report(const Status& status, const std::string& done = "");
  uint64_t field_key() {
    if (ImGui::IsItemActivated()) field_key_ = next_key++;
    return field_key_;
  }

  runtime::App& app;
  EditSession session;
  uint64_t synced_revision = 0;
  uint64_t pointed_revision = 0;  // the revision the trainer last pointed for
  int world_selected = -1;        // the runtime's Selection as the editor last left it
  std::map<std::string, render::ModelId> meshes;  // resolved glTF path -> the renderer's copy

  Handle hovered = Handle::None;
  std::optional<HandleDrag> drag;
  uint64_t drag_key = 0;
  int press_button = -1;
  bool moved = false;
  glm::vec2 press_pos{0.0f}, last_pos{0.0f};
  uint64_t next_key = 1, field_key_ = 0;
  SnapSteps snap;
  bool editing = true;  // the Edit toggle: off, the view's mouse is the runtime's again (orbit, click to point)

  PlaceMode place = PlaceMode::None;
  int shape_choice = 0;
  char prop_buffer[512] = "";
  char rename_buffer[128] = "";
  size_t rename_for = std::numeric_limits<size_t>::max();
  bool renaming = false;  // the Name field is being typed in
  char camera_buffer[64] = "editor";
  char save_as_buffer[512] = "";
  std::string message;
  bool message_is_error = false;
  bool prompt_open = false;
  bool quit_confirmed = false;
};


}  // namespace dx::editor

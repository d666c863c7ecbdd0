// The Editor panel: file (save, save as, undo, redo), the selection's fields, adding objects,
// the trainer, cameras and lights. Every change goes through the EditSession (one undo step per
// gesture: a field's drag merges under one key from its activation).
#include <filesystem>

#include "deixis/asset/prop_path.hpp"
#include "deixis/runtime/ui_trace.hpp"
#include "editor_feature_impl.hpp"

namespace dx::editor {

namespace ui_trace = runtime::ui_trace;
using detail::fill;

void EditorFeature::Impl::panel() {
  const std::string file = std::filesystem::path(session.path()).filename().string();
  const std::string title = "Editor - " + file + (session.dirty() ? " *" : "") + "###Editor";
  ImGui::SetNextWindowPos(ImVec2(504.0f, 8.0f), ImGuiCond_FirstUseEver);  // right of the Scene and Sequence panels, over the sky
  ImGui::SetNextWindowSize(ImVec2(320.0f, 0.0f), ImGuiCond_FirstUseEver);
  ImGui::Begin(title.c_str());
  ui_trace::state("edit_typing", ImGui::GetIO().WantTextInput ? "yes" : "no");  // a text field has the keys
  file_section();
  if (!message.empty()) {
    if (message_is_error) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::TextWrapped("%s", message.c_str());
    if (message_is_error) ImGui::PopStyleColor();
  }
  if (ImGui::CollapsingHeader("Selection", ImGuiTreeNodeFlags_DefaultOpen)) selection_section();
  if (ImGui::CollapsingHeader("Add", ImGuiTreeNodeFlags_DefaultOpen)) add_section();
  if (ImGui::CollapsingHeader("Trainer and cameras")) trainer_camera_section();
  const bool arm_limits_open = ImGui::CollapsingHeader("Arm limits");
  ui_trace::item_rect("edit_arm_limits_header");
  if (arm_limits_open) arm_limits_section();
  if (ImGui::CollapsingHeader("Lights")) lights_section();
  ImGui::End();
}

void EditorFeature::Impl::file_section() {
  if (ImGui::Button("Save")) report(session.save(), "saved " + session.path());
  ui_trace::item_rect("edit_save_button");
  ImGui::SameLine();
  ImGui::BeginDisabled(!session.history().can_undo());
  if (ImGui::Button("Undo")) session.undo();
  ImGui::EndDisabled();
  if (const EditRecord* r = session.history().next_undo(); r && ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip("Undo %s (Ctrl+Z)", r->label.c_str());
  ImGui::SameLine();
  ImGui::BeginDisabled(!session.history().can_redo());
  if (ImGui::Button("Redo")) session.redo();
  ImGui::EndDisabled();
  if (const EditRecord* r = session.history().next_redo(); r && ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip("Redo %s (Ctrl+Y)", r->label.c_str());
  ImGui::SameLine();
  ImGui::Checkbox("Snap", &snap.enabled);
  ImGui::SameLine();
  ImGui::Checkbox("Edit", &editing);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Handles in the view; off: the view orbits and a click points, as without --edit");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Move %.2f m, turn %.0f deg, scale %.1f", snap.move_m, snap.rotate_deg, snap.scale);
  ImGui::SetNextItemWidth(-90.0f);
  ImGui::InputTextWithHint("##save_as", "path/to/copy.json", save_as_buffer, sizeof(save_as_buffer));
  ImGui::SameLine();
  if (ImGui::Button("Save As")) report(session.save_as(save_as_buffer), std::string("saved as ") + save_as_buffer);
}

void EditorFeature::Impl::selection_section() {
  const EditTarget selected = session.selection();
  if (selected.kind == EditTarget::None) {
    ImGui::TextDisabled("Click an object (or the trainer) to edit it");
    return;
  }
  if (selected.kind == EditTarget::Trainer) {
    ImGui::TextUnformatted("The trainer (handles: move, facing)");
    ScenarioTransform t = session.scenario().character.transform;
    const bool moved = ImGui::DragFloat3("Position", &t.position.x, 0.01f);
    if (const uint64_t key = field_key(); moved) report(session.set_transform(selected, t, key));
    return;
  }
  object_fields(selected.object);
}

// Name, placement, shape, colour, anchor and flags of object `index`.
void EditorFeature::Impl::object_fields(size_t index) {
  ScenarioObject o = session.scenario().objects[index];
  // The field shows the object's name unless the user is typing a new one.
  if (rename_for != index || (!renaming && o.name != rename_buffer)) fill(rename_buffer, o.name);
  rename_for = index;
  const bool entered = ImGui::InputText("Name", rename_buffer, sizeof(rename_buffer), ImGuiInputTextFlags_EnterReturnsTrue);
  renaming = ImGui::IsItemActive();
  if (entered || (ImGui::IsItemDeactivatedAfterEdit() && o.name != rename_buffer)) {
    report(session.rename(index, rename_buffer), std::string("renamed to ") + rename_buffer);
    fill(rename_buffer, session.scenario().objects[index].name);
  }
  const EditTarget target{EditTarget::Object, index};
  ScenarioTransform t = o.transform;
  const bool moved = ImGui::DragFloat3("Position", &t.position.x, 0.01f);
  if (const uint64_t key = field_key(); moved) report(session.set_transform(target, t, key));
  ui_trace::item_rect("edit_position_field");
  const bool turned = ImGui::DragFloat3("Rotation", &t.rotation_deg.x, 0.5f);
  if (const uint64_t key = field_key(); turned) report(session.set_transform(target, t, key));
  const bool scaled = ImGui::DragFloat3("Scale", &t.scale.x, 0.01f);
  if (const uint64_t key = field_key(); scaled) report(session.set_transform(target, t, key));
  if (o.shape != ScenarioShape::kMesh) {
    const bool sized = ImGui::DragFloat3("Size", &o.size.x, 0.01f, 0.001f, 100.0f);
    if (const uint64_t key = field_key(); sized) report(session.set_object(index, o, "size of", key));
  } else {
    ImGui::Text("Prop: %s", o.mesh.c_str());
  }
  const bool coloured = ImGui::ColorEdit4("Colour", &o.color.x);
  if (const uint64_t key = field_key(); coloured) report(session.set_object(index, o, "colour of", key));
  glm::vec3 anchor = o.anchor_local();
  const bool anchored = ImGui::DragFloat3("Anchor", &anchor.x, 0.005f);
  if (const uint64_t key = field_key(); anchored) report(session.set_anchor(index, anchor, key));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Where the trainer points, in the object's space (the magenta dot)");
  ImGui::SameLine();
  if (ImGui::SmallButton("Centre")) report(session.set_anchor(index, std::nullopt));
  bool selectable = o.selectable;
  if (ImGui::Checkbox("Selectable (a target)", &selectable)) report(session.set_selectable(index, selectable));
  if (ImGui::Button("Duplicate")) {
    auto copy = session.duplicate(index);
    report(copy ? Status{} : Status(copy.error()), "duplicated " + o.name);
  }
  ImGui::SameLine();
  if (ImGui::Button("Delete")) report(session.remove(index), "deleted " + o.name);
}

void EditorFeature::Impl::add_section() {
  static const char* const kShapeNames[] = {"box", "sphere", "cylinder", "cone"};
  ImGui::SetNextItemWidth(110.0f);
  ImGui::Combo("##shape", &shape_choice, kShapeNames, IM_ARRAYSIZE(kShapeNames));
  ImGui::SameLine();
  if (ImGui::Button("Place shape")) place = PlaceMode::Shape;
  ui_trace::item_rect("edit_place_shape_button");
  ImGui::SetNextItemWidth(-90.0f);
  ImGui::InputTextWithHint("##prop", "prop .glb/.gltf path", prop_buffer, sizeof(prop_buffer));
  ui_trace::item_rect("edit_prop_field");
  ImGui::SameLine();
  const bool place_prop = ImGui::Button("Place prop");
  ui_trace::item_rect("edit_place_prop_button");
  if (place_prop) {
    // Checked before the click, so a bad path is reported at once.
    auto checked = prop_path_for(session.path(), "prop", prop_buffer);
    report(checked ? Status{} : Status(checked.error()), "");
    if (checked) place = PlaceMode::Prop;
  }
  if (place != PlaceMode::None) {
    ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.3f, 1.0f), "Click on the floor or a surface to place it");
    ImGui::SameLine();
    if (ImGui::SmallButton("Cancel")) place = PlaceMode::None;
  }
}

void EditorFeature::Impl::trainer_camera_section() {
  if (ImGui::Button("Select trainer")) session.select({EditTarget::Trainer, 0});
  ImGui::SameLine();
  if (ImGui::Button("Place trainer")) place = PlaceMode::Trainer;
  ScenarioTransform t = session.scenario().character.transform;
  const bool turned = ImGui::DragFloat("Facing (deg)", &t.rotation_deg.y, 0.5f);
  if (const uint64_t key = field_key(); turned) report(session.set_transform({EditTarget::Trainer, 0}, t, key));
  ImGui::SetNextItemWidth(-150.0f);
  ImGui::InputText("##camera", camera_buffer, sizeof(camera_buffer));
  ImGui::SameLine();
  if (ImGui::Button("Save view as camera")) {
    if (runtime::CameraView* view = camera_view())
      report(session.save_camera(camera_buffer, view->camera.position, view->camera.target, view->camera.fov_y_deg),
             std::string("camera ") + camera_buffer + " saved");
  }
  for (const ScenarioCamera& c : session.scenario().cameras) {
    if (!ImGui::SmallButton(c.name.c_str())) continue;
    if (runtime::CameraView* view = camera_view()) {  // look through it (a view change, not an edit)
      view->camera.position = c.position;
      view->camera.target = c.target;
      view->camera.fov_y_deg = c.fov_deg;
    }
  }
}

// The trainer's arm limits (`ik_limits`, docs/scenarios.md), one field per JSON key: a field
// shows the humanoid table's value until edited, then it is written to the file (marked "*").
// The label after "###" is the ImGui id, so the mark appearing mid-drag keeps the drag.
void EditorFeature::Impl::arm_limits_section() {
  const CharacterArmLimits shown = session.scenario().character.ik_limits.value_or(CharacterArmLimits{});
  bool enabled = shown.enabled;
  if (ImGui::Checkbox("Limits on", &enabled)) report(session.set_ik_limits_enabled(enabled));
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Off: the final arm IK has no joint limits (\"enabled\": false)");
  ImGui::SameLine();  // the reset first: it stays in view when the fields run past the panel's end
  ImGui::BeginDisabled(!session.scenario().character.ik_limits);
  if (ImGui::Button("Humanoid table")) report(session.set_ik_limits(std::nullopt), "arm limits: the humanoid table");
  ui_trace::item_rect("edit_arm_limits_reset_button");
  ImGui::EndDisabled();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip("Every limit back to the humanoid table (the file's ik_limits removed)");
  const auto fields = arm_limit_fields();
  for (size_t i = 0; i < fields.size(); ++i) {
    float degrees = shown.*fields[i].member;
    const bool given = (shown.given & arm_limit_field_bit(i)) != 0;
    const std::string label = std::string(fields[i].name) + (given ? " *" : "") + "###ik_" + fields[i].name;
    const bool edited = ImGui::DragFloat(label.c_str(), &degrees, 0.5f, fields[i].min_deg, fields[i].max_deg, "%.1f");
    if (const uint64_t key = field_key(); edited) report(session.set_ik_limit(i, degrees, key));
  }
}

void EditorFeature::Impl::lights_section() {
  ScenarioLights l = session.scenario().lights;
  bool changed = false;
  const auto field = [&](bool edited) {  // one undo step per field gesture
    field_key();
    changed |= edited;
  };
  field(ImGui::DragFloat3("Key direction", &l.key_direction.x, 0.01f, -1.0f, 1.0f));
  field(ImGui::ColorEdit3("Key colour", &l.key_color.x));
  field(ImGui::DragFloat("Key intensity", &l.key_intensity, 0.02f, 0.0f, 100.0f));
  field(ImGui::ColorEdit3("Sky", &l.sky_color.x));
  field(ImGui::ColorEdit3("Ground", &l.ground_color.x));
  field(ImGui::DragFloat("Ambient", &l.ambient_intensity, 0.01f, 0.0f, 100.0f));
  if (changed) report(session.set_lights(l, field_key_));
}

}  // namespace dx::editor

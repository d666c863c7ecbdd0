#include "deixis/editor/editor_feature.hpp"

#include <GLFW/glfw3.h>
#include <imgui_internal.h>  // BringWindowToDisplayBack: the view's input window stays behind the panels

#include <filesystem>

#include "deixis/asset/gltf_import.hpp"
#include "deixis/render/picking.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/runtime/ui_trace.hpp"
#include "editor_feature_impl.hpp"

namespace dx::editor {

namespace ui_trace = runtime::ui_trace;
using detail::format_vec3;
using detail::kClickSlopPx;
using detail::kShapes;
using detail::to_imgui;

// ---- world ----------------------------------------------------------------------------------

render::ModelId EditorFeature::Impl::mesh_model(const ScenarioObject& object) {
  if (object.shape != ScenarioShape::kMesh) return -1;
  const std::string path = session.scenario().resolve(object.mesh);
  if (auto found = meshes.find(path); found != meshes.end()) return found->second;
  auto model = load_gltf(path);
  auto id = model ? app.renderer().add_model(*model) : Result<render::ModelId>(model.error());
  if (!id) {  // checked when added, so only a file changed on disk since; drawn as its bounds box
    report(make_error("{}: {}", object.name, id.error().message));
    return meshes[path] = -1;
  }
  return meshes[path] = *id;
}

void EditorFeature::Impl::rebuild_world(ecs::World& world) {
  render::Scene& scene = *world.resource<render::Scene>();
  const Scenario& s = session.scenario();
  std::vector<render::ObjectDraw> draws;
  for (const ScenarioObject& o : s.objects) draws.push_back(render::object_draw(o, mesh_model(o), app.renderer()));
  std::vector<ecs::Entity> old;
  world.each<runtime::SceneObject>([&](ecs::Entity e, runtime::SceneObject&) { old.push_back(e); });
  for (const ecs::Entity e : old) world.destroy(e);
  for (size_t i = 0; i < draws.size(); ++i) {
    const ecs::Entity e = world.create();
    world.add(e, runtime::Name{draws[i].name});
    world.add(e, runtime::SceneObject{int(i), draws[i]});
  }
  scene.objects = std::move(draws);
  const glm::mat4 trainer = s.character.transform.matrix();
  bool first = true;
  world.each<runtime::Character>([&](runtime::Character& c) {
    if (first) c.transform = trainer;
    first = false;
  });
  if (!scene.characters.empty()) scene.characters.front().transform = trainer;
  render::Lighting& light = scene.lighting;
  light.key_direction = glm::normalize(s.lights.key_direction);
  light.key_color = s.lights.key_color;
  light.key_intensity = s.lights.key_intensity;
  light.sky_color = s.lights.sky_color;
  light.ground_color = s.lights.ground_color;
  light.ambient_intensity = s.lights.ambient_intensity;
  synced_revision = session.stage_revision();
}

// The runtime's Selection follows the editor's: a selectable object is pointed at, again after
// each finished edit (not during a drag: one solve per gesture), so the author sees at once
// whether the gesture reaches.
void EditorFeature::Impl::sync_pointing(ecs::World& world) {
  runtime::Selection* selection = world.resource<runtime::Selection>();
  if (!selection || drag) return;
  // Selected elsewhere (the Scene panel's list): the editor selects it too.
  if (selection->object != world_selected) session.select_object(selection->object);
  const ScenarioObject* object = session.selected_object();
  const int wanted = object && object->selectable ? int(session.selection().object) : -1;
  if (wanted != selection->object || (wanted >= 0 && pointed_revision != session.stage_revision())) {
    selection->object = wanted;
    selection->changed = true;
  }
  world_selected = selection->object;
  pointed_revision = session.stage_revision();
}

void EditorFeature::Impl::sync(ecs::World& world) {
  if (synced_revision != session.stage_revision()) rebuild_world(world);
  sync_pointing(world);
}

// ---- view input -------------------------------------------------------------------------------

runtime::CameraView* EditorFeature::Impl::camera_view() {
  runtime::CameraView* found = nullptr;
  app.world().each<runtime::CameraView>([&](runtime::CameraView& view) {
    if (view.active && !found) found = &view;
  });
  return found;
}

std::optional<GizmoFrame> EditorFeature::Impl::selection_frame(const ViewProjection& view) const {
  const std::optional<ScenarioTransform> transform = session.selected_transform();
  if (!transform) return std::nullopt;
  const ScenarioObject* object = session.selected_object();
  return gizmo_frame(*transform, view, object != nullptr, object ? std::optional(object->anchor_world()) : std::nullopt);
}

void EditorFeature::Impl::view_input(const ViewProjection& view) {
  ImGuiIO& io = ImGui::GetIO();
  // A window over the whole view, behind every panel: the mouse over the 3-D view is the
  // editor's (ImGui then reports it captured, so the runtime's own orbit and click stay out).
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(io.DisplaySize);
  ImGui::Begin("##editor_view", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoFocusOnAppearing |
                   ImGuiWindowFlags_NoNav | ImGuiWindowFlags_NoMove);
  ImGui::BringWindowToDisplayBack(ImGui::GetCurrentWindow());
  const bool over_view = ImGui::IsWindowHovered() && !prompt_open;
  ImGui::End();
  const glm::vec2 mouse(io.MousePos.x, io.MousePos.y);
  if (!drag) {
    const std::optional<GizmoFrame> frame = selection_frame(view);
    hovered = over_view && frame ? hit_handle(*frame, view, mouse) : Handle::None;
  }
  if (over_view && press_button < 0) {
    for (int button = 0; button < 3 && press_button < 0; ++button)
      if (io.MouseClicked[button]) press(button, mouse, view);
    if (io.MouseWheel != 0.0f)
      if (runtime::CameraView* camera = camera_view()) {
        render::OrbitCamera orbit = render::OrbitCamera::from(camera->camera);
        orbit.zoom(io.MouseWheel);
        orbit.apply(camera->camera);
      }
  }
  if (press_button >= 0) move(mouse, view);
  if (press_button >= 0 && !io.MouseDown[press_button]) release(mouse, view);
}

void EditorFeature::Impl::press(int button, glm::vec2 mouse, const ViewProjection& view) {
  press_button = button;
  press_pos = last_pos = mouse;
  moved = false;
  if (button != 0 || hovered == Handle::None) return;
  const std::optional<GizmoFrame> frame = selection_frame(view);
  drag = HandleDrag::begin(hovered, *frame, *session.selected_transform(), view.ray(mouse), view.camera.position);
  if (!drag) return;
  drag_key = next_key++;
  ui_trace::event(std::string("edit drag start ") + handle_name(hovered));
}

void EditorFeature::Impl::move(glm::vec2 mouse, const ViewProjection& view) {
  if (drag) {
    if (mouse != last_pos) apply_drag(view.ray(mouse));
    last_pos = mouse;
    return;
  }
  if (!moved && glm::length(mouse - press_pos) > kClickSlopPx) moved = true;
  runtime::CameraView* camera = camera_view();
  if (moved && camera && mouse != last_pos) {
    const glm::vec2 delta = mouse - last_pos;
    render::OrbitCamera orbit = render::OrbitCamera::from(camera->camera);
    if (press_button == 0) orbit.orbit(delta.x, delta.y);
    else orbit.pan(delta.x, delta.y, view.size.y);
    orbit.apply(camera->camera);
  }
  last_pos = mouse;
}

void EditorFeature::Impl::release(glm::vec2 mouse, const ViewProjection& view) {
  if (drag) {
    ui_trace::event(std::string("edit drag end ") + handle_name(drag->handle()));
    drag.reset();
  } else if (!moved && press_button == 0) {
    click(view.ray(mouse));
  }
  press_button = -1;
}

void EditorFeature::Impl::apply_drag(const render::Ray& ray) {
  if (drag->handle() != Handle::Anchor) {
    report(session.set_transform(session.selection(), drag->transform_at(ray, snap), drag_key));
    return;
  }
  const ScenarioObject* object = session.selected_object();
  if (!object) return;
  const glm::vec3 local(glm::inverse(object->transform.matrix()) * glm::vec4(drag->anchor_at(ray, snap), 1.0f));
  report(session.set_anchor(session.selection().object, local, drag_key));
}

void EditorFeature::Impl::click(const render::Ray& ray) {
  if (place != PlaceMode::None) place_at(ray);
  else pick(ray);
}

// Nearest hit among targets first, then the trainer, then scenery: the floor and walls, which
// are behind nearly every click, are selected only where nothing else is.
void EditorFeature::Impl::pick(const render::Ray& ray) {
  const render::Scene& scene = *app.world().resource<render::Scene>();
  float best[2] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};  // targets, scenery
  int found[2] = {-1, -1};
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const render::ObjectDraw& o = scene.objects[i];
    const int kind = o.selectable ? 0 : 1;
    if (auto t = render::intersect_box(ray, o.transform, o.local_min, o.local_max); o.visible && t && *t < best[kind]) {
      best[kind] = *t;
      found[kind] = int(i);
    }
  }
  bool trainer = false;
  if (found[0] < 0 && !scene.characters.empty() && scene.characters.front().model >= 0) {
    const render::ModelInfo& info = app.renderer().model_info(scene.characters.front().model);
    trainer = render::intersect_box(ray, scene.characters.front().transform, info.bounds_min, info.bounds_max).has_value();
  }
  if (trainer) session.select({EditTarget::Trainer, 0});
  else session.select_object(found[0] >= 0 ? found[0] : found[1]);
  const ScenarioObject* object = session.selected_object();
  ui_trace::event("edit select " + std::string(object ? object->name : trainer ? "trainer" : "none"));
}

void EditorFeature::Impl::place_at(const render::Ray& ray) {
  // On the nearest surface under the mouse (a box's top, the floor), else the ground plane.
  const render::Scene& scene = *app.world().resource<render::Scene>();
  float nearest = std::numeric_limits<float>::max();
  for (const render::ObjectDraw& o : scene.objects)
    if (auto t = render::intersect_box(ray, o.transform, o.local_min, o.local_max); o.visible && t) nearest = std::min(nearest, *t);
  std::optional<glm::vec3> point = floor_point(ray);
  if (nearest < std::numeric_limits<float>::max()) point = ray.origin + nearest * ray.direction;
  if (!point) return report(make_error("place: click on the floor or a surface"));
  const PlaceMode mode = place;
  place = PlaceMode::None;
  if (mode == PlaceMode::Trainer) {
    ScenarioTransform t = session.scenario().character.transform;
    t.position = *point;
    return report(session.set_transform({EditTarget::Trainer, 0}, t), "placed the trainer");
  }
  auto added = mode == PlaceMode::Prop ? session.add_prop(prop_buffer, *point)
                                       : session.add_primitive(kShapes[shape_choice], *point);
  if (!added) return report(added.error());
  report({}, "added " + session.scenario().objects[*added].name);
}

// ---- drawing --------------------------------------------------------------------------------

void EditorFeature::Impl::draw_handles(const ViewProjection& view) {
  const std::optional<GizmoFrame> frame = selection_frame(view);
  if (!frame) return;
  ImDrawList* list = ImGui::GetBackgroundDrawList();  // over the 3-D view, under every panel
  const Handle hot = drag ? drag->handle() : hovered;
  for (const HandleShape& shape : handle_shapes(*frame)) {
    const ImU32 color = to_imgui(shape.color);
    const float thickness = shape.handle == hot ? 5.0f : 3.0f;
    std::optional<glm::vec2> previous;
    for (const glm::vec3& point : shape.points) {
      const std::optional<glm::vec2> p = view.to_screen(point);
      if (p && previous) list->AddLine({previous->x, previous->y}, {p->x, p->y}, color, thickness);
      previous = p;
    }
    if (!previous) continue;
    const ImVec2 end(previous->x, previous->y);
    const float r = thickness + 2.0f;
    if (shape.handle == Handle::Anchor) list->AddCircleFilled(end, r + 1.0f, color);
    else if (shape.handle < Handle::RotateX || shape.handle > Handle::RotateZ)  // boxes: the arrows' tips, the scale boxes
      list->AddRectFilled({end.x - r, end.y - r}, {end.x + r, end.y + r}, color);
  }
}

// ---- keys -----------------------------------------------------------------------------------

void EditorFeature::Impl::keys() {
  const ImGuiIO& io = ImGui::GetIO();
  for (const char* key : {"Z", "Y", "S"}) ui_trace::state((std::string("key_") + key).c_str(), ImGui::IsKeyDown(key[0]) ? "down" : "up");
  if (io.WantTextInput || drag || prompt_open) return;
  const bool ctrl = io.KeyCtrl;
  if (ctrl && ImGui::IsKeyPressed('Z', false)) {
    const bool done = io.KeyShift ? session.redo() : session.undo();
    ui_trace::event(std::string(io.KeyShift ? "edit redo key " : "edit undo key ") + (done ? "done" : "nothing"));
  }
  if (ctrl && ImGui::IsKeyPressed('Y', false)) ui_trace::event(std::string("edit redo key ") + (session.redo() ? "done" : "nothing"));
  if (ctrl && ImGui::IsKeyPressed('S', false)) {
    report(session.save(), "saved " + session.path());
    ui_trace::event(std::string("edit save key ") + (message_is_error ? "failed" : "done"));
  }
  const EditTarget selected = session.selection();
  if (ctrl && ImGui::IsKeyPressed('D', false) && selected.kind == EditTarget::Object) {
    auto copy = session.duplicate(selected.object);
    report(copy ? Status{} : Status(copy.error()), "duplicated");
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_DELETE, false) && selected.kind == EditTarget::Object)
    report(session.remove(selected.object), "deleted");
}

// ---- the close guard --------------------------------------------------------------------------

bool EditorFeature::Impl::close_now(bool requested) {
  if (quit_confirmed) return true;
  if (!requested) return false;
  if (!session.dirty()) return true;
  prompt_open = true;  // the prompt answers: save and quit, quit, or stay
  return false;
}

void EditorFeature::Impl::prompt() {
  if (prompt_open && !ImGui::IsPopupOpen("Unsaved changes")) ImGui::OpenPopup("Unsaved changes");
  ui_trace::state("edit_prompt", prompt_open ? "open" : "closed");
  if (!ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("%s has unsaved changes.", std::filesystem::path(session.path()).filename().c_str());
  if (ImGui::Button("Save and quit")) {
    report(session.save(), "saved " + session.path());
    quit_confirmed = !message_is_error;
    prompt_open = false;
  }
  ui_trace::item_rect("edit_save_quit_button");
  ImGui::SameLine();
  if (ImGui::Button("Quit without saving")) quit_confirmed = true, prompt_open = false;
  ui_trace::item_rect("edit_quit_button");
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) prompt_open = false;
  ui_trace::item_rect("edit_cancel_button");
  if (!prompt_open) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

// ---- the frame ------------------------------------------------------------------------------

void EditorFeature::Impl::report(const Status& status, const std::string& done) {
  if (!status) {
    message = status.message();
    message_is_error = true;
    ui_trace::event("edit error " + message);
  } else if (!done.empty()) {
    message = done;
    message_is_error = false;
  }
}

void EditorFeature::Impl::trace(const ViewProjection& view) {
  if (!ui_trace::enabled()) return;
  const ScenarioObject* object = session.selected_object();
  const EditTarget& selected = session.selection();
  ui_trace::state("edit_selection", object ? object->name.c_str() : selected.kind == EditTarget::Trainer ? "trainer" : "none");
  ui_trace::state("edit_dirty", session.dirty() ? "yes" : "no");
  ui_trace::state("edit_drag", drag ? handle_name(drag->handle()) : "none");
  ui_trace::state("edit_hover", handle_name(hovered));
  static const char* const kPlaceNames[] = {"none", "shape", "prop", "trainer"};  // PlaceMode's order
  ui_trace::state("edit_place", kPlaceNames[int(place)]);
  const auto& limits = session.scenario().character.ik_limits;  // as the file will have them
  ui_trace::state("edit_ik_limits", limits ? character_arm_limits_json(*limits).dump().c_str() : "none");
  if (const auto t = session.selected_transform()) {
    ui_trace::state("edit_position", format_vec3(t->position).c_str());
    ui_trace::state("edit_rotation", format_vec3(t->rotation_deg).c_str());
  }
  const std::optional<GizmoFrame> frame = selection_frame(view);
  for (int axis = 0; axis < 3 && frame; ++axis) {
    // Where a test grabs each arrow: near its far end, clear of the scale boxes.
    glm::vec3 direction(0.0f);
    direction[axis] = 1.0f;
    const auto grab = view.to_screen(frame->origin + 0.85f * frame->length * direction);
    const std::string name = std::string("handle_") + handle_name(Handle(int(Handle::MoveX) + axis));
    if (grab) ui_trace::state(name.c_str(), fmt::format("{:.0f} {:.0f}", grab->x, grab->y).c_str());
  }
  for (const Handle ring : {Handle::RotateX, Handle::RotateY, Handle::RotateZ}) {
    const auto grab = frame ? grab_pixel(*frame, view, ring) : std::nullopt;
    if (grab) ui_trace::state((std::string("handle_") + handle_name(ring)).c_str(), fmt::format("{:.0f} {:.0f}", grab->x, grab->y).c_str());
  }
  if (const auto origin = frame ? view.to_screen(frame->origin) : std::nullopt)
    ui_trace::state("handle_origin", fmt::format("{:.0f} {:.0f}", origin->x, origin->y).c_str());
}

void EditorFeature::Impl::draw() {
  const ImGuiIO& io = ImGui::GetIO();
  runtime::CameraView* camera = camera_view();
  if (!camera) return;
  const ViewProjection view = ViewProjection::of(camera->camera, {io.DisplaySize.x, io.DisplaySize.y});
  if (!editing) {  // the handles and the view's mouse are off; a drag in progress ends
    drag.reset();
    press_button = -1;
    hovered = Handle::None;
  }
  if (editing) view_input(view);
  const ViewProjection after = ViewProjection::of(camera->camera, {io.DisplaySize.x, io.DisplaySize.y});
  if (editing) draw_handles(after);
  keys();
  panel();
  prompt();
  trace(after);
}

EditorFeature::EditorFeature(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EditorFeature::~EditorFeature() = default;
const EditSession& EditorFeature::session() const { return impl_->session; }

std::unique_ptr<EditorFeature> EditorFeature::attach(runtime::App& app, EditSession session) {
  auto impl = std::make_unique<Impl>(app, std::move(session));
  Impl& d = *impl;
  // The stage loaded the same file: its glTF props are already on the GPU.
  const Scenario& s = d.session.scenario();
  const render::Scene& scene = app.stage().scene;
  for (size_t i = 0; i < s.objects.size() && i < scene.objects.size(); ++i)
    if (s.objects[i].shape == ScenarioShape::kMesh) d.meshes[s.resolve(s.objects[i].mesh)] = scene.objects[i].model;
  // `run --select NAME` selects it in the editor too.
  if (const runtime::Selection* selected = app.world().resource<runtime::Selection>()) {
    d.session.select_object(selected->object);
    d.world_selected = selected->object;
  }
  d.synced_revision = d.pointed_revision = d.session.stage_revision();
  app.world().add_system(ecs::Phase::Present, "editor_sync", [&d](ecs::World& w, const ecs::Tick&) { d.sync(w); });
  app.add_panel([&d] { d.draw(); });
  app.set_close_guard([&d](bool requested) { return d.close_now(requested); });
  return std::unique_ptr<EditorFeature>(new EditorFeature(std::move(impl)));
}

}  // namespace dx::editor

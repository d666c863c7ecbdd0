#include "deixis/editor/edit_session.hpp"

#include <filesystem>

#include "deixis/asset/prop_path.hpp"

namespace dx::editor {
namespace {

namespace fs = std::filesystem;

constexpr float kDefaultPrimitiveSize = 0.3f;  // metres: a hand-sized thing the trainer can point at
constexpr float kDuplicateOffset = 0.3f;       // metres along +X, so the copy is not hidden in the original

// The index the selection has after `change` (-1: its object is gone).
int index_after(int selected, const Change& change, bool forwards) {
  const auto* object = std::get_if<ObjectChange>(&change);
  if (!object || selected < 0) return selected;
  const bool had = forwards ? object->before.has_value() : object->after.has_value();
  const bool has = forwards ? object->after.has_value() : object->before.has_value();
  const int at = int(object->index);
  if (!had && has && selected >= at) return selected + 1;  // inserted before it
  if (had && !has) return selected == at ? -1 : (selected > at ? selected - 1 : selected);
  return selected;
}

// `path`, relative to `from_folder`, made relative to `to_folder` (absolute paths stay).
std::string rebase(const std::string& path, const fs::path& from_folder, const fs::path& to_folder) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (from_folder / path).lexically_normal().lexically_relative(to_folder).generic_string();
}

fs::path folder_of(const std::string& file) { return fs::absolute(file).parent_path().lexically_normal(); }

}  // namespace

Result<EditSession> EditSession::open(const std::string& path) {
  auto scenario = load_scenario(path);
  if (!scenario) return scenario.error();
  return EditSession(std::move(*scenario), path);
}

EditSession::EditSession(Scenario scenario, std::string path) : scenario_(std::move(scenario)), path_(std::move(path)) {
  scenario_.source_path = path_;
}

void EditSession::select(EditTarget target) {
  if (target.kind == EditTarget::Object && target.object >= scenario_.objects.size()) target = {};
  selection_ = target;
}

void EditSession::select_object(int index) {
  select(index < 0 ? EditTarget{} : EditTarget{EditTarget::Object, size_t(index)});
}

const ScenarioObject* EditSession::selected_object() const {
  return selection_.kind == EditTarget::Object ? &scenario_.objects[selection_.object] : nullptr;
}

std::optional<ScenarioTransform> EditSession::selected_transform() const {
  if (selection_.kind == EditTarget::Trainer) return scenario_.character.transform;
  if (const ScenarioObject* o = selected_object()) return o->transform;
  return std::nullopt;
}

void EditSession::follow_change(const Change& change, bool forwards) {
  if (selection_.kind != EditTarget::Object) return;
  const int index = index_after(int(selection_.object), change, forwards);
  select_object(index);
}

void EditSession::bump_revision(const Change& change) {
  ++revision_;
  if (!std::holds_alternative<SequenceChange>(change)) stage_revision_ = revision_;
}

Status EditSession::commit(EditRecord record) {
  Scenario trial = scenario_;
  apply_change(trial, record.change, true);
  if (Status valid = trial.validate(); !valid) return make_error("{}: {}", record.label, valid.message());
  const Change change = record.change;
  history_.push(scenario_, std::move(record));
  follow_change(change, true);
  bump_revision(change);
  return {};
}

Status EditSession::replace_object(size_t index, ScenarioObject object, std::string label, uint64_t merge_key) {
  if (index >= scenario_.objects.size()) return make_error("{}: no object #{}", label, index);
  if (object == scenario_.objects[index]) return {};  // nothing changed: no undo step
  return commit({std::move(label), ObjectChange{index, scenario_.objects[index], std::move(object)}, merge_key});
}

Result<size_t> EditSession::insert_object(ScenarioObject object, const std::string& label) {
  const size_t index = scenario_.objects.size();
  if (Status s = commit({label, ObjectChange{index, std::nullopt, std::move(object)}}); !s) return s.error();
  select_object(int(index));
  return index;
}

Status EditSession::set_transform(const EditTarget& target, const ScenarioTransform& transform, uint64_t merge_key) {
  if (target.kind == EditTarget::Trainer) {
    if (transform == scenario_.character.transform) return {};
    return commit({"place the trainer", CharacterChange{scenario_.character.transform, transform}, merge_key});
  }
  if (target.kind != EditTarget::Object || target.object >= scenario_.objects.size())
    return make_error("nothing selected to move");
  ScenarioObject object = scenario_.objects[target.object];
  object.transform = transform;
  const std::string label = "transform " + object.name;
  return replace_object(target.object, std::move(object), label, merge_key);
}

Status EditSession::set_object(size_t index, const ScenarioObject& object, const std::string& what, uint64_t merge_key) {
  if (index >= scenario_.objects.size()) return make_error("{}: no object #{}", what, index);
  return replace_object(index, object, what + " " + scenario_.objects[index].name, merge_key);
}

Status EditSession::set_anchor(size_t index, std::optional<glm::vec3> anchor_local, uint64_t merge_key) {
  if (index >= scenario_.objects.size()) return make_error("anchor: no object #{}", index);
  ScenarioObject object = scenario_.objects[index];
  object.anchor = anchor_local;
  return replace_object(index, std::move(object), "anchor of " + scenario_.objects[index].name, merge_key);
}

Status EditSession::rename(size_t index, const std::string& name) {
  if (index >= scenario_.objects.size()) return make_error("rename: no object #{}", index);
  ScenarioObject object = scenario_.objects[index];
  const std::string label = "rename " + object.name + " to '" + name + "'";
  object.name = name;
  return replace_object(index, std::move(object), label, 0);
}

Status EditSession::set_selectable(size_t index, bool selectable) {
  if (index >= scenario_.objects.size()) return make_error("selectable: no object #{}", index);
  ScenarioObject object = scenario_.objects[index];
  object.selectable = selectable;
  const std::string label = (selectable ? "make selectable " : "make scenery ") + object.name;
  return replace_object(index, std::move(object), label, 0);
}

Result<size_t> EditSession::duplicate(size_t index) {
  if (index >= scenario_.objects.size()) return make_error("duplicate: no object #{}", index);
  ScenarioObject copy = scenario_.objects[index];
  copy.name = free_object_name(copy.name);
  copy.transform.position.x += kDuplicateOffset;
  return insert_object(std::move(copy), "duplicate " + scenario_.objects[index].name);
}

Status EditSession::remove(size_t index) {
  if (index >= scenario_.objects.size()) return make_error("delete: no object #{}", index);
  return commit({"delete " + scenario_.objects[index].name, ObjectChange{index, scenario_.objects[index], std::nullopt}});
}

Result<size_t> EditSession::add_primitive(ScenarioShape shape, const glm::vec3& floor_point) {
  if (shape == ScenarioShape::kMesh) return make_error("add: a glTF prop needs a file (add_prop)");
  ScenarioObject object;
  object.shape = shape;
  object.name = free_object_name(scenario_shape_name(shape));
  object.size = glm::vec3(kDefaultPrimitiveSize);
  object.transform.position = floor_point + glm::vec3(0.0f, 0.5f * kDefaultPrimitiveSize, 0.0f);  // standing on it
  const std::string label = "add " + object.name;
  return insert_object(std::move(object), label);
}

Result<size_t> EditSession::add_prop(const std::string& file, const glm::vec3& floor_point) {
  auto relative = prop_path_for(path_, "prop", file);
  if (!relative) return relative.error();
  ScenarioObject object;
  object.shape = ScenarioShape::kMesh;
  object.mesh = *relative;
  object.name = free_object_name(fs::path(file).stem().string());
  object.transform.position = floor_point;  // glTF props usually stand on their origin
  const std::string label = "add " + object.name;
  return insert_object(std::move(object), label);
}

Status EditSession::save_camera(const std::string& name, const glm::vec3& position, const glm::vec3& target, float fov_deg) {
  ScenarioCamera camera{name, position, target, fov_deg};
  for (size_t i = 0; i < scenario_.cameras.size(); ++i) {
    if (scenario_.cameras[i].name != name) continue;
    if (scenario_.cameras[i] == camera) return {};
    return commit({"camera " + name, CameraChange{i, scenario_.cameras[i], camera}});
  }
  return commit({"camera " + name, CameraChange{scenario_.cameras.size(), std::nullopt, camera}});
}

Status EditSession::set_lights(const ScenarioLights& lights, uint64_t merge_key) {
  if (lights == scenario_.lights) return {};
  return commit({"lights", LightsChange{scenario_.lights, lights}, merge_key});
}

Status EditSession::set_ik_limits(const std::optional<CharacterArmLimits>& limits, uint64_t merge_key) {
  std::optional<CharacterArmLimits> stored;
  if (limits) {
    auto reread = reread_character_arm_limits(*limits, "arm limits", "/character/ik_limits");
    if (!reread) return reread.error();
    stored = *reread;
  }
  if (stored == scenario_.character.ik_limits) return {};
  return commit({stored ? "arm limits" : "arm limits to the humanoid table", ArmLimitsChange{scenario_.character.ik_limits, stored},
                 merge_key});
}

Status EditSession::set_ik_limit(size_t field, float degrees, uint64_t merge_key) {
  const auto fields = arm_limit_fields();
  if (field >= fields.size()) return make_error("arm limits: no field #{}", field);
  CharacterArmLimits limits = scenario_.character.ik_limits.value_or(CharacterArmLimits{});
  limits.*fields[field].member = degrees;
  limits.given |= arm_limit_field_bit(field);
  return set_ik_limits(limits, merge_key);
}

Status EditSession::set_ik_limits_enabled(bool enabled) {
  CharacterArmLimits limits = scenario_.character.ik_limits.value_or(CharacterArmLimits{});
  limits.enabled = enabled;
  limits.given |= kArmLimitsEnabledBit;
  return set_ik_limits(limits);
}

bool EditSession::undo() {
  const EditRecord* record = history_.undo(scenario_);
  if (!record) return false;
  follow_change(record->change, false);
  bump_revision(record->change);
  return true;
}

bool EditSession::redo() {
  const EditRecord* record = history_.redo(scenario_);
  if (!record) return false;
  follow_change(record->change, true);
  bump_revision(record->change);
  return true;
}

Status EditSession::save() {
  if (Status s = save_scenario(path_, scenario_); !s) return s;
  history_.mark_saved();
  return {};
}

Status EditSession::save_as(const std::string& path) {
  if (path.empty()) return make_error("save as: give a file name");
  const fs::path from = folder_of(path_), to = folder_of(path);
  Scenario moved = scenario_;
  moved.source_path = path;
  moved.character.model = rebase(moved.character.model, from, to);
  moved.character.humanoid_mapping = rebase(moved.character.humanoid_mapping, from, to);
  for (ScenarioObject& o : moved.objects)
    if (o.shape == ScenarioShape::kMesh) o.mesh = rebase(o.mesh, from, to);
  if (Status s = check_scenario_paths(moved); !s) return make_error("save as {}: {}", path, s.message());
  if (Status s = save_scenario(path, moved); !s) return s;
  // The records hold paths relative to the old folder: a history across folders would undo
  // into broken paths, so another folder starts a fresh one.
  if (from != to) history_ = EditHistory{};
  scenario_ = std::move(moved);
  path_ = path;
  history_.mark_saved();
  stage_revision_ = ++revision_;  // the props' paths changed
  return {};
}

std::string first_free_name(const std::string& stem, const std::function<bool(const std::string&)>& taken) {
  if (!taken(stem)) return stem;
  for (int n = 2;; ++n) {
    const std::string name = stem + "_" + std::to_string(n);
    if (!taken(name)) return name;
  }
}

std::string EditSession::free_object_name(const std::string& base) const {
  return first_free_name(base.empty() ? "object" : base, [&](const std::string& n) { return scenario_.object(n) != nullptr; });
}

}  // namespace dx::editor

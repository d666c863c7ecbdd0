#pragma once
// The scenario being edited: the Scenario data, its file, what is selected, and every edit
// the editor can make, each validated as the loader validates (a bad edit is refused with the
// loader's message and changes nothing) and recorded in the EditHistory for undo and redo.
// No window: the app's panel and handles call these (engine/editor/editor_feature.cpp), and
// tests/editor calls them directly.
#include <functional>
#include <optional>
#include <string>

#include "deixis/core/error.hpp"
#include "deixis/editor/edit_history.hpp"

namespace dx::editor {

// What the handles and the panel act on.
struct EditTarget {
  enum Kind { None, Object, Trainer } kind = None;
  size_t object = 0;  // Object: index into Scenario::objects
  bool operator==(const EditTarget&) const = default;
};

class EditSession {
 public:
  // Loads `path` with the strict loader (errors name the JSON path).
  static Result<EditSession> open(const std::string& path);
  EditSession(Scenario scenario, std::string path);

  const Scenario& scenario() const { return scenario_; }
  const std::string& path() const { return path_; }
  // Changes on every edit, undo, redo, open and save-as.
  uint64_t revision() const { return revision_; }
  // Changes as revision() does, except for training-sequence edits: what the app compares to
  // know when to rebuild its world from scenario() and point again (a caption typed into a
  // step restarts no gesture).
  uint64_t stage_revision() const { return stage_revision_; }
  bool dirty() const { return !history_.at_saved(); }
  const EditHistory& history() const { return history_; }

  // ---- selection ----
  const EditTarget& selection() const { return selection_; }
  void select(EditTarget target);
  void select_object(int index);  // -1 (or out of range): nothing
  const ScenarioObject* selected_object() const;
  // The selection's placement (the trainer's, or the object's); nullopt when none.
  std::optional<ScenarioTransform> selected_transform() const;

  // ---- edits (each one undo step; `merge_key` != 0 merges the frames of one gesture) ----
  Status set_transform(const EditTarget& target, const ScenarioTransform& transform, uint64_t merge_key = 0);
  // Replaces object `index` (colour, size, anchor, ...); the label names the change.
  Status set_object(size_t index, const ScenarioObject& object, const std::string& what, uint64_t merge_key = 0);
  Status set_anchor(size_t index, std::optional<glm::vec3> anchor_local, uint64_t merge_key = 0);
  Status rename(size_t index, const std::string& name);
  Status set_selectable(size_t index, bool selectable);
  // A copy beside the original (a free name "NAME_2", 0.3 m along +X); selects it.
  Result<size_t> duplicate(size_t index);
  // Refused while a training sequence points at the object (the loader's message).
  Status remove(size_t index);
  // A primitive of the default size standing on the floor at `floor_point`; selects it.
  Result<size_t> add_primitive(ScenarioShape shape, const glm::vec3& floor_point);
  // A glTF/GLB prop from `file` (absolute, or relative to the current folder), stored relative
  // to the scenario; refused outside the scenario's content folder or when it does not load.
  Result<size_t> add_prop(const std::string& file, const glm::vec3& floor_point);
  // The camera `name` (added, or replaced when it exists) at this view.
  Status save_camera(const std::string& name, const glm::vec3& position, const glm::vec3& target, float fov_deg);
  Status set_lights(const ScenarioLights& lights, uint64_t merge_key = 0);
  // The character's arm limits (`ik_limits`, docs/scenarios.md), checked and stored as the loader
  // reads their JSON back (only the fields marked in `given` are kept); none: the humanoid
  // table, the key removed (the panel's reset).
  Status set_ik_limits(const std::optional<CharacterArmLimits>& limits, uint64_t merge_key = 0);
  // One field of them, arm_limit_fields()[field] in degrees, written to the file from now on
  // (the others keep following the table unless given); `enabled`: false switches them off.
  Status set_ik_limit(size_t field, float degrees, uint64_t merge_key = 0);
  Status set_ik_limits_enabled(bool enabled);

  // ---- training sequences (edit_session_sequences.cpp; docs/scenarios.md, "Sequences") ----
  // Steps are stored as the file stores them: fields their type does not save are cleared, so
  // what the session holds is what the loader reads back.
  // A new sequence `name` holding one hold step (the loader wants at least one); returns its index.
  Result<size_t> add_sequence(const std::string& name);
  Status rename_sequence(size_t sequence, const std::string& name);
  Status remove_sequence(size_t sequence);
  // Inserts `step` before step `at` (at == the step count: appends).
  Status add_step(size_t sequence, size_t at, const SequenceStep& step);
  // Refused for a sequence's only step (the loader's message).
  Status remove_step(size_t sequence, size_t step);
  // Swaps step `step` with step `step + delta` (-1: up, +1: down).
  Status move_step(size_t sequence, size_t step, int delta);
  Status set_step(size_t sequence, size_t step, const SequenceStep& value, uint64_t merge_key = 0);
  // A name no sequence has: `base`, else base_2, base_3, ...
  std::string free_sequence_name(const std::string& base) const;

  bool undo();  // false: nothing to undo
  bool redo();

  // Writes through save_scenario (temporary file + rename): the loader's exact round trip.
  Status save();
  // Saves to `path` and edits that file from now on; relative paths in the scenario are
  // rewritten for the new folder (and must stay inside its content folder).
  Status save_as(const std::string& path);

  // A name no object has: `base`, else base_2, base_3, ...
  std::string free_object_name(const std::string& base) const;

 private:
  // Validates `record` applied to a copy; on success pushes it (applied) and bumps the revision.
  Status commit(EditRecord record);
  Status replace_object(size_t index, ScenarioObject object, std::string label, uint64_t merge_key);
  Result<size_t> insert_object(ScenarioObject object, const std::string& label);
  Status replace_sequence(size_t index, ScenarioSequence sequence, std::string label, uint64_t merge_key = 0);
  // Keeps the selection on the same object across an insertion or deletion before it.
  void follow_change(const Change& change, bool forwards);
  // A new revision() after `change` (and a new stage_revision() unless it edits a sequence).
  void bump_revision(const Change& change);

  Scenario scenario_;
  std::string path_;
  EditHistory history_;
  EditTarget selection_;
  uint64_t revision_ = 1;
  uint64_t stage_revision_ = 1;
};

// `stem`, else stem_2, stem_3, ...: the first that `taken` refuses.
std::string first_free_name(const std::string& stem, const std::function<bool(const std::string&)>& taken);

}  // namespace dx::editor

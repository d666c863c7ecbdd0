#pragma once
// The editor's undo stack: plain records of what one edit changed in a Scenario (the part
// before and after), applied forwards to redo and backwards to undo. No window, no ECS.
//
//   EditHistory history;
//   history.push(scenario, {"move pump", ObjectChange{3, before, after}});  // applies it
//   history.undo(scenario);                                                // back to `before`
//
// Records that share a non-zero merge key and target (the frames of one handle drag, the
// keystrokes of one numeric field) merge into one: one undo step per gesture.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "deixis/asset/scenario.hpp"

namespace dx::editor {

// An object replaced, inserted (no `before`) or deleted (no `after`) at `index`.
struct ObjectChange {
  size_t index = 0;
  std::optional<ScenarioObject> before, after;
};
// The trainer's placement.
struct CharacterChange {
  ScenarioTransform before, after;
};
// A camera replaced, inserted or deleted at `index`.
struct CameraChange {
  size_t index = 0;
  std::optional<ScenarioCamera> before, after;
};
struct LightsChange {
  ScenarioLights before, after;
};
// The character's arm limits (`ik_limits`; none: the humanoid table).
struct ArmLimitsChange {
  std::optional<CharacterArmLimits> before, after;
};
// A training sequence replaced (a step added, removed, moved or edited), inserted or deleted at
// `index`: a sequence is small, so each record holds it whole.
struct SequenceChange {
  size_t index = 0;
  std::optional<ScenarioSequence> before, after;
};
using Change = std::variant<ObjectChange, CharacterChange, CameraChange, LightsChange, SequenceChange, ArmLimitsChange>;

struct EditRecord {
  std::string label;      // "move pump": shown beside Undo / Redo
  Change change;
  uint64_t merge_key = 0;  // 0: never merges
};

// Applies `change` forwards (after) or backwards (before) to `scenario`. Indices must be valid
// for the direction (the history only replays records in order, so they are).
void apply_change(Scenario& scenario, const Change& change, bool forwards);

class EditHistory {
 public:
  // Applies `record` to `scenario` and pushes it, dropping what could be redone. A record with
  // the merge key and target of the last one replaces that one's `after` instead.
  void push(Scenario& scenario, EditRecord record);
  // Reverts the last record (redo re-applies it); nullptr when there is none.
  const EditRecord* undo(Scenario& scenario);
  const EditRecord* redo(Scenario& scenario);
  bool can_undo() const { return !done_.empty(); }
  bool can_redo() const { return !undone_.empty(); }
  const EditRecord* next_undo() const { return done_.empty() ? nullptr : &done_.back().record; }
  const EditRecord* next_redo() const { return undone_.empty() ? nullptr : &undone_.back().record; }
  size_t undo_depth() const { return done_.size(); }

  // The current state is what was saved (or loaded): no unsaved changes.
  void mark_saved() { saved_serial_ = current_serial(); }
  bool at_saved() const { return saved_serial_ == current_serial(); }

 private:
  struct Entry {
    EditRecord record;
    uint64_t serial = 0;  // distinct per state: a merged record gets a new one
  };
  uint64_t current_serial() const { return done_.empty() ? 0 : done_.back().serial; }
  bool merges_into_last(const EditRecord& record) const;

  std::vector<Entry> done_, undone_;
  uint64_t next_serial_ = 1;
  uint64_t saved_serial_ = 0;
};

}  // namespace dx::editor

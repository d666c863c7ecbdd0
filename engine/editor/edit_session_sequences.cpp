// EditSession's training-sequence edits: each one replaces, inserts or deletes one whole
// ScenarioSequence (a SequenceChange), validated like the loader through commit().
#include <fmt/format.h>

#include "deixis/editor/edit_session.hpp"

namespace dx::editor {
namespace {

constexpr float kNewSequenceHoldS = 1.0f;  // the first step of a new sequence: a second of standing

// Only the fields the file stores for `step.type` (scenario.cpp's step_out), so that an edit
// that changed the type leaves nothing the loader would not read back.
SequenceStep stored_fields(const SequenceStep& step) {
  SequenceStep kept;
  kept.type = step.type;
  switch (step.type) {
    case SequenceStepType::kPoint: kept.object = step.object; kept.seconds = step.seconds; break;
    case SequenceStepType::kCaption: kept.text = step.text; break;
    case SequenceStepType::kCamera: kept.camera = step.camera; break;
    case SequenceStepType::kHold:
    case SequenceStepType::kLookAtCamera:
    case SequenceStepType::kWaitClick: kept.seconds = step.seconds; break;
  }
  return kept;
}

}  // namespace

Status EditSession::replace_sequence(size_t index, ScenarioSequence sequence, std::string label, uint64_t merge_key) {
  if (index >= scenario_.sequences.size()) return make_error("{}: no sequence #{}", label, index);
  if (sequence == scenario_.sequences[index]) return {};  // nothing changed: no undo step
  return commit({std::move(label), SequenceChange{index, scenario_.sequences[index], std::move(sequence)}, merge_key});
}

std::string EditSession::free_sequence_name(const std::string& base) const {
  return first_free_name(base.empty() ? "sequence" : base, [&](const std::string& n) { return scenario_.sequence(n) != nullptr; });
}

Result<size_t> EditSession::add_sequence(const std::string& name) {
  ScenarioSequence sequence{name, {SequenceStep{SequenceStepType::kHold, "", "", "", kNewSequenceHoldS}}};
  const size_t index = scenario_.sequences.size();
  if (Status s = commit({"add sequence " + name, SequenceChange{index, std::nullopt, std::move(sequence)}}); !s)
    return s.error();
  return index;
}

Status EditSession::rename_sequence(size_t sequence, const std::string& name) {
  if (sequence >= scenario_.sequences.size()) return make_error("rename sequence: no sequence #{}", sequence);
  ScenarioSequence renamed = scenario_.sequences[sequence];
  const std::string label = "rename sequence " + renamed.name + " to '" + name + "'";
  renamed.name = name;
  return replace_sequence(sequence, std::move(renamed), label);
}

Status EditSession::remove_sequence(size_t sequence) {
  if (sequence >= scenario_.sequences.size()) return make_error("delete sequence: no sequence #{}", sequence);
  const ScenarioSequence& old = scenario_.sequences[sequence];
  return commit({"delete sequence " + old.name, SequenceChange{sequence, old, std::nullopt}});
}

Status EditSession::add_step(size_t sequence, size_t at, const SequenceStep& step) {
  if (sequence >= scenario_.sequences.size()) return make_error("add step: no sequence #{}", sequence);
  ScenarioSequence changed = scenario_.sequences[sequence];
  if (at > changed.steps.size()) return make_error("add step: {} has {} steps, no place {}", changed.name, changed.steps.size(), at);
  changed.steps.insert(changed.steps.begin() + std::ptrdiff_t(at), stored_fields(step));
  const std::string label = fmt::format("add {} step to {}", sequence_step_type_name(step.type), changed.name);
  return replace_sequence(sequence, std::move(changed), label);
}

Status EditSession::remove_step(size_t sequence, size_t step) {
  if (sequence >= scenario_.sequences.size()) return make_error("delete step: no sequence #{}", sequence);
  ScenarioSequence changed = scenario_.sequences[sequence];
  if (step >= changed.steps.size()) return make_error("delete step: {} has no step {}", changed.name, step);
  changed.steps.erase(changed.steps.begin() + std::ptrdiff_t(step));
  const std::string label = fmt::format("delete step {} of {}", step + 1, changed.name);
  return replace_sequence(sequence, std::move(changed), label);
}

Status EditSession::move_step(size_t sequence, size_t step, int delta) {
  if (sequence >= scenario_.sequences.size()) return make_error("move step: no sequence #{}", sequence);
  ScenarioSequence changed = scenario_.sequences[sequence];
  const std::ptrdiff_t to = std::ptrdiff_t(step) + delta;
  if (step >= changed.steps.size() || to < 0 || to >= std::ptrdiff_t(changed.steps.size()))
    return make_error("move step: {} has no steps {} and {}", changed.name, step + 1, to + 1);
  std::swap(changed.steps[step], changed.steps[size_t(to)]);
  const std::string label = fmt::format("move step {} of {} {}", step + 1, changed.name, delta < 0 ? "up" : "down");
  return replace_sequence(sequence, std::move(changed), label);
}

Status EditSession::set_step(size_t sequence, size_t step, const SequenceStep& value, uint64_t merge_key) {
  if (sequence >= scenario_.sequences.size()) return make_error("edit step: no sequence #{}", sequence);
  ScenarioSequence changed = scenario_.sequences[sequence];
  if (step >= changed.steps.size()) return make_error("edit step: {} has no step {}", changed.name, step);
  changed.steps[step] = stored_fields(value);
  const std::string label = fmt::format("edit step {} of {}", step + 1, changed.name);
  return replace_sequence(sequence, std::move(changed), label, merge_key);
}

}  // namespace dx::editor

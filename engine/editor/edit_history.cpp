#include "deixis/editor/edit_history.hpp"

namespace dx::editor {
namespace {

// Replaces, inserts or erases the element at `index` so that `items` holds `value` there
// (or nothing, when `value` is empty) - whether `old` was there decides insert vs replace.
template <class T>
void put(std::vector<T>& items, size_t index, const std::optional<T>& old, const std::optional<T>& value) {
  if (old && value) items[index] = *value;
  else if (value) items.insert(items.begin() + std::ptrdiff_t(index), *value);
  else if (old) items.erase(items.begin() + std::ptrdiff_t(index));
}

// Both replace the same element of a list (insertions and deletions never merge).
template <class C>
bool same_replacement(const Change& a, const Change& b) {
  const C& x = std::get<C>(a);
  const C& y = std::get<C>(b);
  return x.index == y.index && x.before && x.after && y.before && y.after;
}

// Same variant alternative and the same element.
bool same_target(const Change& a, const Change& b) {
  if (a.index() != b.index()) return false;
  if (std::holds_alternative<ObjectChange>(a)) return same_replacement<ObjectChange>(a, b);
  if (std::holds_alternative<CameraChange>(a)) return same_replacement<CameraChange>(a, b);
  if (std::holds_alternative<SequenceChange>(a)) return same_replacement<SequenceChange>(a, b);
  return true;
}

// `into`'s after becomes `from`'s after (its before stays the state before the gesture).
void take_after(Change& into, const Change& from) {
  std::visit([&](auto& target) { target.after = std::get<std::decay_t<decltype(target)>>(from).after; }, into);
}

}  // namespace

void apply_change(Scenario& scenario, const Change& change, bool forwards) {
  std::visit(
      [&](const auto& c) {
        using C = std::decay_t<decltype(c)>;
        const auto& from = forwards ? c.before : c.after;
        const auto& to = forwards ? c.after : c.before;
        if constexpr (std::is_same_v<C, ObjectChange>) put(scenario.objects, c.index, from, to);
        else if constexpr (std::is_same_v<C, CameraChange>) put(scenario.cameras, c.index, from, to);
        else if constexpr (std::is_same_v<C, SequenceChange>) put(scenario.sequences, c.index, from, to);
        else if constexpr (std::is_same_v<C, CharacterChange>) scenario.character.transform = to;
        else if constexpr (std::is_same_v<C, ArmLimitsChange>) scenario.character.ik_limits = to;
        else scenario.lights = to;
      },
      change);
}

bool EditHistory::merges_into_last(const EditRecord& record) const {
  return record.merge_key != 0 && !done_.empty() && done_.back().record.merge_key == record.merge_key &&
         same_target(done_.back().record.change, record.change);
}

void EditHistory::push(Scenario& scenario, EditRecord record) {
  apply_change(scenario, record.change, true);
  undone_.clear();
  if (merges_into_last(record)) {
    Entry& last = done_.back();
    take_after(last.record.change, record.change);
    last.serial = next_serial_++;
    return;
  }
  done_.push_back({std::move(record), next_serial_++});
}

const EditRecord* EditHistory::undo(Scenario& scenario) {
  if (done_.empty()) return nullptr;
  undone_.push_back(std::move(done_.back()));
  done_.pop_back();
  apply_change(scenario, undone_.back().record.change, false);
  return &undone_.back().record;
}

const EditRecord* EditHistory::redo(Scenario& scenario) {
  if (undone_.empty()) return nullptr;
  done_.push_back(std::move(undone_.back()));
  undone_.pop_back();
  apply_change(scenario, done_.back().record.change, true);
  return &done_.back().record;
}

}  // namespace dx::editor

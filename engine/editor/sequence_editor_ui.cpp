// The Sequence panel's editing controls (sequence_editor_ui.hpp), and EditorFeature's door to
// them: the edited session lives in EditorFeature::Impl.
#include "deixis/editor/sequence_editor_ui.hpp"

#include <imgui.h>

#include <algorithm>

#include "deixis/runtime/ui_trace.hpp"
#include "editor_feature_impl.hpp"

namespace dx::editor {
namespace {

namespace ui_trace = runtime::ui_trace;
using detail::fill;

constexpr SequenceStepType kStepTypes[] = {SequenceStepType::kPoint,     SequenceStepType::kCaption,
                                           SequenceStepType::kHold,      SequenceStepType::kWaitClick,
                                           SequenceStepType::kLookAtCamera, SequenceStepType::kCamera};
constexpr int kStepTypeCount = int(std::size(kStepTypes));
constexpr float kShortestTimedS = 0.05f;  // hold and look_at_camera need more than 0 s (the loader)
constexpr float kLongestS = 600.0f;       // the loader's limit

bool step_type_label(void*, int index, const char** label) {
  *label = sequence_step_type_name(kStepTypes[index]);
  return true;
}

int type_index(SequenceStepType type) {
  return int(std::find(std::begin(kStepTypes), std::end(kStepTypes), type) - std::begin(kStepTypes));
}

// A new step of `type` that the loader accepts in `scenario`: the first selectable object, the
// first camera, a second of time.
SequenceStep new_step(SequenceStepType type, const Scenario& scenario) {
  SequenceStep step;
  step.type = type;
  switch (type) {
    case SequenceStepType::kPoint:
      for (const ScenarioObject& o : scenario.objects)
        if (o.selectable && step.object.empty()) step.object = o.name;
      step.seconds = 0.5f;
      break;
    case SequenceStepType::kCaption: step.text = "Caption"; break;
    case SequenceStepType::kCamera: step.camera = scenario.cameras.empty() ? "" : scenario.cameras.front().name; break;
    case SequenceStepType::kHold:
    case SequenceStepType::kWaitClick:
    case SequenceStepType::kLookAtCamera: step.seconds = 1.0f; break;
  }
  return step;
}

std::string step_summary(size_t index, const SequenceStep& step) {
  const char* type = sequence_step_type_name(step.type);
  switch (step.type) {
    case SequenceStepType::kPoint: return fmt::format("{} point {} (hold {:g} s)", index + 1, step.object, step.seconds);
    case SequenceStepType::kCaption: return fmt::format("{} caption \"{}\"", index + 1, step.text);
    case SequenceStepType::kCamera: return fmt::format("{} camera {}", index + 1, step.camera);
    case SequenceStepType::kWaitClick: return fmt::format("{} wait for a click", index + 1);
    default: return fmt::format("{} {} {:g} s", index + 1, type, step.seconds);
  }
}

}  // namespace

void EditorFeature::draw_sequence_editor(size_t& chosen) { sequence_ui_.draw(impl_->session, chosen); }

void SequenceEditorUi::report(const Status& status) {
  if (status) {
    message_.clear();
    return;
  }
  message_ = status.message();
  ui_trace::event("sequence edit error " + message_);
}

uint64_t SequenceEditorUi::field_key() {
  if (ImGui::IsItemActivated()) key_ = next_key_++;
  return key_;
}

void SequenceEditorUi::draw(EditSession& session, size_t& chosen) {
  const auto& sequences = session.scenario().sequences;
  if (!sequences.empty()) chosen = std::min(chosen, sequences.size() - 1);
  ImGui::Separator();
  ImGui::TextDisabled("Edit (undo, redo and save: the Editor panel)");
  sequence_buttons(session, chosen);
  if (!message_.empty()) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", message_.c_str());
  if (sequences.empty()) return;
  step_ = std::min(step_, sequences[chosen].steps.size() - 1);
  step_list(sequences[chosen]);
  step_buttons(session, chosen);
  step_fields(session, chosen);
  ui_trace::state("sequence_steps", std::to_string(session.scenario().sequences[chosen].steps.size()).c_str());
  ui_trace::state("sequence_chosen_step", std::to_string(step_).c_str());
}

void SequenceEditorUi::sequence_buttons(EditSession& session, size_t& chosen) {
  const auto& sequences = session.scenario().sequences;
  if (ImGui::Button("New sequence")) {
    auto added = session.add_sequence(session.free_sequence_name("sequence"));
    report(added ? Status{} : Status(added.error()));
    if (added) chosen = *added, step_ = 0;
  }
  ui_trace::item_rect("sequence_new_button");
  if (sequences.empty()) return;
  ImGui::SameLine();
  if (ImGui::Button("Delete sequence")) {
    report(session.remove_sequence(chosen));
    if (chosen > 0 && chosen >= session.scenario().sequences.size()) --chosen;
    return;
  }
  // The field shows the sequence's name unless the user is typing a new one.
  if (buffers_for_ != chosen || !name_active_) fill(name_buffer_, sequences[chosen].name);
  buffers_for_ = chosen;
  const bool entered = ImGui::InputText("Name##sequence", name_buffer_, sizeof(name_buffer_), ImGuiInputTextFlags_EnterReturnsTrue);
  name_active_ = ImGui::IsItemActive();
  if (entered || (ImGui::IsItemDeactivatedAfterEdit() && sequences[chosen].name != name_buffer_)) {
    report(session.rename_sequence(chosen, name_buffer_));
    fill(name_buffer_, session.scenario().sequences[chosen].name);
  }
}

void SequenceEditorUi::step_list(const ScenarioSequence& sequence) {
  const float rows = float(std::min<size_t>(sequence.steps.size(), 8));
  ImGui::BeginChild("steps", ImVec2(0.0f, rows * ImGui::GetTextLineHeightWithSpacing() + 6.0f), true);
  for (size_t i = 0; i < sequence.steps.size(); ++i) {
    ImGui::PushID(int(i));
    if (ImGui::Selectable(step_summary(i, sequence.steps[i]).c_str(), i == step_)) step_ = i;
    ImGui::PopID();
  }
  ImGui::EndChild();
}

void SequenceEditorUi::step_buttons(EditSession& session, size_t sequence) {
  ImGui::SetNextItemWidth(110.0f);
  ImGui::Combo("##add_type", &add_type_, step_type_label, nullptr, kStepTypeCount);
  ImGui::SameLine();
  if (ImGui::Button("Add step")) {  // after the chosen step
    const Status added = session.add_step(sequence, step_ + 1, new_step(kStepTypes[add_type_], session.scenario()));
    report(added);
    if (added) ++step_;
  }
  ui_trace::item_rect("sequence_add_step_button");
  const size_t count = session.scenario().sequences[sequence].steps.size();
  ImGui::BeginDisabled(step_ == 0);
  if (ImGui::ArrowButton("##up", ImGuiDir_Up) && session.move_step(sequence, step_, -1)) --step_;
  ui_trace::item_rect("sequence_up_button");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(step_ + 1 >= count);
  if (ImGui::ArrowButton("##down", ImGuiDir_Down) && session.move_step(sequence, step_, +1)) ++step_;
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Remove step")) report(session.remove_step(sequence, step_));
}

void SequenceEditorUi::step_fields(EditSession& session, size_t sequence) {
  const SequenceStep step = session.scenario().sequences[sequence].steps[step_];
  int type = type_index(step.type);
  ImGui::SetNextItemWidth(140.0f);
  if (ImGui::Combo("Step type", &type, step_type_label, nullptr, kStepTypeCount) && kStepTypes[type] != step.type)
    report(session.set_step(sequence, step_, new_step(kStepTypes[type], session.scenario())));
  ui_trace::item_rect("sequence_step_type");
  switch (step.type) {
    case SequenceStepType::kPoint: target_field(session, sequence, step); break;
    case SequenceStepType::kCaption: caption_field(session, sequence, step); break;
    case SequenceStepType::kCamera: camera_field(session, sequence, step); break;
    default: break;
  }
  if (step.type != SequenceStepType::kCaption && step.type != SequenceStepType::kCamera)
    seconds_field(session, sequence, step);
}

void SequenceEditorUi::target_field(EditSession& session, size_t sequence, SequenceStep step) {
  if (!ImGui::BeginCombo("Point at", step.object.c_str())) return;
  for (const ScenarioObject& o : session.scenario().objects) {
    if (!o.selectable) continue;  // scenery is never a target (the loader refuses it)
    if (ImGui::Selectable(o.name.c_str(), o.name == step.object) && o.name != step.object) {
      step.object = o.name;
      report(session.set_step(sequence, step_, step));
    }
  }
  ImGui::EndCombo();
}

void SequenceEditorUi::camera_field(EditSession& session, size_t sequence, SequenceStep step) {
  if (!ImGui::BeginCombo("Cut to", step.camera.c_str())) return;
  for (const ScenarioCamera& c : session.scenario().cameras) {
    if (ImGui::Selectable(c.name.c_str(), c.name == step.camera) && c.name != step.camera) {
      step.camera = c.name;
      report(session.set_step(sequence, step_, step));
    }
  }
  ImGui::EndCombo();
}

void SequenceEditorUi::caption_field(EditSession& session, size_t sequence, SequenceStep step) {
  // The field shows the step's text unless it is being typed in (undo changes the text too).
  if (!text_active_) fill(text_buffer_, step.text);
  const bool typed = ImGui::InputText("Text", text_buffer_, sizeof(text_buffer_));
  text_active_ = ImGui::IsItemActive();
  if (const uint64_t key = field_key(); typed) {
    step.text = text_buffer_;
    report(session.set_step(sequence, step_, step, key));
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Shown at the bottom of the view from this step on; empty clears it");
}

void SequenceEditorUi::seconds_field(EditSession& session, size_t sequence, SequenceStep step) {
  const bool timed = step.type == SequenceStepType::kHold || step.type == SequenceStepType::kLookAtCamera;
  const char* label = step.type == SequenceStepType::kPoint       ? "Hold stroke (s)"
                      : step.type == SequenceStepType::kWaitClick ? "Offscreen pause (s)"
                                                                  : "Seconds";
  const bool dragged = ImGui::DragFloat(label, &step.seconds, 0.01f, timed ? kShortestTimedS : 0.0f, kLongestS, "%.2f",
                                        ImGuiSliderFlags_AlwaysClamp);
  if (const uint64_t key = field_key(); dragged) report(session.set_step(sequence, step_, step, key));
  if (step.type == SequenceStepType::kWaitClick && ImGui::IsItemHovered())
    ImGui::SetTooltip("In the app the step waits for a click; a render (nobody clicks) pauses this long");
}

}  // namespace dx::editor

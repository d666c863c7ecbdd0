#include "deixis/app/sequence_player.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "deixis/app/pointing_systems.hpp"
#include "deixis/ops/gaze.hpp"
#include "deixis/render/ui_panels.hpp"
#include "deixis/runtime/components.hpp"

namespace dx::app {
namespace {

using runtime::Character;
using runtime::CharacterPose;

constexpr float kLookFps = 30.0f;  // frames of gaze.look's motion per second (sampled in between)

bool takes_time(SequenceStepType type) { return type != SequenceStepType::kCaption && type != SequenceStepType::kCamera; }

// The gesture's time `local_s` into a point step: the stroke posture is held for `hold_s`
// (as `deixis render sequence` plays it).
double gesture_time(double local_s, double stroke_s, double hold_s) {
  if (local_s < stroke_s) return local_s;
  return local_s < stroke_s + hold_s ? stroke_s : local_s - hold_s;
}

void set_pose(ecs::World& world, const Pose& pose) {
  CharacterPose* target = nullptr;
  if (!pointing_character(world, &target)) return;
  target->local_rotations = pose.local_rotations;
  target->root_translation = pose.root_translation;
  target->source = "sequence";
}

}  // namespace

SequencePlayer::SequencePlayer(runtime::App& app, PointingSession* pointing, Scenario scenario)
    : app_(app), pointing_(pointing), scenario_(std::move(scenario)) {
  ecs::World& world = app.world();
  world.add_system(ecs::Phase::Input, "sequence_input", [this](ecs::World& w, const ecs::Tick&) { input(w); });
  world.add_system(ecs::Phase::Animate, "sequence_playback",
                   [this](ecs::World& w, const ecs::Tick& t) { animate(w, t.time); });
  app.add_panel([this] { draw_panel(); });
  app.add_overlay([this] { render::draw_caption(caption_); });  // offscreen frames too (run --sequence)
}

void SequencePlayer::edit_with(const Scenario& live, std::function<void(size_t& chosen)> editing) {
  live_ = &live;
  editing_ = std::move(editing);
}

Status SequencePlayer::play(const std::string& name) {
  const ScenarioSequence* wanted = scenario().sequence(name);
  if (!wanted) {
    std::string names;
    for (const ScenarioSequence& q : scenario().sequences) names += (names.empty() ? "" : ", ") + q.name;
    return make_error("{}: no sequence '{}' (sequences: {})", scenario().source_path, name, names.empty() ? "none" : names);
  }
  chosen_ = size_t(wanted - scenario().sequences.data());
  playing_ = *wanted;
  sequence_ = &playing_;
  current_ = 0;
  started_ = false;
  caption_.clear();
  error_.clear();
  log_.clear();
  state_ = "playing";
  return {};
}

void SequencePlayer::stop() {
  if (current_) finish("stopped");
}

void SequencePlayer::finish(const char* state, std::string error) {
  current_.reset();
  caption_.clear();
  state_ = state;
  error_ = std::move(error);
  if (!error_.empty()) std::fprintf(stderr, "deixis: sequence '%s': %s\n", sequence_->name.c_str(), error_.c_str());
}

std::string SequencePlayer::step_label(size_t index) const {
  const SequenceStep& st = sequence_->steps[index];
  const char* type = sequence_step_type_name(st.type);
  if (st.type == SequenceStepType::kPoint) return fmt::format("step {} ({} {})", index, type, st.object);
  if (st.type == SequenceStepType::kCamera) return fmt::format("step {} ({} {})", index, type, st.camera);
  return fmt::format("step {} ({})", index, type);
}

// While a sequence plays it drives the trainer: a click in the view selects nothing of its own.
void SequencePlayer::input(ecs::World& world) {
  if (!current_) return;
  std::vector<ecs::Entity> requests;
  world.each<runtime::GestureRequest>([&](ecs::Entity e, runtime::GestureRequest&) { requests.push_back(e); });
  for (ecs::Entity e : requests) world.destroy(e);
}

void SequencePlayer::animate(ecs::World& world, double time_s) {
  if (!current_) return;
  if (!started_) {
    started_ = true;
    if (!enter_steps(world, time_s) || !current_) return;
  }
  const SequenceStep& step = sequence_->steps[*current_];
  if (!perform(world, step, time_s - step_start_s_)) return;
  log_.back().end_s = time_s;
  ++*current_;
  enter_steps(world, time_s);
}

bool SequencePlayer::enter_steps(ecs::World& world, double time_s) {
  while (current_ && *current_ < sequence_->steps.size()) {
    const SequenceStep& step = sequence_->steps[*current_];
    step_start_s_ = time_s;
    log_.push_back({*current_, time_s, std::nullopt, ""});
    if (Status s = enter(world, step, time_s); !s) {
      finish("failed", fmt::format("{}: {}", step_label(*current_), s.message()));
      return false;
    }
    if (takes_time(step.type)) return true;
    log_.back().end_s = time_s;
    ++*current_;
  }
  if (current_) finish("finished");
  return true;
}

Status SequencePlayer::enter(ecs::World& world, const SequenceStep& step, double time_s) {
  step_length_s_ = step.seconds;
  continue_requested_ = false;
  switch (step.type) {
    case SequenceStepType::kCaption: caption_ = step.text; return {};
    case SequenceStepType::kCamera: return cut_to(world, step.camera);
    case SequenceStepType::kPoint: return enter_point(world, step, time_s);
    case SequenceStepType::kLookAtCamera: return enter_look(world, step);
    case SequenceStepType::kHold:
    case SequenceStepType::kWaitClick: return {};
  }
  return {};
}

Status SequencePlayer::enter_point(ecs::World& world, const SequenceStep& step, double time_s) {
  if (!pointing_) return make_error("pointing is off (--no-pointing)");
  const render::Scene* scene = world.resource<render::Scene>();
  CharacterPose* pose = nullptr;
  const Character* character = pointing_character(world, &pose);
  if (!scene || !character || !character->skeleton) return make_error("the stage has no character");
  int object = -1;
  for (size_t i = 0; i < scene->objects.size(); ++i)
    if (scene->objects[i].name == step.object) object = int(i);
  if (object < 0) return make_error("the stage has no object of that name");
  pointing_->select(scene->objects, object, PointingCharacter{character->transform, character->skeleton->size()}, time_s);
  const PointingState& state = pointing_->state();
  log_.back().status = state.status;
  if (state.status != "ok" || !state.result || !state.source)
    return make_error("{}{}", state.status, state.reason.empty() ? "" : ": " + state.reason);
  if (runtime::Selection* selection = world.resource<runtime::Selection>()) *selection = {object, false};  // the box shows
  stroke_s_ = double(state.source->stroke_frame()) / state.result->motion.frame_rate;
  step_length_s_ = state.result->motion.duration() + step.seconds;
  return {};
}

// The head turns to where the view's camera is now, the body as it stands (gaze.look); the
// camera's position goes to the plugin in the character's model space (skeleton units).
Status SequencePlayer::enter_look(ecs::World& world, const SequenceStep& step) {
  CharacterPose* pose = nullptr;
  const Character* character = pointing_character(world, &pose);
  const render::Scene* scene = world.resource<render::Scene>();
  if (!character || !character->skeleton || !scene) return make_error("the stage has no character");
  Pose standing = Pose::rest(*character->skeleton);
  if (pose->local_rotations.size() == character->skeleton->size()) {
    standing.local_rotations = pose->local_rotations;
    standing.root_translation = pose->root_translation;
  }
  glm::vec3 camera = scene->camera.position;
  world.each<runtime::CameraView>([&](runtime::CameraView& view) {
    if (view.active) camera = view.camera.position;
  });
  const float units = pointing_ && pointing_->state().source ? pointing_->state().source->units_per_metre : 1.0f;
  ops::LookRequest request;
  request.point = glm::vec3(glm::inverse(character->transform) * glm::vec4(camera, 1.0f)) * units;
  request.frame_rate = kLookFps;
  request.frames = size_t(std::lround(step.seconds * kLookFps)) + 1;
  auto looked = ops::look_at_point(app_.host(), "run", *character->skeleton, standing, request);
  if (!looked) return make_error("cannot be synthesized: {}", looked.error().message);
  look_ = std::move(looked->motion);
  return {};
}

// The scenario's camera (the edited one under --edit: a camera saved since the stage loaded
// counts), through the active view's lens limits.
Status SequencePlayer::cut_to(ecs::World& world, const std::string& name) {
  const ScenarioCamera* named = scenario().camera(name);
  if (!named) return make_error("the scenario has no camera of that name");
  world.each<runtime::CameraView>([&](runtime::CameraView& view) {
    if (!view.active) return;
    view.camera.position = named->position;
    view.camera.target = named->target;
    view.camera.fov_y_deg = named->fov_deg;
  });
  return {};
}

bool SequencePlayer::perform(ecs::World& world, const SequenceStep& step, double local_s) {
  switch (step.type) {
    case SequenceStepType::kPoint: {
      const PointingState& state = pointing_->state();
      if (!state.start_time) return true;  // cleared meanwhile (the database reloaded)
      if (auto pose = pointing_->pose(*state.start_time + gesture_time(local_s, stroke_s_, step.seconds))) set_pose(world, *pose);
      return local_s >= step_length_s_;
    }
    case SequenceStepType::kLookAtCamera:
      set_pose(world, sample(look_, std::min(local_s, look_.duration())));
      return local_s >= step_length_s_;
    case SequenceStepType::kWaitClick:
      // Offscreen nobody clicks: a pause of offscreen_s, as `deixis render sequence` makes it.
      return app_.windowed() ? continue_requested_ : local_s >= step_length_s_;
    default: return local_s >= step_length_s_;
  }
}

nlohmann::ordered_json SequencePlayer::report_json() const {
  nlohmann::ordered_json steps = nlohmann::ordered_json::array();
  for (const StepLog& s : log_) {
    nlohmann::ordered_json j = {{"index", s.index},
                                {"type", sequence_step_type_name(sequence_->steps[s.index].type)},
                                {"start_s", s.start_s},
                                {"end_s", s.end_s ? nlohmann::ordered_json(*s.end_s) : nlohmann::ordered_json()}};
    if (!s.status.empty()) j["status"] = s.status;
    steps.push_back(std::move(j));
  }
  return {{"sequence", sequence_ ? sequence_->name : ""}, {"state", state_}, {"error", error_}, {"steps", steps}};
}

void SequencePlayer::draw_panel() {
  const bool waiting = current_ && sequence_->steps[*current_].type == SequenceStepType::kWaitClick;
  if (waiting) {
    const ImGuiIO& io = ImGui::GetIO();
    const bool key = !io.WantCaptureKeyboard && (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space), false) ||
                                                 ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Enter), false));
    if (key || (ImGui::IsMouseClicked(0) && !io.WantCaptureMouse)) continue_requested_ = true;
  }
  ImGui::SetNextWindowPos(ImVec2(236, 8), ImGuiCond_FirstUseEver);  // right of the Scene panel
  ImGui::SetNextWindowSize(ImVec2(260, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("Sequence");
  const auto& sequences = scenario().sequences;
  if (sequences.empty()) ImGui::TextDisabled("(the scenario has no sequences)");
  for (size_t i = 0; i < sequences.size(); ++i)
    if (ImGui::Selectable(sequences[i].name.c_str(), i == chosen_)) chosen_ = i;
  if (chosen_ < sequences.size() && !current_ && ImGui::Button("Play")) (void)play(sequences[chosen_].name);
  if (current_ && ImGui::Button("Stop")) stop();
  if (sequence_) {
    ImGui::Text("%s: %s", sequence_->name.c_str(), state_.c_str());
    if (current_ && *current_ < sequence_->steps.size())
      ImGui::Text("%zu/%zu %s", *current_ + 1, sequence_->steps.size(), step_label(*current_).c_str());
  }
  if (waiting) {
    if (ImGui::Button("Continue")) continue_requested_ = true;
    ImGui::SameLine();
    ImGui::TextDisabled("or click the view, Space, Enter");
  }
  if (!error_.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.3f, 1.0f), "%s", error_.c_str());
  if (editing_ && !current_) editing_(chosen_);
  ImGui::End();
}

}  // namespace dx::app

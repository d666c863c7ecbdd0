#include "deixis/app/demonstration_feature.hpp"

#include <cmath>

#include <fmt/format.h>
#include <imgui.h>
#include <spdlog/spdlog.h>

#include "deixis/anim/fk.hpp"
#include "deixis/runtime/components.hpp"
#include "deixis/runtime/ui_trace.hpp"

namespace dx::app {
namespace {

using demo::Command;
using demo::SessionState;

// Keys (GLFW key codes: Dear ImGui 1.86 indexes its key state by the backend's codes).
struct KeyCommand {
  int key;
  Command command;
  const char* label;
};
constexpr KeyCommand kKeys[] = {
    {'A', Command::ToggleRecording, "A"},  {'B', Command::PlayCandidate, "B"},
    {'=', Command::Create, "+"},           {334 /* keypad + */, Command::Create, "+"},
    {'1', Command::Refine, "1"},           {'2', Command::Replace, "2"},
    {'-', Command::Delete, "-"},           {333 /* keypad - */, Command::Delete, "-"},
    {268 /* Home */, Command::Discard, "Home"}, {'U', Command::Undo, "U"},
    {265 /* Up */, Command::PreviousCluster, "Up"}, {264 /* Down */, Command::NextCluster, "Down"},
    {263 /* Left */, Command::PreviousExample, "Left"}, {262 /* Right */, Command::NextExample, "Right"},
};

// "key_A", "key_=" for printable keys (GLFW's codes are their ASCII), "key_268" for the others.
std::string key_state_name(int key) {
  return key > 32 && key < 127 ? fmt::format("key_{}", char(key)) : fmt::format("key_{}", key);
}

const glm::vec4 kExampleColor{0.3f, 0.9f, 1.0f, 1.0f};
const glm::vec4 kSelectedColor{1.0f, 0.4f, 0.9f, 1.0f};
const glm::vec4 kCandidateColor{1.0f, 0.9f, 0.1f, 1.0f};
const glm::vec4 kSphereColor{0.45f, 0.45f, 0.5f, 1.0f};
constexpr float kSphereRadius = 0.6f;  // a typical arm length in metres: marker sizes scale from it

// The first character driven by a calibrated vest, and its pose.
runtime::CharacterPose* calibrated_pose(ecs::World& world, const runtime::Character** character) {
  runtime::CharacterPose* found = nullptr;
  world.each<runtime::Character, runtime::CharacterPose, runtime::DeviceDrive>(
      [&](runtime::Character& c, runtime::CharacterPose& pose, runtime::DeviceDrive& drive) {
        if (found || drive.state != runtime::DeviceDrive::State::Calibrated) return;
        found = &pose;
        *character = &c;
      });
  return found;
}

// Newest sample time (host ns) of the devices feeding the vest.
uint64_t newest_sample_ns(ecs::World& world) {
  uint64_t newest = 0;
  world.each<runtime::DeviceInput>([&](runtime::DeviceInput& input) { newest = std::max(newest, input.last_sample_ns); });
  return newest;
}

void draw_ring(render::DebugDraw& debug, const glm::vec3& centre, float radius, const glm::vec3& u, const glm::vec3& v) {
  constexpr int kSegments = 32;
  for (int i = 0; i < kSegments; ++i) {
    const float a = float(i) / kSegments * 6.2831853f, b = float(i + 1) / kSegments * 6.2831853f;
    debug.line(centre + radius * (std::cos(a) * u + std::sin(a) * v),
               centre + radius * (std::cos(b) * u + std::sin(b) * v), kSphereColor);
  }
}

}  // namespace

nlohmann::ordered_json segment_json(const demo::SegmentRecord& r) {
  nlohmann::ordered_json j{{"start_s", r.start_s},   {"stroke_s", r.accepted ? nlohmann::ordered_json(r.stroke_s) : nullptr},
                           {"end_s", r.end_s},       {"accepted", r.accepted},
                           {"reason", r.reason},     {"action", r.action},
                           {"example", r.example.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.example)}};
  if (r.alignment)
    j["alignment"] = {{"stroke_shift_s", r.alignment->stroke_shift_s}, {"warp_ratio", r.alignment->warp_ratio}};
  return j;
}

nlohmann::ordered_json DemonstrationFeature::report_json() const {
  const demo::DemonstrationSession& s = *session_;
  nlohmann::ordered_json j{{"state", demo::to_string(s.state())}, {"message", s.message()}, {"cluster", s.cluster()},
                           {"examples", s.example_count()},   {"recording", s.recording()}};
  j["segments"] = nlohmann::ordered_json::array();
  for (const demo::SegmentRecord& r : s.records()) j["segments"].push_back(segment_json(r));
  j["feedback"] = feedback_log_;
  if (comparison_) {
    const glm::vec3& t = comparison_target_;
    j["comparison"] = {{"status", comparison_->status},
                       {"reason", comparison_->reason},
                       {"target", {t.x, t.y, t.z}},
                       {"playing", bool(play_start_s_) && !comparison_entity_.is_null()}};
  }
  return j;
}

const char* leds_for(SessionState state) {
  switch (state) {
    case SessionState::Ready: return "1 0 0 0";
    case SessionState::Recording: return "1 1 0 0";
    case SessionState::CandidateWaiting: return "1 1 1 0";
    case SessionState::Error: return "0 0 0 1";
  }
  return "1 0 0 0";
}

DemonstrationFeature::DemonstrationFeature(ecs::World& world, DeviceManager& devices,
                                           std::unique_ptr<demo::DemonstrationSession> session,
                                           DemonstrationFeedback feedback)
    : devices_(&devices), session_(std::move(session)), feedback_(feedback) {
  seen_generation_ = session_->generation();
  world.add_system(ecs::Phase::Input, "demonstration_commands",
                   [this](ecs::World& w, const ecs::Tick& t) { run_commands(w, t); });
  world.add_system(ecs::Phase::Animate, "demonstration_capture",
                   [this](ecs::World& w, const ecs::Tick& t) { capture(w, t); });
}

void DemonstrationFeature::run_commands(ecs::World& world, const ecs::Tick& tick) {
  std::vector<Command> commands;
  commands.swap(queued_);
  world.each<runtime::DeviceInput>([&](runtime::DeviceInput& input) {
    while (!input.buttons.empty()) {
      const runtime::ButtonEvent event = input.buttons.front();
      input.buttons.pop_front();
      const std::optional<Command> command = event.pressed ? demo::command_for_button(event.code) : std::nullopt;
      if (!command) continue;
      commands.push_back(*command);
      remote_ = input.device_id;
    }
  });
  for (const Command command : commands) {
    auto done = session_->command(command, tick.time);
    if (command == Command::PlayCandidate && done) {
      play_start_s_ = tick.time;
      start_comparison(world);
    }
    if (command == Command::Discard || command == Command::Create || command == Command::Refine ||
        command == Command::Replace) {
      play_start_s_.reset();
      end_comparison(world);
    }
    spdlog::info("demonstration: {}: {}", demo::to_string(command), session_->message());
  }
  send_feedback();
}

void DemonstrationFeature::send_feedback() {
  const bool changed = session_->generation() != seen_generation_;
  seen_generation_ = session_->generation();
  if (changed && on_changed_) on_changed_();
  if (!feedback_.enabled || remote_ < 0) return;
  if (shown_ != session_->state()) {
    shown_ = session_->state();
    log_feedback("leds", leds_for(*shown_));
  }
  if (changed && feedback_.rumble_s > 0) log_feedback("rumble", fmt::format("{}", feedback_.rumble_s));
}

// Feedback is best effort: a device without LEDs answers "not supported", which is logged.
void DemonstrationFeature::log_feedback(const char* command, const std::string& args) {
  const CommandReply reply = devices_->command(remote_, command, args);
  feedback_log_.push_back(fmt::format("{} {}{}", command, args, reply.ok() ? "" : " (" + reply.reply + ")"));
}

void DemonstrationFeature::capture(ecs::World& world, const ecs::Tick& tick) {
  const runtime::Character* character = nullptr;
  runtime::CharacterPose* pose = calibrated_pose(world, &character);
  if (!pose || !character || !character->skeleton) return;
  if (pose->source == std::string_view("device")) {
    const uint64_t newest = newest_sample_ns(world);
    if (newest > last_sample_ns_) {
      last_sample_ns_ = newest;
      session_->push(double(newest) * 1e-9, Pose{pose->root_translation, pose->local_rotations});
    }
  }
  const auto& candidate = session_->candidate();
  if (!play_start_s_ || !candidate) return;
  const double t = tick.time - *play_start_s_;
  if (t > candidate->motion.duration()) {
    play_start_s_.reset();
    end_comparison(world);
    return;
  }
  Pose played = sample(candidate->motion, t);
  if (played.local_rotations.size() != pose->local_rotations.size()) return;
  pose->local_rotations = std::move(played.local_rotations);
  pose->root_translation = played.root_translation;
  pose->source = "candidate";
  play_comparison(world, t);
}

// The target: kComparisonReach from the shoulder along the candidate's stroke direction, where
// the coverage sphere draws it (the cone of blend.inverse is seen from the shoulder too). The
// copy stands kComparisonOffset to the character's left (+X of its model space) and points the
// same way: at the target moved with it, as a selection of that point would make it.
void DemonstrationFeature::start_comparison(ecs::World& world) {
  end_comparison(world);
  comparison_.reset();
  const runtime::Character* character = nullptr;
  const auto& candidate = session_->candidate();
  if (!synthesize_ || !candidate || !calibrated_pose(world, &character) || !character->skeleton) return;
  const glm::mat4& to_world = character->transform;
  const glm::vec3 shoulder(to_world * glm::vec4(session_->shoulder_rest(), 1.0f));
  comparison_target_ = shoulder + kComparisonReach * glm::normalize(glm::mat3(to_world) * candidate->stroke.direction);
  const glm::vec3 left = glm::normalize(glm::mat3(to_world) * glm::vec3(1.0f, 0.0f, 0.0f));
  const glm::mat4 beside = glm::translate(glm::mat4(1.0f), kComparisonOffset * left) * to_world;
  comparison_ = synthesize_(comparison_target_ + kComparisonOffset * left,
                            PointingCharacter{beside, character->skeleton->size()});
  spdlog::debug("demonstration: comparison: stroke direction ({:.2f} {:.2f} {:.2f}) in model space, target ({:.2f} {:.2f} {:.2f})",
                candidate->stroke.direction.x, candidate->stroke.direction.y, candidate->stroke.direction.z,
                comparison_target_.x, comparison_target_.y, comparison_target_.z);
  spdlog::info("demonstration: beside the candidate, synthesis: {}{}{}", comparison_->status,
               comparison_->reason.empty() ? "" : ": ", comparison_->reason);
  if (comparison_->motion.frame_count() == 0) return;
  comparison_entity_ = world.create();
  world.add(comparison_entity_, runtime::Name{"demonstration comparison"});
  world.add(comparison_entity_, runtime::Character{character->model, beside, character->skeleton, nullptr});
  world.add(comparison_entity_, runtime::CharacterPose{});
  play_comparison(world, 0.0);
}

void DemonstrationFeature::play_comparison(ecs::World& world, double t) {
  runtime::CharacterPose* pose = world.get<runtime::CharacterPose>(comparison_entity_);
  if (!pose || !comparison_) return;
  Pose posed = sample(comparison_->motion, t);  // clamped: after its end, its last frame
  pose->local_rotations = std::move(posed.local_rotations);
  pose->root_translation = posed.root_translation;
  pose->source = "gesture";
}

void DemonstrationFeature::end_comparison(ecs::World& world) {
  if (!comparison_entity_.is_null() && world.alive(comparison_entity_)) world.destroy(comparison_entity_);
  comparison_entity_ = ecs::kNullEntity;
}

void DemonstrationFeature::handle_keys() {
  if (ImGui::GetIO().WantTextInput) return;
  for (const KeyCommand& k : kKeys) {
    if (runtime::ui_trace::enabled())  // what ImGui sees, so a window test knows a release arrived
      runtime::ui_trace::state(key_state_name(k.key).c_str(), ImGui::IsKeyDown(k.key) ? "down" : "up");
    if (!ImGui::IsKeyPressed(k.key, false)) continue;
    queue(k.command);
    runtime::ui_trace::event(fmt::format("demonstration {} key", demo::to_string(k.command)));
  }
}

// The segmentation parameters, edited in place; a change is stored in the cluster's settings.
void DemonstrationFeature::draw_segmentation_editor() {
  if (!ImGui::CollapsingHeader("Segmentation")) return;
  demo::SegmentationOptions o = session_->segmentation();
  bool changed = false;
  changed |= ImGui::InputFloat("rest_speed (x arm/s)", &o.rest_speed, 0.01f, 0.05f, "%.3f");
  changed |= ImGui::InputDouble("rest_min_s", &o.rest_min_s, 0.05, 0.25, "%.2f");
  changed |= ImGui::InputDouble("min_duration_s", &o.min_duration_s, 0.1, 0.5, "%.2f");
  changed |= ImGui::InputDouble("max_duration_s", &o.max_duration_s, 0.5, 2.0, "%.1f");
  changed |= ImGui::InputDouble("max_hold_s", &o.max_hold_s, 0.1, 0.5, "%.2f");
  changed |= ImGui::InputFloat("min_extent (x arm)", &o.min_extent, 0.01f, 0.05f, "%.3f");
  changed |= ImGui::InputFloat("min_return", &o.min_return, 0.05f, 0.1f, "%.2f");
  changed |= ImGui::InputFloat("max_pause", &o.max_pause, 0.05f, 0.1f, "%.2f");
  changed |= ImGui::InputFloat("second_stroke", &o.second_stroke, 0.05f, 0.1f, "%.2f");
  if (!changed) return;
  // The strict loader validates ranges: a value it refuses is not applied (the panel says why).
  auto valid = demo::segmentation_from_json(demo::to_json(o));
  if (!valid) {
    segmentation_error_ = valid.error().message;
    return;
  }
  const Status stored = session_->set_segmentation(*valid);
  segmentation_error_ = stored ? std::string() : stored.message();
}

void DemonstrationFeature::draw_panel() {
  handle_keys();
  if (!ImGui::Begin("Demonstration")) {
    ImGui::End();
    return;
  }
  const demo::DemonstrationSession& s = *session_;
  runtime::ui_trace::state("demonstration", demo::to_string(s.state()));
  runtime::ui_trace::state("demonstration_examples", std::to_string(s.example_count()).c_str());
  runtime::ui_trace::state("demonstration_playing", play_start_s_ ? "candidate" : "no");
  ImGui::Text("state: %s   cluster: %s (%zu examples)", demo::to_string(s.state()), s.cluster().c_str(),
              s.example_count());
  ImGui::TextWrapped("%s", s.message().c_str());
  if (!segmentation_error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", segmentation_error_.c_str());
  if (const auto& c = s.candidate()) {
    ImGui::Text("candidate: %.2f s, stroke at %.2f s, direction (%.2f %.2f %.2f)", c->motion.duration(),
                c->stroke_time_s, c->stroke.direction.x, c->stroke.direction.y, c->stroke.direction.z);
    if (auto a = s.candidate_alignment())
      ImGui::Text("alignment: stroke shift %+.2f s, warp ratio %.2f", a->stroke_shift_s, a->warp_ratio);
  }
  if (comparison_)
    ImGui::TextWrapped("beside it (B, on its left): synthesis towards its stroke direction: %s%s%s",
                       comparison_->status.c_str(), comparison_->reason.empty() ? "" : ": ", comparison_->reason.c_str());
  const std::string selected = s.selected_example_name();
  ImGui::Text("selected example: %s", selected.empty() ? "(none)" : selected.c_str());
  struct PanelButton {
    const char* label;
    Command command;
  };
  static constexpr PanelButton kButtons[] = {
      {"Record (A)", Command::ToggleRecording}, {"Play (B)", Command::PlayCandidate}, {"Create (+)", Command::Create},
      {"Refine (1)", Command::Refine},          {"Replace (2)", Command::Replace},    {"Delete (-)", Command::Delete},
      {"Discard (Home)", Command::Discard},     {"Undo (U)", Command::Undo}};
  for (size_t i = 0; i < std::size(kButtons); ++i) {
    if (i % 4) ImGui::SameLine();
    if (ImGui::Button(kButtons[i].label)) queue(kButtons[i].command);
  }
  draw_segmentation_editor();
  const auto& records = s.records();
  if (!records.empty()) {
    const demo::SegmentRecord& r = records.back();
    ImGui::Text("last segment %.1f-%.1f s: %s%s%s", r.start_s, r.end_s, r.accepted ? "accepted" : "rejected",
                r.reason.empty() ? "" : ": ", r.reason.c_str());
  }
  ImGui::End();
}

// A wire sphere of one arm length around the rest shoulder; each example's stroke direction
// a marker on it (the selected one highlighted), the candidate's in yellow.
void DemonstrationFeature::draw_debug(render::DebugDraw& debug, const glm::mat4& character_transform) const {
  const glm::vec3 centre = glm::vec3(character_transform * glm::vec4(session_->shoulder_rest(), 1.0f));
  const float scale = glm::length(glm::vec3(character_transform[0]));
  const float radius = session_->arm_length() * scale;
  draw_ring(debug, centre, radius, {1, 0, 0}, {0, 1, 0});
  draw_ring(debug, centre, radius, {1, 0, 0}, {0, 0, 1});
  draw_ring(debug, centre, radius, {0, 1, 0}, {0, 0, 1});
  const glm::mat3 rotation = glm::mat3(character_transform) / scale;
  const std::vector<glm::vec3> coverage = session_->coverage();
  for (size_t i = 0; i < coverage.size(); ++i) {
    const glm::vec3 p = centre + radius * glm::normalize(rotation * coverage[i]);
    const bool selected = int(i) == session_->selected_example();
    debug.marker(p, 0.04f * radius / kSphereRadius, selected ? kSelectedColor : kExampleColor);
    debug.line(centre, p, selected ? kSelectedColor : kExampleColor);
  }
  if (const auto& c = session_->candidate()) {
    const glm::vec3 p = centre + radius * glm::normalize(rotation * c->stroke.direction);
    debug.marker(p, 0.06f * radius / kSphereRadius, kCandidateColor);
    debug.line(centre, p, kCandidateColor);
  }
}

}  // namespace dx::app

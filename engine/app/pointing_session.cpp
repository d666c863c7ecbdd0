#include "deixis/app/pointing_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "deixis/anim/fk.hpp"
#include "deixis/core/math.hpp"
#include "deixis/gesture/database.hpp"
#include "deixis/ops/operation.hpp"

namespace dx::app {
namespace {

glm::vec3 to_world(const glm::mat4& transform, const glm::vec3& p) { return glm::vec3(transform * glm::vec4(p, 1.0f)); }
glm::vec3 to_world_dir(const glm::mat4& transform, const glm::vec3& d) { return glm::normalize(glm::mat3(transform) * d); }

nlohmann::ordered_json vec_json(const glm::vec3& v) { return nlohmann::ordered_json::array({v.x, v.y, v.z}); }

const glm::vec4 kConeColor{0.2f, 0.6f, 1.0f, 1.0f};    // as `deixis point --render`
const glm::vec4 kRayColor{1.0f, 0.3f, 0.1f, 1.0f};
const glm::vec4 kTargetColor{1.0f, 0.9f, 0.1f, 1.0f};
const glm::vec4 kPathColor{0.3f, 1.0f, 0.4f, 1.0f};
constexpr const char* kCommand = "run";

// The finger ray at motion time t_s, between the rays of the two frames around it.
ops::Ray ray_at(const ops::BlendOutcome& result, double t_s) {
  if (result.frame_rays.empty()) return result.final_ray;
  const double last = double(result.frame_rays.size() - 1);
  const double f = std::clamp(t_s * result.motion.frame_rate, 0.0, last);
  const size_t lo = size_t(f);
  const size_t hi = std::min(lo + 1, result.frame_rays.size() - 1);
  const float u = float(f - double(lo));
  const ops::Ray& a = result.frame_rays[lo];
  const ops::Ray& b = result.frame_rays[hi];
  return {glm::mix(a.origin, b.origin, u), glm::normalize(glm::mix(a.direction, b.direction, u))};
}

// The yaw of the root joint against its rest rotation (+: towards +X, the character's left):
// how far the body has turned in place.
float body_yaw_deg(const Skeleton& skeleton, const Pose& pose) {
  if (skeleton.size() == 0 || pose.local_rotations.empty()) return 0.0f;
  const glm::vec3 forward = pose.local_rotations[0] * (glm::inverse(skeleton.rest_local[0].rotation) * glm::vec3(0, 0, 1));
  return degrees(std::atan2(forward.x, forward.z));
}

}  // namespace

void choose_stage_character(PointingOptions& options, const std::string& character, const Scenario* scenario) {
  options.character_path = character;
  options.humanoid_mapping.clear();
  options.ik_limits.reset();  // a scenario's limits belong to its own character, not to --character's
  if (!character.empty() || !scenario || scenario->character.model.empty()) return;
  options.character_path = scenario->resolve(scenario->character.model);
  options.ik_limits = scenario->character.ik_limits;
  if (!scenario->character.humanoid_mapping.empty())
    options.humanoid_mapping = scenario->resolve(scenario->character.humanoid_mapping);
}

PointingSession::PointingSession(const PluginHost& host, PointingOptions options)
    : options_(std::move(options)), host_(&host) {
  load();
}

// The demonstrated arm now (so a bad file shows at start); the mirrored arm when first needed.
void PointingSession::load() {
  clients_.clear();
  sources_.clear();
  load_error_.clear();
  character_error_ = false;
  auto source = load_source();
  if (source) {
    if (auto op = ops::require_operation(*host_, kCommand, "blend.inverse"); !op) source = op.error();
  }
  if (!source) {
    load_error_ = source.error().message;
    state_ = PointingState{};
    state_.status = "unavailable";
    state_.reason = load_error_;
    return;
  }
  sources_.push_back(std::move(*source));
}

// The stored cluster, retargeted to the character when it has one of its own (once per
// content: a reload of an unchanged cluster reuses it). A character that cannot be read or
// lacks a role sets character_error_.
Result<std::unique_ptr<ops::ClusterSource>> PointingSession::load_source() {
  auto db = GestureDatabase::open(options_.db_path, DbOpenMode::kReadOnly);
  if (!db) return db.error();
  auto cluster = db->load_cluster(options_.cluster);
  if (!cluster) return cluster.error();
  if (options_.character_path.empty()) return ops::make_cluster_source(*host_, kCommand, std::move(*cluster));
  if (!character_) {
    auto loaded = ops::load_retarget_character(options_.character_path, options_.humanoid_mapping);
    if (!loaded) {
      character_error_ = true;
      return loaded.error();
    }
    character_ = std::move(*loaded);
  }
  const size_t retargets = retargeted_.retarget_count();
  auto retargeted = retargeted_.get(*host_, kCommand, *cluster, *character_);
  if (!retargeted) {
    character_error_ = true;
    return retargeted.error();
  }
  if (retargeted_.retarget_count() > retargets) {
    const ops::RetargetReport& r = retargeted_.last_report();
    std::fprintf(stderr, "deixis: cluster '%s' retargeted to %s: %zu roles, legs x%.3f, %.1f ms\n",
                 options_.cluster.c_str(), character_->file.c_str(), r.roles, r.translation_scale, r.ms);
  }
  return ops::make_cluster_source(*host_, kCommand, **retargeted);
}

void PointingSession::reload() {
  state_ = PointingState{};  // its result points into the sources being replaced
  load();
}

Result<const ops::ClusterSource*> PointingSession::source_for(dx::Arm arm) {
  for (const auto& source : sources_)
    if (source->arm == arm) return source.get();
  auto made = ops::make_cluster_source(*host_, kCommand, sources_.front()->cluster, arm);
  if (!made) return made.error();
  sources_.push_back(std::move(*made));
  return sources_.back().get();
}

const ops::BlendClient& PointingSession::client_for(const ops::ClusterSource& source) {
  for (size_t i = 0; i < sources_.size(); ++i)
    if (sources_[i].get() == &source) {
      if (clients_.size() <= i) clients_.resize(sources_.size());
      if (!clients_[i]) clients_[i] = std::make_unique<ops::BlendClient>(*host_, kCommand, source);
      return *clients_[i];
    }
  // A source the session does not own (none today): a client of its own, kept with the others.
  clients_.push_back(std::make_unique<ops::BlendClient>(*host_, kCommand, source));
  return *clients_.back();
}

void PointingSession::select(std::span<const render::ObjectDraw> objects, int object,
                             const PointingCharacter& character, double time_s) {
  state_ = PointingState{};
  if (object < 0 || size_t(object) >= objects.size()) return;  // cleared: status none
  solve(objects[size_t(object)], character);
  if (state_.result) state_.start_time = time_s;
}

void PointingSession::solve(const render::ObjectDraw& target, const PointingCharacter& character) {
  state_.object = target.name;
  state_.target_world = target.anchor;
  auto fail = [&](std::string status, std::string reason) {
    state_.status = std::move(status);
    state_.reason = std::move(reason);
    std::fprintf(stderr, "deixis: pointing at %s: %s\n", state_.object.c_str(), state_.reason.c_str());
  };
  if (!available()) return fail("unavailable", load_error_);
  const ops::ClusterSource* source = nullptr;
  auto result = blend_towards(target.anchor, character, source);
  if (!result) return fail("error", result.error().message);
  const ops::ClusterSource& src = *source;
  const Skeleton& skeleton = src.cluster.skeleton;

  state_.status = ops::blend_status_name(result->status);
  state_.reason = result->reason;
  state_.source = &src;
  for (size_t f = 0; f < result->motion.frame_count(); ++f)
    state_.hand_path_world.push_back(
        to_world(character.transform, glm::vec3(model_matrices(skeleton, result->motion.frame(f))[size_t(src.joints.hand)][3])));
  state_.result = std::move(*result);
  if (!state_.reason.empty()) std::fprintf(stderr, "deixis: pointing at %s: %s\n", state_.object.c_str(), state_.reason.c_str());
}

Result<ops::BlendOutcome> PointingSession::blend_towards(const glm::vec3& target_world, const PointingCharacter& character,
                                                         const ops::ClusterSource*& source_used) {
  if (!available()) return make_error("{}", load_error_);
  if (character.joint_count == 0) return make_error("the stage has no character");
  // As `deixis point`: the target in the character's model space, the arm on its side (+X is
  // the character's left), the cluster mirrored when that arm was not demonstrated.
  const glm::vec3 model_target_m = glm::vec3(glm::inverse(character.transform) * glm::vec4(target_world, 1.0f));
  const dx::Arm arm = model_target_m.x > 0.0f ? dx::Arm::kLeft : dx::Arm::kRight;
  auto source = source_for(arm);
  if (!source) return source.error();
  const ops::ClusterSource& src = **source;
  if (character.joint_count != src.cluster.skeleton.size())
    return make_error("the character has {} joints, cluster '{}' {}: it cannot show this gesture", character.joint_count,
                      src.cluster.name, src.cluster.skeleton.size());
  ops::BlendRequest request;
  request.target = model_target_m * src.units_per_metre;
  request.frame_rays = true;
  request.turn = options_.turn;
  request.gaze = options_.gaze;
  request.ik_limits = ops::to_ik_limits(options_.ik_limits);
  source_used = &src;
  return client_for(src).solve(request);
}

SynthesisPreview PointingSession::synthesize(const glm::vec3& target_world, const PointingCharacter& character) {
  const ops::ClusterSource* source = nullptr;
  auto result = blend_towards(target_world, character, source);
  if (!result) return {"error", result.error().message, {}};
  return {ops::blend_status_name(result->status), result->reason, std::move(result->motion)};
}

std::optional<Pose> PointingSession::pose(double time_s) {
  if (!state_.result || !state_.source || !state_.start_time) return std::nullopt;
  if (replay_requested_) state_.start_time = time_s;
  replay_requested_ = false;
  const ops::BlendOutcome& result = *state_.result;
  const double stroke_s = double(state_.source->stroke_frame()) / result.motion.frame_rate;
  double t = std::max(0.0, time_s - *state_.start_time);
  if (options_.hold_stroke) t = std::min(t, stroke_s);
  state_.played_s = t;
  // sample() clamps to the motion: after its end the trainer stays in the final (rest) frame.
  Pose posed = sample(result.motion, t);
  state_.posed_yaw_deg = body_yaw_deg(state_.source->skeleton(), posed);
  return posed;
}

void PointingSession::draw_debug(render::DebugDraw& debug, const glm::mat4& transform) {
  if (!state_.result || !state_.source) return;
  const ops::BlendOutcome& result = *state_.result;
  const glm::vec3 target = state_.target_world;
  if (show_cone_) {
    const glm::vec3 apex = to_world(transform, result.cone_apex);
    debug.cone(apex, to_world_dir(transform, result.cone_axis), glm::length(target - apex),
               radians(result.cone_half_angle_deg), kConeColor);
  }
  // The finger ray of the pose drawn now: it sweeps with the arm and meets the target at the stroke.
  const ops::Ray ray = ray_at(result, state_.played_s);
  state_.drawn_ray_world = {to_world(transform, ray.origin), to_world_dir(transform, ray.direction)};
  state_.drawn = true;
  if (show_ray_) {
    const glm::vec3 origin = state_.drawn_ray_world.origin;
    // Past the target by a hand's breadth or more, so the ray shows even when the fingertip is close.
    const float length = std::max(1.1f * glm::length(target - origin), glm::length(target - origin) + 0.25f);
    debug.line(origin, origin + state_.drawn_ray_world.direction * length, kRayColor, render::DebugLayer::FingerRay);
  }
  if (show_target_) debug.marker(target, 0.05f, kTargetColor);
  if (show_trajectory_) debug.polyline(state_.hand_path_world, kPathColor);
}

void PointingSession::draw_panel() {
  // Top right, clear of the "Scene" panel at the top left.
  ImGui::SetNextWindowPos(ImVec2(std::max(8.0f, ImGui::GetIO().DisplaySize.x - 308.0f), 8.0f), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("Pointing");
  const bool ok = state_.status == "ok";
  ImGui::Text("Cluster: %s", options_.cluster.c_str());
  ImGui::TextColored(ok ? ImVec4(0.4f, 1.0f, 0.4f, 1.0f) : ImVec4(1.0f, 0.6f, 0.3f, 1.0f), "Status: %s",
                     state_.status == "none" ? "select an object" : state_.status.c_str());
  if (!state_.reason.empty()) ImGui::TextWrapped("%s", state_.reason.c_str());
  if (state_.result && state_.source) {
    const ops::BlendOutcome& r = *state_.result;
    ImGui::Text("Target: %s", state_.object.c_str());
    ImGui::Text("Arm: %s%s", arm_name(state_.source->arm), state_.source->mirrored ? " (mirrored cluster)" : "");
    if (ImGui::CollapsingHeader("Weights", ImGuiTreeNodeFlags_DefaultOpen)) {
      for (size_t i = 0; i < r.weights.size(); ++i) {
        if (r.weights[i] <= 0.0f) continue;
        const std::string label = fmt::format("{} {:.3f}", state_.source->example_names[i], r.weights[i]);
        ImGui::ProgressBar(r.weights[i], ImVec2(-1.0f, 0.0f), label.c_str());
      }
    }
    ImGui::Text("Iterations: %d%s", r.iterations, r.cone_widened ? " (cone widened)" : "");
    if (!r.history.empty()) {
      std::vector<float> errors;
      for (const ops::BlendIteration& record : r.history) errors.push_back(record.pointing_error_mm);
      const float top = *std::max_element(errors.begin(), errors.end());
      ImGui::PlotLines("##history", errors.data(), int(errors.size()), 0, "blend error per iteration", 0.0f,
                       std::max(1.0f, 1.1f * top), ImVec2(-1.0f, 50.0f));
      for (size_t i = 0; i < r.history.size(); ++i)
        ImGui::Text("  %zu: %.1f mm  %.2f deg", i + 1, r.history[i].pointing_error_mm, r.history[i].pointing_error_deg);
    }
    ImGui::Text("Blend error: %.1f mm / %.2f deg", r.blend_error_mm, r.blend_error_deg);
    ImGui::Text("Final error: %.4f mm / %.4f deg", r.final_error_mm, r.final_error_deg);
    ImGui::Text("Max correction: %.2f deg", r.max_correction_deg);
    if (r.turn_deg != 0.0f) ImGui::Text("Turned: %.1f deg %s", std::fabs(r.turn_deg), r.turn_deg > 0.0f ? "left" : "right");
    if (r.gaze_applied) ImGui::Text("Gaze: %.2f deg off%s", r.gaze_error_deg, r.gaze_limited ? " (neck limit)" : "");
    ImGui::Text("Solve: %.3f ms", r.solve_ms);
    if (ImGui::Button("Replay")) replay_requested_ = true;
  }
  ImGui::Checkbox("Cone", &show_cone_);
  ImGui::SameLine();
  ImGui::Checkbox("Finger ray", &show_ray_);
  ImGui::Checkbox("Target", &show_target_);
  ImGui::SameLine();
  ImGui::Checkbox("Trajectory", &show_trajectory_);
  ImGui::Checkbox("Hold at stroke", &options_.hold_stroke);
  // Both take effect at the next selection.
  ImGui::Checkbox("Turn", &options_.turn);
  ImGui::SameLine();
  ImGui::Checkbox("Gaze", &options_.gaze);
  ImGui::End();
}

nlohmann::ordered_json PointingSession::report_json() const {
  nlohmann::ordered_json out = {{"status", state_.status}, {"reason", state_.reason}, {"cluster", options_.cluster}};
  if (character_)  // no timing: virtual-time reports compare byte for byte
    out["character"] = {{"file", character_->file},
                        {"retargeted", retargeted_.last_report().retargeted},
                        {"roles", retargeted_.last_report().roles},
                        {"translation_scale", retargeted_.last_report().translation_scale},
                        {"ik_limits", options_.ik_limits ? nlohmann::ordered_json(character_arm_limits_json(*options_.ik_limits))
                                                         : nullptr}};  // null: the humanoid table
  if (state_.object.empty()) return out;
  out["target"] = state_.object;
  out["target_world"] = vec_json(state_.target_world);
  if (!state_.result || !state_.source) return out;
  const ops::BlendOutcome& r = *state_.result;
  nlohmann::ordered_json weights = nlohmann::ordered_json::array();
  for (size_t i = 0; i < r.weights.size(); ++i)
    if (r.weights[i] > 0.0f) weights.push_back({{"example", state_.source->example_names[i]}, {"weight", r.weights[i]}});
  nlohmann::ordered_json history = nlohmann::ordered_json::array();
  for (const ops::BlendIteration& record : r.history) history.push_back(record.pointing_error_mm);
  out["arm"] = arm_name(state_.source->arm);
  out["mirrored"] = state_.source->mirrored;
  out["weights"] = weights;
  out["iterations"] = r.iterations;
  out["history_error_mm"] = history;
  out["blend_error_mm"] = r.blend_error_mm;
  out["blend_error_deg"] = r.blend_error_deg;
  out["final_error_mm"] = r.final_error_mm;
  out["final_error_deg"] = r.final_error_deg;
  out["max_correction_deg"] = r.max_correction_deg;
  out["turn_deg"] = r.turn_deg;
  out["gaze"] = r.gaze_applied ? nlohmann::ordered_json{{"error_deg", r.gaze_error_deg}, {"limited", r.gaze_limited}}
                               : nlohmann::ordered_json(nullptr);
  out["solve_ms"] = r.solve_ms;
  out["stroke_s"] = double(state_.source->stroke_frame()) / r.motion.frame_rate;
  out["duration_s"] = r.motion.duration();
  out["played_s"] = state_.played_s;
  out["posed_yaw_deg"] = state_.posed_yaw_deg;
  if (state_.drawn)
    out["finger_ray_world"] = {{"origin", vec_json(state_.drawn_ray_world.origin)},
                               {"direction", vec_json(state_.drawn_ray_world.direction)}};
  return out;
}

}  // namespace dx::app

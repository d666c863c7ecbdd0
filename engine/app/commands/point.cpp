// `deixis point`: synthesize a pointing gesture towards a target by inverse blending of a
// demonstrated cluster, through the operation "blend.inverse" of the plugin host (and
// "motion.mirror" for the other arm, "ik.arm" for --ik limits|nolimits, "motion.retarget" for a
// character other than the cluster's skeleton); docs/inverse_blending.md, docs/retargeting.md.
//   point (--scenario FILE --target OBJECT | --at X,Y,Z) [--db FILE] [--cluster NAME]
//         [--character FILE [--mapping FILE]] [--ik-limits FILE.json]
//         [--arm auto|right|left] [--origin shoulder|eyes] [--cone DEG] [--ik SOLVER]
//         [--no-turn] [--stay-turned] [--no-gaze] [--json] [--out FILE.glb] [--render FILE.png]
// Exit codes: 0 status ok, 1 unreachable / insufficient_examples / failure, 2 bad usage.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "deixis/app/command.hpp"
#include "deixis/asset/gltf_export.hpp"
#include "deixis/anim/fk.hpp"
#include "deixis/asset/gltf_import.hpp"
#include "deixis/ops/arm_limits.hpp"
#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/ops/operation.hpp"
#include "deixis/ops/retarget.hpp"

#include "deixis/asset/scenario.hpp"

#if __has_include("deixis/render/renderer.hpp") && __has_include("deixis/render/stage.hpp")
#include "deixis/render/renderer.hpp"
#include "deixis/render/stage.hpp"
#define DEIXIS_POINT_HAS_RENDER 1
#else
#define DEIXIS_POINT_HAS_RENDER 0
#endif

namespace dx::app {
namespace {

using ops::BlendOutcome;
using ops::ClusterSource;

// The target in world space and the character's placement (model -> world).
struct TargetInfo {
  glm::vec3 world{0.0f};
  glm::mat4 placement{1.0f};
  std::string object;
  std::string scenario_character;  // the scenario's character file, "" without a scenario
  std::string scenario_mapping;    // its humanoid mapping file, "" for none
  std::optional<CharacterArmLimits> scenario_ik_limits;  // its arm limits, none: the humanoid table
};

// The character that points: --character, else the scenario's, else the trainer.
struct CharacterChoice {
  std::string file;
  std::string mapping;
  std::optional<CharacterArmLimits> ik_limits;  // none: the humanoid table
  ops::RetargetReport retarget;
};

struct PointJob {
  std::string scenario = "content/scenarios/default.json";
  std::string target;
  std::string at;
  std::string db = "content/gestures/default.db";
  std::string cluster = "point";
  std::string arm = "auto";
  std::string origin = "shoulder";
  std::string ik = "builtin";
  float cone_deg = 45.0f;
  std::string character;                   // "": the scenario's character, else the trainer
  std::string mapping;                     // humanoid mapping file for --character
  std::string ik_limits;                   // --ik-limits: the character's arm limits (JSON file)
  std::string out;
  std::string render;
  bool json = false;
  bool no_turn = false;
  bool stay_turned = false;
  bool no_gaze = false;
  std::string executable_dir;              // where the default plugin folder is
  std::vector<std::string> plugin_paths;   // --plugin-path

  int Run() const;
  Result<CharacterChoice> choose_character(const TargetInfo& target) const;
  void print_result(const BlendOutcome& result, const ClusterSource& source, const TargetInfo& target,
                    const CharacterChoice& character) const;
  Status write_outputs(const ClusterSource& source, const BlendOutcome& result, const TargetInfo& target,
                       const CharacterChoice& character) const;
};

int fail(const std::string& message, int code = kExitFailed) {
  print_error(message);
  return code;
}

Result<glm::vec3> parse_point(const std::string& text) {
  std::stringstream in(text);
  glm::vec3 p;
  char c1 = 0, c2 = 0;
  in >> p.x >> c1 >> p.y >> c2 >> p.z;
  const bool parsed = bool(in) && c1 == ',' && c2 == ',';
  in >> std::ws;
  if (!parsed || !in.eof() || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    return make_error("--at '{}': expected X,Y,Z in metres, e.g. 0.5,1.4,2", text);
  return p;
}

Result<TargetInfo> resolve_target(const PointJob& job) {
  TargetInfo info;
  const std::string scenario_path = resolve_content_path(job.scenario);
  if (!job.at.empty()) {
    auto p = parse_point(job.at);
    if (!p) return p.error();
    info.world = *p;
  }
  // The scenario places the trainer (and holds the objects); with --at and no scenario file
  // the character stands at the origin.
  const bool want_scenario = !job.target.empty() || std::filesystem::exists(scenario_path);
  if (!want_scenario) return info;
  auto scenario = load_scenario(scenario_path);
  if (!scenario) return scenario.error();
  info.placement = scenario->character.transform.matrix();
  if (!scenario->character.model.empty()) info.scenario_character = scenario->resolve(scenario->character.model);
  if (!scenario->character.humanoid_mapping.empty())
    info.scenario_mapping = scenario->resolve(scenario->character.humanoid_mapping);
  info.scenario_ik_limits = scenario->character.ik_limits;
  if (!job.target.empty()) {
    const ScenarioObject* object = scenario->object(job.target);
    if (!object) {
      std::string names;
      for (const ScenarioObject& o : scenario->objects)
        if (o.selectable) names += (names.empty() ? "" : ", ") + o.name;
      return make_error("{}: no object '{}' (objects: {})", scenario_path, job.target, names);
    }
    info.world = object->anchor_world();
    info.object = job.target;
  }
  return info;
}

// The head at the stroke: whether it looks at the target, how far off, whether the neck's
// limits stopped it (null when the gaze is off or the skeleton has no head).
nlohmann::ordered_json gaze_json(const BlendOutcome& r) {
  if (!r.gaze_applied) return nullptr;
  return {{"error_deg", r.gaze_error_deg}, {"limited", r.gaze_limited}};
}

// Which character pointed and whether the cluster was retargeted to it (docs/retargeting.md).
nlohmann::ordered_json character_json(const CharacterChoice& c) {
  return {{"file", c.file},
          {"retargeted", c.retarget.retargeted},
          {"roles", c.retarget.roles},
          {"translation_scale", c.retarget.translation_scale},
          {"retarget_ms", c.retarget.ms},
          // The fields that differ from the humanoid table (null: the table).
          {"ik_limits", c.ik_limits ? nlohmann::ordered_json(character_arm_limits_json(*c.ik_limits)) : nullptr}};
}

nlohmann::ordered_json result_json(const BlendOutcome& r, const ClusterSource& source) {
  nlohmann::ordered_json weights = nlohmann::ordered_json::array();
  for (size_t i = 0; i < r.weights.size(); ++i)
    if (r.weights[i] > 0.0f) weights.push_back({{"example", source.example_names[i]}, {"weight", r.weights[i]}});
  return {{"status", ops::blend_status_name(r.status)},
          {"reason", r.reason},
          {"arm", arm_name(source.arm)},
          {"cluster", source.cluster.name},
          {"mirrored", source.mirrored},
          {"weights", weights},
          {"iterations", r.iterations},
          {"blend_error_mm", r.blend_error_mm},
          {"blend_error_deg", r.blend_error_deg},
          {"final_error_mm", r.final_error_mm},
          {"final_error_deg", r.final_error_deg},
          {"max_correction_deg", r.max_correction_deg},
          {"turn_deg", r.turn_deg},
          {"turn_stepped", r.turn_stepped},
          {"foot_slide_mm", r.foot_slide_mm},
          {"gaze", gaze_json(r)},
          {"solve_ms", r.solve_ms}};
}

Status write_gesture(const std::string& path, const std::string& character_path, const ClusterSource& source,
                     const BlendOutcome& result) {
  // The character's meshes (and its own joint names) come along when its skeleton is the
  // cluster's (same joint count: retargeted to it); else the file holds the skeleton and the
  // animation only.
  std::optional<Model> model;
  if (!character_path.empty() && std::filesystem::exists(character_path)) {
    GltfImportOptions options;
    options.load_animations = false;
    if (auto loaded = load_gltf(character_path, options); loaded && loaded->skeleton.size() == source.cluster.skeleton.size())
      model = std::move(*loaded);
  }
  Motion motion = result.motion;
  motion.name = "point";
  return save_gltf_animation(path, model ? model->skeleton : source.cluster.skeleton, {motion}, model ? &*model : nullptr);
}

#if DEIXIS_POINT_HAS_RENDER
// Draws the stroke frame on the scenario's stage: the character in the IK-corrected stroke
// posture, the cone (apex, axis, half-angle used), the finger ray and the target marker.
Status render_stroke(const PointJob& job, const ClusterSource& source, const BlendOutcome& result, const TargetInfo& target,
                     const std::string& character_path) {
  render::RendererOptions options;
  options.width = 960;
  options.height = 720;
  options.ui = false;
  auto renderer = render::Renderer::create(options);
  if (!renderer) return renderer.error();
  render::StageOptions stage_options;
  const std::string scenario_path = resolve_content_path(job.scenario);
  if (std::filesystem::exists(scenario_path)) stage_options.scenario_path = scenario_path;
  stage_options.character_path = character_path;  // the character that points, retargeted to
  auto stage = render::load_stage(**renderer, stage_options);
  if (!stage) return stage.error();
  render::CharacterDraw& character = stage->scene.characters.at(0);
  const Skeleton& skeleton = source.cluster.skeleton;
  const size_t joints = (*renderer)->model_info(character.model).model.skeleton.size();
  if (joints != skeleton.size())
    return make_error("the character has {} joints, the cluster's skeleton {}: it cannot show this gesture", joints,
                      skeleton.size());
  character.joint_model = model_matrices(skeleton, result.motion.frame(source.stroke_frame()));
  const glm::mat4& to_world = character.transform;
  auto world = [&](const glm::vec3& p) { return glm::vec3(to_world * glm::vec4(p, 1.0f)); };
  auto world_dir = [&](const glm::vec3& d) { return glm::normalize(glm::mat3(to_world) * d); };
  const glm::vec3 apex = world(result.cone_apex);
  const float reach = glm::length(target.world - apex);
  render::DebugDraw& debug = stage->scene.debug;
  debug.cone(apex, world_dir(result.cone_axis), reach, radians(result.cone_half_angle_deg), glm::vec4(0.2f, 0.6f, 1.0f, 1.0f));
  const glm::vec3 origin = world(result.final_ray.origin);
  debug.line(origin, origin + world_dir(result.final_ray.direction) * (1.1f * glm::length(target.world - origin)),
             glm::vec4(1.0f, 0.3f, 0.1f, 1.0f), render::DebugLayer::FingerRay);
  debug.marker(target.world, 0.05f, glm::vec4(1.0f, 0.9f, 0.1f, 1.0f), render::DebugLayer::Target);
  if (!target.object.empty()) stage->scene.selected = stage->find_object(target.object);
  if (Status s = (*renderer)->draw(stage->scene); !s) return s;
  auto image = (*renderer)->read_back();
  if (!image) return image.error();
  return render::write_png(job.render, *image);
}
#endif

int PointJob::Run() const {
  if (at.empty() == target.empty()) return fail("give either --target OBJECT (with --scenario) or --at X,Y,Z", kExitUsage);
  if (arm != "auto" && arm != "right" && arm != "left") return fail("--arm '" + arm + "': expected auto, right or left", kExitUsage);
  if (origin != "shoulder" && origin != "eyes") return fail("--origin '" + origin + "': expected shoulder or eyes", kExitUsage);
  if (!(cone_deg > 0.0f && cone_deg < 90.0f)) return fail("--cone: the half-angle must be in (0, 90) degrees", kExitUsage);
#if !DEIXIS_POINT_HAS_RENDER
  if (!render.empty())
    return fail("--render: drawing the stroke frame is not available in this build (no engine/render)");
#endif

  auto target_info = resolve_target(*this);
  if (!target_info) return fail(target_info.error().message);
  const glm::vec3 model_target_m = glm::vec3(glm::inverse(target_info->placement) * glm::vec4(target_info->world, 1.0f));

  // --arm auto: the arm on the target's side (+X is the character's left).
  std::optional<Arm> wanted;
  if (arm == "right") wanted = Arm::kRight;
  if (arm == "left") wanted = Arm::kLeft;
  if (arm == "auto") wanted = model_target_m.x > 0.0f ? Arm::kLeft : Arm::kRight;
  auto ik_choice = ops::parse_ik(ik);
  if (!ik_choice) return fail(ik_choice.error().message, kExitUsage);
  const auto host = ops::open_plugins(executable_dir, plugin_paths);
  if (auto op = ops::require_operation(*host, "point", "blend.inverse"); !op) return fail(op.error().message);
  auto choice = choose_character(*target_info);
  if (!choice) return fail(choice.error().message);
  CharacterChoice chosen = std::move(*choice);
  auto character_file = ops::load_retarget_character(chosen.file, chosen.mapping);
  if (!character_file) return fail(character_file.error().message);
  ops::RetargetedClusters retargeted;
  auto source = ops::load_cluster_source_for(*host, "point", resolve_content_path(db), cluster, &*character_file,
                                             retargeted, wanted);
  if (!source) return fail(source.error().message);
  chosen.retarget = retargeted.last_report();

  ops::BlendRequest request;
  request.target = model_target_m * (*source)->units_per_metre;
  request.eyes = origin == "eyes";
  request.cone_half_angle_deg = cone_deg;
  request.ik = *ik_choice;
  request.turn = !no_turn;
  request.turn_back = !stay_turned;
  request.gaze = !no_gaze;
  request.ik_limits = ops::to_ik_limits(chosen.ik_limits);
  auto result = ops::BlendClient(*host, "point", **source).solve(request);
  if (!result) return fail(result.error().message);

  // The result first (the JSON is printed whatever the status), then the files it allows.
  print_result(*result, **source, *target_info, chosen);
  if (Status s = write_outputs(**source, *result, *target_info, chosen); !s) return fail(s.message());
  return result->ok() ? kExitOk : kExitFailed;
}

// The scenario's arm limits go with the scenario's character only; --ik-limits with any.
Result<CharacterChoice> PointJob::choose_character(const TargetInfo& target) const {
  CharacterChoice choice;
  if (!character.empty()) {
    choice.file = resolve_content_path(character);
    choice.mapping = mapping;
  } else if (!target.scenario_character.empty()) {
    choice.file = target.scenario_character;
    choice.mapping = target.scenario_mapping;
    choice.ik_limits = target.scenario_ik_limits;
  } else {
    choice.file = resolve_content_path("content/characters/trainer.glb");
  }
  if (Status s = ops::apply_ik_limits_option(choice.ik_limits, ik_limits); !s) return s.error();
  return choice;
}

void PointJob::print_result(const BlendOutcome& result, const ClusterSource& source, const TargetInfo& target,
                            const CharacterChoice& character) const {
  if (json) {
    nlohmann::ordered_json out = result_json(result, source);
    out["character"] = character_json(character);
    std::printf("%s\n", out.dump(2).c_str());
    return;
  }
  if (character.retarget.retargeted)
    std::printf("retargeted cluster '%s' to %s: %zu roles, legs x%.3f, %.1f ms\n", source.cluster.name.c_str(),
                character.file.c_str(), character.retarget.roles, character.retarget.translation_scale,
                character.retarget.ms);
  std::printf("%s with the %s arm (%s%s): %s\n", target.object.empty() ? "point" : ("point at " + target.object).c_str(),
              arm_name(source.arm), source.cluster.name.c_str(), source.mirrored ? ", mirrored" : "",
              ops::blend_status_name(result.status));
  if (!result.reason.empty()) std::printf("  %s\n", result.reason.c_str());
  if (result.turn_deg != 0.0f)
    std::printf("  turned %.1f deg to the %s first (%s, planted feet drift at most %.1f mm)\n", std::fabs(result.turn_deg),
                result.turn_deg > 0.0f ? "left" : "right", result.turn_stepped ? "stepping" : "pivoting on the feet",
                result.foot_slide_mm);
  std::printf("  weights:");
  for (size_t i = 0; i < result.weights.size(); ++i)
    if (result.weights[i] > 0.0f) std::printf(" %s=%.3f", source.example_names[i].c_str(), result.weights[i]);
  std::printf("\n  iterations %d; blend error %.1f mm / %.2f deg; final error %.4f mm / %.4f deg; "
              "max correction %.2f deg; %.3f ms\n",
              result.iterations, result.blend_error_mm, result.blend_error_deg, result.final_error_mm,
              result.final_error_deg, result.max_correction_deg, result.solve_ms);
  if (result.gaze_applied)
    std::printf("  gaze: %.2f deg off the target at the stroke%s\n", result.gaze_error_deg,
                result.gaze_limited ? " (at the neck's limit)" : "");
}

Status PointJob::write_outputs(const ClusterSource& source, const BlendOutcome& result, const TargetInfo& target,
                               const CharacterChoice& character) const {
  if (out.empty() && render.empty()) return {};
  // No motion comes back when no example points near the target (and turning could not help).
  if (result.motion.frame_count() == 0)
    return make_error("{}: no gesture to {}: {}{}{}", !out.empty() ? "--out " + out : "--render " + render,
                      !out.empty() ? "write" : "draw", ops::blend_status_name(result.status),
                      result.reason.empty() ? "" : ": ", result.reason);
  if (!out.empty()) {
    if (Status s = write_gesture(out, character.file, source, result); !s) return s;
  }
#if DEIXIS_POINT_HAS_RENDER
  if (!render.empty()) {
    if (Status s = render_stroke(*this, source, result, target, character.file); !s)
      return make_error("--render: {}", s.message());
  }
#else
  (void)target;
#endif
  return {};
}

void setup_point(CLI::App& root, AppContext& context) {
  auto job = std::make_shared<PointJob>();
  CLI::App* cmd = root.add_subcommand("point", "Synthesize a pointing gesture at a target by inverse blending");
  cmd->add_option("--scenario", job->scenario, "Scenario with the target objects")->capture_default_str();
  cmd->add_option("--target", job->target, "Object of the scenario to point at");
  cmd->add_option("--at", job->at, "Point to point at, X,Y,Z in metres (world)");
  cmd->add_option("--db", job->db, "Gesture database")->capture_default_str();
  cmd->add_option("--cluster", job->cluster, "Cluster of pointing examples")->capture_default_str();
  cmd->add_option("--arm", job->arm, "auto (the target's side), right or left")->capture_default_str();
  cmd->add_option("--origin", job->origin, "Cone apex: shoulder or eyes")->capture_default_str();
  cmd->add_option("--cone", job->cone_deg, "Cone half-angle, degrees")->capture_default_str();
  cmd->add_option("--ik", job->ik, "Arm IK: auto, builtin, limits (humanoid joint limits) or nolimits")->capture_default_str();
  cmd->add_option("--character", job->character,
                  "Character that points (.glb/.gltf/.vrm; default: the scenario's, else the trainer): the cluster is "
                  "retargeted to it by humanoid roles; --out and --render show it");
  cmd->add_option("--mapping", job->mapping, "Humanoid mapping file for --character (JSON: role -> joint name)");
  cmd->add_option("--ik-limits", job->ik_limits,
                  "The character's arm joint limits (JSON: fields that differ from the humanoid table, docs/ik.md; "
                  "default: the scenario character's ik_limits, when that character points)");
  cmd->add_option("--out", job->out, "Write the gesture as a glTF animation (.glb/.gltf)");
  cmd->add_option("--render", job->render, "Draw the stroke frame with cone and finger ray (PNG)");
  cmd->add_flag("--no-turn", job->no_turn, "Never turn towards targets the examples do not cover");
  cmd->add_flag("--stay-turned", job->stay_turned, "After a turn, stay facing the target (no turn back)");
  cmd->add_flag("--no-gaze", job->no_gaze, "Keep the examples' own head motion (no looking at the target)");
  cmd->add_flag("--json", job->json, "Print the result as JSON");
  cmd->callback([job, &context] {
    job->executable_dir = context.executable_dir;
    job->plugin_paths = context.options.plugin_paths;
    context.exit_code = job->Run();
  });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(point, dx::app::setup_point);

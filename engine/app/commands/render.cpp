// `deixis render`: one frame of a scenario offscreen, written as PNG.
// `deixis render sequence`: a scenario's training sequence offscreen, as PNG frames, a JSON
// summary and (with ffmpeg on PATH) an MP4; the trainer points through the same
// PointingSession as `deixis run` (blend.inverse through the plugin host) and looks at the
// camera through gaze.look. docs/scenarios.md.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "deixis/anim/fk.hpp"
#include "deixis/app/command.hpp"
#include "deixis/app/pointing_session.hpp"
#include "deixis/asset/scenario.hpp"
#include "deixis/ops/arm_limits.hpp"
#include "deixis/ops/gaze.hpp"
#include "deixis/ops/operation.hpp"
#include "deixis/render/renderer.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/render/ui_panels.hpp"

namespace dx::app {
namespace {

struct RenderJob {
  std::string scenario = "content/scenarios/default.json";
  std::string character;
  std::string size = "640x480";
  double time_s = 0.0;
  std::string camera;
  std::string select;
  bool ui = false;
  std::string out;
  std::string gpu;
  std::string shader_dir;
  bool no_msaa = false;
  bool no_lod = false;
  bool validation = false;

  int Run() const {
    auto size = render::parse_size(this->size);
    if (!size) return fail(size.error().message);
    render::RendererOptions options;
    options.width = size->x;
    options.height = size->y;
    options.gpu.gpu = gpu;
    options.gpu.validation = validation;
    options.shader_dir = shader_dir;
    options.msaa = !no_msaa;
    if (no_lod) options.lod_pixel_error = 0.0f;
    options.ui = ui;
    auto renderer = render::Renderer::create(options);
    if (!renderer) return fail(renderer.error().message);
    render::StageOptions stage_options;
    stage_options.scenario_path = resolve_scenario();
    stage_options.character_path = character.empty() ? "" : resolve_content_path(character);
    auto stage = render::load_stage(**renderer, stage_options);
    if (!stage) return fail(stage.error().message);
    for (const auto& warning : stage->warnings) spdlog::warn("{}", warning);
    if (!camera.empty())
      if (Status s = stage->use_camera(camera); !s) return fail(s.message());
    if (!select.empty()) {
      stage->scene.selected = stage->find_object(select);
      if (stage->scene.selected < 0) return fail(fmt::format("--select {}: no object of that name", select));
    }
    stage->update(**renderer, time_s);
    render::UiState ui_state;
    ui_state.device = (*renderer)->device_name();
    const render::UiCallback panels = [&] { render::draw_panels(stage->scene, ui_state); };
    // ImGui sizes auto-fit windows during their first frame and shows them from the second.
    for (int pass = 0; pass < (ui ? 2 : 1); ++pass)
      if (Status s = (*renderer)->draw(stage->scene, ui ? &panels : nullptr); !s) return fail(s.message());
    auto image = (*renderer)->read_back();
    if (!image) return fail(image.error().message);
    if (Status s = render::write_png(out, *image); !s) return fail(s.message());
    const auto counts = (*renderer)->gpu().validation_counts();
    if (counts.errors + counts.warnings > 0)
      return fail(fmt::format("vulkan validation reported {} errors and {} warnings", counts.errors, counts.warnings));
    return kExitOk;
  }

  // The default scenario is optional when a character is given (so a bare glTF can be viewed).
  std::string resolve_scenario() const {
    const std::string path = resolve_content_path(scenario);
    if (!character.empty() && scenario == "content/scenarios/default.json" && !std::filesystem::exists(path)) return "";
    if (scenario == "none") return "";
    return path;
  }

  static int fail(const std::string& message) {
    print_error(message);
    return kExitFailed;
  }
};

// ---- render sequence --------------------------------------------------------------------

namespace fs = std::filesystem;
using ordered = nlohmann::ordered_json;

struct SequenceJob {
  std::string scenario = "content/scenarios/default.json";
  std::string character;  // "": the scenario's
  std::string ik_limits;  // --ik-limits: the pointing character's arm limits (JSON file)
  std::string sequence;
  std::string out;
  std::string size = "640x480";
  double fps = 30.0;
  std::string db = "content/gestures/default.db";
  std::string cluster = "point";
  std::string overlay = "ray";
  std::string gpu;
  std::string shader_dir;
  bool no_msaa = false;
  bool json = false;
  std::string executable_dir;
  std::vector<std::string> plugin_paths;

  int Run() const;
};

// One step of the sequence placed on the timeline. Frames [start_frame, end_frame) show it.
struct PlannedStep {
  size_t index = 0;
  const SequenceStep* step = nullptr;
  double start_s = 0.0, end_s = 0.0;
  int start_frame = 0, end_frame = 0;
  int object = -1;          // point: index into the stage's objects
  double stroke_s = 0.0;    // point: the stroke, seconds after the step's start
  int stroke_frame = -1;    // point: the frame that shows the stroke
  ordered result;           // point: what the summary reports about the stroke; look: the gaze
  // point: the gesture's skeleton, first and last poses (what the trainer stands in before and
  // after it); look_at_camera: the skeleton and the motion of gaze.look, and the camera it faces.
  const Skeleton* skeleton = nullptr;
  Pose first_pose, last_pose;
  float units_per_metre = 1.0f;
  Motion look;
  glm::vec3 camera_world{0.0f};
};

std::string step_label(const PlannedStep& p) {
  const SequenceStep& st = *p.step;
  const char* type = sequence_step_type_name(st.type);
  if (st.type == SequenceStepType::kPoint) return fmt::format("step {} ({} {})", p.index, type, st.object);
  if (st.type == SequenceStepType::kCamera) return fmt::format("step {} ({} {})", p.index, type, st.camera);
  return fmt::format("step {} ({})", p.index, type);
}

ordered vec_out(const glm::vec3& v) { return ordered::array({v.x, v.y, v.z}); }

// The gesture's time at `local_s` into a point step: the stroke posture is held for `hold_s`.
double gesture_time(double local_s, double stroke_s, double hold_s) {
  if (local_s < stroke_s) return local_s;
  return local_s < stroke_s + hold_s ? stroke_s : local_s - hold_s;
}

// Everything a frame needs: the stage, the renderer, the pointing session and the caption.
struct SequenceRender {
  const SequenceJob& job;
  std::unique_ptr<render::Renderer> renderer;
  render::Stage stage;
  std::unique_ptr<PluginHost> host;
  std::unique_ptr<PointingSession> session;
  PointingCharacter character;
  std::string caption;
  std::string frames_dir;

  render::CharacterDraw& trainer() { return stage.scene.characters.at(0); }

  // Solves the step's target; the gesture starts at time 0 of the session.
  Status solve(PlannedStep& p) {
    session->select(stage.scene.objects, p.object, character, 0.0);
    const PointingState& state = session->state();
    if (state.status != "ok" || !state.result || !state.source)
      return make_error("{}: {}{}", step_label(p), state.status, state.reason.empty() ? "" : ": " + state.reason);
    return {};
  }
  double stroke_s() const {
    const PointingState& state = session->state();
    return double(state.source->stroke_frame()) / state.result->motion.frame_rate;
  }

  Status plan(const ScenarioSequence& sequence, std::vector<PlannedStep>& steps);
  Status plan_look(std::vector<PlannedStep>& steps, size_t index);
  Status render_step(PlannedStep& p, int total_frames);
  Status frame(int index);
  void record_stroke(PlannedStep& p);
};

Status SequenceRender::plan(const ScenarioSequence& sequence, std::vector<PlannedStep>& steps) {
  double t = 0.0;
  render::Camera camera = stage.scene.camera;  // the one each step starts with
  for (size_t i = 0; i < sequence.steps.size(); ++i) {
    PlannedStep p;
    p.index = i;
    p.step = &sequence.steps[i];
    p.start_s = t;
    double duration = 0.0;
    switch (p.step->type) {
      case SequenceStepType::kPoint: {
        p.object = stage.find_object(p.step->object);
        if (p.object < 0) return make_error("{}: the stage has no object of that name", step_label(p));
        if (Status s = solve(p); !s) return s;
        p.stroke_s = stroke_s();
        duration = session->state().result->motion.duration() + p.step->seconds;
        p.skeleton = &session->state().source->skeleton();
        p.units_per_metre = session->state().source->units_per_metre;
        p.first_pose = *session->pose(0.0);
        p.last_pose = *session->pose(duration);
        break;
      }
      case SequenceStepType::kCamera: {
        auto named = std::find_if(stage.cameras.begin(), stage.cameras.end(), [&](const auto& c) { return c.name == p.step->camera; });
        if (named == stage.cameras.end()) return make_error("{}: the stage has no camera of that name", step_label(p));
        camera = named->camera;
        break;
      }
      case SequenceStepType::kLookAtCamera:
        p.camera_world = camera.position;
        duration = p.step->seconds;
        break;
      case SequenceStepType::kHold:
      case SequenceStepType::kWaitClick: duration = p.step->seconds; break;  // offscreen, nobody clicks: a pause
      case SequenceStepType::kCaption: break;                                   // takes no time
    }
    t += duration;
    p.end_s = t;
    p.start_frame = int(std::lround(p.start_s * job.fps));
    p.end_frame = int(std::lround(p.end_s * job.fps));
    if (p.object >= 0 && p.end_frame > p.start_frame)
      p.stroke_frame = std::clamp(int(std::lround((p.start_s + p.stroke_s) * job.fps)), p.start_frame, p.end_frame - 1);
    steps.push_back(std::move(p));
  }
  // Looks need the poses around them: every gesture is solved by now.
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].step->type == SequenceStepType::kLookAtCamera)
      if (Status s = plan_look(steps, i); !s) return make_error("{}: cannot be synthesized: {}", step_label(steps[i]), s.message());
  return {};
}

// Without gestures the trainer stands as the stage shows it: its default animation at time 0
// (Stage::update), or the rest pose.
Pose still_pose(const render::ModelInfo& info) {
  const int index = render::default_animation(info.model);
  if (index < 0) return Pose::rest(info.model.skeleton);
  const Motion& motion = info.model.animations[size_t(index)];
  if (motion.joint_count != info.model.skeleton.size() || motion.frame_count() == 0) return Pose::rest(info.model.skeleton);
  return sample(motion, 0.0);
}

// The trainer stands as the last gesture before the look ended (or as the first one after it
// begins, which is how the sequence starts) and looks at the camera through gaze.look; the
// camera's position goes to the plugin in the character's model space.
Status SequenceRender::plan_look(std::vector<PlannedStep>& steps, size_t index) {
  PlannedStep& look = steps[index];
  const PlannedStep* before = nullptr;
  const PlannedStep* after = nullptr;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].skeleton && steps[i].look.frame_count() == 0) {
      if (i < index) before = &steps[i];
      else if (!after) after = &steps[i];
    }
  const render::ModelInfo& model = renderer->model_info(trainer().model);
  look.skeleton = before ? before->skeleton : after ? after->skeleton : &model.model.skeleton;
  look.units_per_metre = before ? before->units_per_metre : after ? after->units_per_metre : 1.0f;
  const Pose standing = before ? before->last_pose : after ? after->first_pose : still_pose(model);
  ops::LookRequest request;
  request.point = glm::vec3(glm::inverse(character.transform) * glm::vec4(look.camera_world, 1.0f)) * look.units_per_metre;
  request.frames = size_t(std::max<long>(1, std::lround(look.step->seconds * job.fps)) + 1);
  request.frame_rate = float(job.fps);
  auto outcome = ops::look_at_point(*host, "render sequence", *look.skeleton, standing, request);
  if (!outcome) return outcome.error();
  look.look = std::move(outcome->motion);
  look.result = {{"look_at_world", vec_out(look.camera_world)}, {"gaze_error_deg", outcome->error_deg},
                 {"gaze_limited", outcome->limited}, {"head_turn_deg", outcome->correction_deg}};
  return {};
}

// The finger ray drawn at the stroke frame against the target: where it passes closest to the
// target (its end point), and how far from it.
void SequenceRender::record_stroke(PlannedStep& p) {
  const PointingState& state = session->state();
  const ops::Ray& ray = state.drawn_ray_world;
  const glm::vec3 target = state.target_world;
  const float along = glm::dot(target - ray.origin, ray.direction);
  const glm::vec3 closest = ray.origin + ray.direction * along;
  const float angle = glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(target - ray.origin), ray.direction), -1.0f, 1.0f)));
  p.result = {{"status", state.status},
              {"arm", arm_name(state.source->arm)},
              {"stroke_frame", p.stroke_frame},
              {"stroke_s", p.start_s + p.stroke_s},
              {"target_world", vec_out(target)},
              {"finger_ray", {{"origin", vec_out(ray.origin)}, {"direction", vec_out(ray.direction)}}},
              {"ray_end", vec_out(closest)},
              {"pointing_error_mm", 1000.0f * glm::length(target - closest)},
              {"pointing_error_deg", angle}};
}

Status SequenceRender::frame(int index) {
  const render::UiCallback ui = [this] { render::draw_caption(caption); };
  if (Status s = renderer->draw(stage.scene, &ui); !s) return s;
  auto image = renderer->read_back();
  if (!image) return image.error();
  return render::write_png(fmt::format("{}/frame_{:05d}.png", frames_dir, index), *image);
}

void show_progress(int done, int total, const std::string& what) {
  if (!isatty(STDERR_FILENO)) return;
  std::fprintf(stderr, "\rrendering frame %d/%d  %-40s", done, total, what.c_str());
  if (done == total) std::fprintf(stderr, "\n");
}

Status SequenceRender::render_step(PlannedStep& p, int total_frames) {
  const SequenceStep& st = *p.step;
  if (st.type == SequenceStepType::kCaption) caption = st.text;
  if (st.type == SequenceStepType::kCamera)
    if (Status s = stage.use_camera(st.camera); !s) return s;
  const bool pointing = st.type == SequenceStepType::kPoint;
  if (pointing)
    if (Status s = solve(p); !s) return s;
  stage.scene.selected = pointing && job.overlay != "none" ? p.object : -1;
  for (int k = p.start_frame; k < p.end_frame; ++k) {
    stage.scene.debug.clear();
    if (p.look.frame_count() > 0)  // gaze.look's motion starts with the step and ends with it
      trainer().joint_model = model_matrices(*p.skeleton, sample(p.look, std::max(0.0, k / job.fps - p.start_s)));
    if (pointing) {
      // The frame nearest the stroke shows the stroke itself (at most half a frame early or late).
      const double local = k == p.stroke_frame ? p.stroke_s : std::max(0.0, k / job.fps - p.start_s);
      if (auto pose = session->pose(gesture_time(local, p.stroke_s, st.seconds)))
        trainer().joint_model = model_matrices(session->state().source->skeleton(), *pose);
      session->draw_debug(stage.scene.debug, character.transform);
      if (k == p.stroke_frame) record_stroke(p);
    }
    if (Status s = frame(k); !s) return s;
    show_progress(k + 1, total_frames, step_label(p));
  }
  return {};
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (size_t begin = 0; begin <= dirs.size();) {
    const size_t end = std::min(dirs.find(':', begin), dirs.size());
    const std::string dir = dirs.substr(begin, end - begin);
    if (!dir.empty() && access((dir + "/" + program).c_str(), X_OK) == 0) return true;
    begin = end + 1;
  }
  return false;
}

// ffmpeg's H.264 in yuv420p (what players expect) needs even sides: pad by one pixel if not.
Status encode_mp4(const std::string& frames_dir, double fps, const std::string& out) {
  const std::string rate = fmt::format("{}", fps), pattern = frames_dir + "/frame_%05d.png";
  std::vector<std::string> args = {"ffmpeg", "-y", "-loglevel", "error", "-framerate", rate, "-i", pattern,
                                   "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "ffmpeg", nullptr, nullptr, argv.data(), environ) != 0)
    return make_error("{}: cannot start ffmpeg", out);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return make_error("{}: ffmpeg failed (its messages are above)", out);
  return {};
}

// --out DIR: frames and summary.json in DIR; --out F.mp4: both in F_frames/ beside it.
struct SequenceOutputs {
  std::string frames_dir, summary, video;
};
Result<SequenceOutputs> prepare_outputs(const std::string& out) {
  SequenceOutputs o;
  const fs::path path(out);
  if (path.extension() == ".mp4") {
    if (!on_path("ffmpeg"))
      return make_error("--out {}: ffmpeg is missing (not on PATH), so no MP4 can be written; install Debian's ffmpeg, "
                        "or give --out DIR for the PNG frames alone", out);
    o.video = out;
    o.frames_dir = (path.parent_path() / (path.stem().string() + "_frames")).string();
  } else {
    o.frames_dir = out;
  }
  o.summary = (fs::path(o.frames_dir) / "summary.json").string();
  std::error_code ec;
  fs::create_directories(o.frames_dir, ec);
  if (ec) return make_error("--out {}: cannot create {}: {}", out, o.frames_dir, ec.message());
  // Frames of an earlier, longer render would join the video.
  for (const auto& entry : fs::directory_iterator(o.frames_dir, ec))
    if (entry.path().filename().string().starts_with("frame_") && entry.path().extension() == ".png")
      fs::remove(entry.path(), ec);
  return o;
}

ordered summary_json(const SequenceJob& job, const std::vector<PlannedStep>& steps, int frames, const SequenceOutputs& o) {
  ordered list = ordered::array();
  for (const PlannedStep& p : steps) {
    ordered j = {{"index", p.index}, {"type", sequence_step_type_name(p.step->type)}};
    if (!p.step->object.empty()) j["object"] = p.step->object;
    if (p.step->type == SequenceStepType::kCaption) j["text"] = p.step->text;
    if (!p.step->camera.empty()) j["camera"] = p.step->camera;
    j["start_frame"] = p.start_frame;
    j["end_frame"] = p.end_frame;
    j["start_s"] = p.start_s;
    j["end_s"] = p.end_s;
    for (const auto& [key, value] : p.result.items()) j[key] = value;
    list.push_back(std::move(j));
  }
  const double duration = steps.empty() ? 0.0 : steps.back().end_s;
  return {{"scenario", job.scenario}, {"sequence", job.sequence},   {"fps", job.fps},
          {"frames", frames},         {"duration_s", duration},     {"frame_pattern", "frame_%05d.png"},
          {"frames_dir", o.frames_dir}, {"video", o.video.empty() ? ordered() : ordered(o.video)}, {"steps", list}};
}

// The stage shows the scenario's character, or --character; the cluster is retargeted to the
// one shown (docs/retargeting.md), as `deixis run` does.
// The scenario's arm limits go with its own character only; --ik-limits with any (as in run).
Result<SequenceRender> open_sequence_render(const SequenceJob& job, glm::uvec2 size, const Scenario& scenario) {
  const std::string character_path = job.character.empty() ? "" : resolve_content_path(job.character);
  PointingOptions pointing{resolve_content_path(job.db), job.cluster, false};
  choose_stage_character(pointing, character_path, &scenario);
  if (Status s = ops::apply_ik_limits_option(pointing.ik_limits, job.ik_limits); !s) return s.error();
  render::RendererOptions options;
  options.width = size.x;
  options.height = size.y;
  options.gpu.gpu = job.gpu;
  options.shader_dir = job.shader_dir;
  options.msaa = !job.no_msaa;
  options.ui = true;  // captions are drawn with Dear ImGui
  auto renderer = render::Renderer::create(options);
  if (!renderer) return renderer.error();
  render::StageOptions stage_options;
  stage_options.scenario_path = resolve_content_path(job.scenario);
  stage_options.character_path = character_path;
  auto stage = render::load_stage(**renderer, stage_options);
  if (!stage) return stage.error();
  for (const auto& warning : stage->warnings) spdlog::warn("{}", warning);
  SequenceRender r{job, std::move(*renderer), std::move(*stage), nullptr, nullptr, {}, {}, {}};
  r.host = ops::open_plugins(job.executable_dir, job.plugin_paths);
  r.session = std::make_unique<PointingSession>(*r.host, pointing);
  // A character that lacks a humanoid role cannot point at all: the render fails saying which.
  if (r.session->character_error()) return make_error("{}", r.session->load_error());
  r.character.transform = r.trainer().transform;
  r.character.joint_count = r.renderer->model_info(r.trainer().model).model.skeleton.size();
  const bool all = job.overlay == "all";
  for (render::DebugLayer layer : {render::DebugLayer::Cone, render::DebugLayer::Trajectory, render::DebugLayer::Bounds})
    r.stage.scene.debug.enabled[size_t(layer)] = all;
  for (render::DebugLayer layer : {render::DebugLayer::FingerRay, render::DebugLayer::Target})
    r.stage.scene.debug.enabled[size_t(layer)] = job.overlay != "none";
  return r;
}

// Before the first gesture the trainer stands as that gesture starts (not in its T-pose rest).
void start_pose(SequenceRender& r, std::vector<PlannedStep>& steps) {
  for (PlannedStep& p : steps) {
    if (p.object < 0 || !r.solve(p)) continue;
    if (auto pose = r.session->pose(0.0)) r.trainer().joint_model = model_matrices(r.session->state().source->skeleton(), *pose);
    return;
  }
  r.stage.update(*r.renderer, 0.0);
}

int SequenceJob::Run() const {
  auto fail = [](const std::string& message, int code = kExitFailed) {
    print_error(message);
    return code;
  };
  auto size = render::parse_size(this->size);
  if (!size) return fail(size.error().message, kExitUsage);
  if (!(fps >= 1.0 && fps <= 240.0)) return fail(fmt::format("--fps {}: expected 1 to 240 frames per second", fps), kExitUsage);
  if (overlay != "ray" && overlay != "all" && overlay != "none")
    return fail("--overlay '" + overlay + "': expected ray, all or none", kExitUsage);
  auto scenario_file = load_scenario(resolve_content_path(scenario));
  if (!scenario_file) return fail(scenario_file.error().message);
  const ScenarioSequence* wanted = scenario_file->sequence(sequence);
  if (!wanted) {
    std::string names;
    for (const auto& q : scenario_file->sequences) names += (names.empty() ? "" : ", ") + q.name;
    return fail(fmt::format("{}: no sequence '{}' (sequences: {})", scenario, sequence, names.empty() ? "none" : names));
  }
  auto outputs = prepare_outputs(out);
  if (!outputs) return fail(outputs.error().message);
  auto r = open_sequence_render(*this, *size, *scenario_file);
  if (!r) return fail(r.error().message);
  r->frames_dir = outputs->frames_dir;
  std::vector<PlannedStep> steps;
  if (Status s = r->plan(*wanted, steps); !s) return fail(fmt::format("sequence '{}': {}", sequence, s.message()));
  const int total = std::max(1, steps.back().end_frame);
  start_pose(*r, steps);
  for (PlannedStep& p : steps)
    if (Status s = r->render_step(p, total); !s) return fail(fmt::format("sequence '{}': {}: {}", sequence, step_label(p), s.message()));
  if (steps.back().end_frame == 0)
    if (Status s = r->frame(0); !s) return fail(s.message());  // a sequence of no duration still shows its first frame
  ordered summary = summary_json(*this, steps, total, *outputs);
  if (const ordered pointing = r->session->report_json(); pointing.contains("character"))
    summary["character"] = pointing["character"];  // the retargeted character: file, roles, leg scale
  std::ofstream(outputs->summary) << summary.dump(2) << "\n";
  if (!outputs->video.empty())
    if (Status s = encode_mp4(outputs->frames_dir, fps, outputs->video); !s) return fail(s.message());
  if (json) std::printf("%s\n", summary.dump(2).c_str());
  else std::printf("sequence %s: %d frames (%.2f s at %g fps) in %s%s%s\n", sequence.c_str(), total, steps.back().end_s, fps,
                   outputs->frames_dir.c_str(), outputs->video.empty() ? "" : ", video ", outputs->video.c_str());
  return kExitOk;
}

void setup_sequence(CLI::App* render, AppContext& context) {
  auto job = std::make_shared<SequenceJob>();
  CLI::App* command = render->add_subcommand("sequence", "Render a scenario's training sequence: PNG frames, a JSON summary, an MP4 with ffmpeg");
  command->add_option("--scenario", job->scenario, "Scenario file")->capture_default_str();
  command->add_option("--character", job->character,
                      "Character glTF/GLB that performs it (default: the scenario's); the gestures are retargeted to it");
  command->add_option("--ik-limits", job->ik_limits, kStageIkLimitsHelp);
  command->add_option("--sequence", job->sequence, "Name of the scenario's sequence")->required();
  command->add_option("--out", job->out, "Folder for frame_00000.png ... and summary.json, or FILE.mp4 (frames in FILE_frames/)")->required();
  command->add_option("--size", job->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  command->add_option("--fps", job->fps, "Frames per second")->capture_default_str();
  command->add_option("--db", job->db, "Gesture database")->capture_default_str();
  command->add_option("--cluster", job->cluster, "Cluster of pointing examples")->capture_default_str();
  command->add_option("--overlay", job->overlay, "ray (finger ray, target, selection), all (and cone, trajectory), none")->capture_default_str();
  command->add_option("--gpu", job->gpu, "Use the Vulkan device whose name contains this (also DEIXIS_GPU)");
  command->add_option("--shader-dir", job->shader_dir, "Folder of compiled shaders (also DEIXIS_SHADER_DIR)");
  command->add_flag("--no-msaa", job->no_msaa, "Disable 4x multisampling");
  command->add_flag("--json", job->json, "Also print the summary to stdout");
  command->callback([job, &context] {
    job->executable_dir = context.executable_dir;
    job->plugin_paths = context.options.plugin_paths;
    context.exit_code = job->Run();
  });
}

void setup(CLI::App& root, AppContext& context) {
  auto job = std::make_shared<RenderJob>();
  CLI::App* command = root.add_subcommand("render", "Render one frame of a scenario offscreen to a PNG file");
  command->add_option("--scenario", job->scenario, "Scenario file ('none': the character alone)")->capture_default_str();
  command->add_option("--character", job->character, "Character glTF/GLB (default: the scenario's)");
  command->add_option("--size", job->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  command->add_option("--time", job->time_s, "Animation time in seconds")->capture_default_str();
  command->add_option("--camera", job->camera, "Scenario camera name");
  command->add_option("--select", job->select, "Object to show selected");
  command->add_flag("--ui", job->ui, "Draw the UI panels over the frame");
  command->add_option("--out", job->out, "Output PNG file (required)");
  command->add_option("--gpu", job->gpu, "Use the Vulkan device whose name contains this (also DEIXIS_GPU)");
  command->add_option("--shader-dir", job->shader_dir, "Folder of compiled shaders (also DEIXIS_SHADER_DIR)");
  command->add_flag("--no-msaa", job->no_msaa, "Disable 4x multisampling");
  command->add_flag("--no-lod", job->no_lod, "Always draw meshes at full detail (no simplified levels)");
  command->add_flag("--validation", job->validation, "Enable Vulkan validation layers; any message fails");
  setup_sequence(command, context);
  command->callback([job, command, &context] {
    if (command->got_subcommand("sequence")) return;  // `render sequence` ran and set the exit code
    if (job->out.empty()) {
      print_error("render: --out is required");
      context.exit_code = kExitUsage;
      return;
    }
    context.exit_code = job->Run();
  });
}

}  // namespace
DEIXIS_COMMAND(render, setup);
}  // namespace dx::app

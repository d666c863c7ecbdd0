// `deixis run`: the live runtime (engine/runtime). A window when a display is reachable, else
// offscreen frames; device plugins opened with --device stream into the ECS world; selecting
// an object makes the trainer point at it (through the blend.inverse operation).
#include <time.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "deixis/app/command.hpp"
#include "deixis/app/demonstration_feature.hpp"
#include "deixis/app/pointing_systems.hpp"
#include "deixis/asset/scenario.hpp"
#include "deixis/app/sequence_player.hpp"
#include "deixis/editor/editor_feature.hpp"
#include "deixis/ops/retarget.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/runtime/app.hpp"

namespace dx::app {
namespace {

// "FRAME NAME key=value ..." (replace the first device at FRAME) or "FRAME" (close it).
Result<runtime::DeviceAction> parse_action(const std::string& text, runtime::DeviceAction::Kind kind) {
  runtime::DeviceAction action;
  action.kind = kind;
  size_t used = 0;
  try {
    action.frame = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || action.frame < 0) return make_error("'{}': expected FRAME first (a frame number >= 0)", text);
  if (kind == runtime::DeviceAction::Close) return action;
  auto spec = DeviceSpec::parse(text.substr(used));
  if (!spec) return make_error("'{}': {}", text, spec.error().message);
  action.spec = *spec;
  return action;
}

struct RunJob {
  std::string scenario = "content/scenarios/default.json";
  std::string character;
  std::string ik_limits;  // --ik-limits: the pointing character's arm limits (JSON file)
  std::string size = "1280x720";
  std::string gpu;
  std::string shader_dir;
  bool no_vsync = false;
  bool no_msaa = false;
  bool validation = false;
  std::string mapping;  // --mapping, with --character
  std::string db = "content/gestures/default.db";
  std::string vest = "content/vests/paper.json";
  std::string cluster = "point";
  bool no_pointing = false;
  bool demonstrate = false;
  bool edit = false;
  std::string auto_action = "none";
  bool hold_stroke = false;
  std::string sequence;  // --sequence: played from the start
  std::string report;
  bool timings = false;
  std::string clock = "real";
  std::vector<std::string> devices;
  std::vector<std::string> replace_at;
  std::vector<std::string> close_at;
  double stall_s = 2.0;
  runtime::AppOptions app;

  Status configure(const AppContext& context) {
    (void)context;
    auto size = render::parse_size(this->size);
    if (!size) return size.error();
    app.renderer.width = size->x;
    app.renderer.height = size->y;
    app.renderer.gpu.gpu = gpu;
    app.renderer.gpu.validation = validation;
    app.renderer.shader_dir = shader_dir;
    app.renderer.msaa = !no_msaa;
    app.vsync = !no_vsync;
    app.overlays = !sequence.empty();  // offscreen, --sequence's captions are drawn into the frames
    if (clock != "real" && clock != "virtual") return make_error("--clock '{}': expected real or virtual", clock);
    app.virtual_time = clock == "virtual";
    if (!(stall_s > 0.0)) return make_error("--stall-timeout {}: expected seconds > 0", stall_s);
    app.watchdog.stall_after_s = stall_s;
    const std::string scenario_path = resolve_content_path(scenario);
    const bool bare_character =
        !character.empty() && scenario == "content/scenarios/default.json" && !std::filesystem::exists(scenario_path);
    app.stage.scenario_path = (scenario == "none" || bare_character) ? "" : scenario_path;
    app.stage.character_path = character.empty() ? "" : resolve_content_path(character);
    if (!mapping.empty() && character.empty()) return make_error("--mapping {}: it needs --character", mapping);
    app.stage.character_mapping = mapping;
    app.vest_file = vest == "none" ? "" : resolve_content_path(vest);
    for (const std::string& text : devices) {
      auto spec = DeviceSpec::parse(text);
      if (!spec) return make_error("--device '{}': {}", text, spec.error().message);
      app.devices.push_back(*spec);
    }
    for (const std::string& text : replace_at) {
      auto action = parse_action(text, runtime::DeviceAction::Replace);
      if (!action) return make_error("--replace-device {}", action.error().message);
      app.device_actions.push_back(*action);
    }
    for (const std::string& text : close_at) {
      auto action = parse_action(text, runtime::DeviceAction::Close);
      if (!action) return make_error("--close-device {}", action.error().message);
      app.device_actions.push_back(*action);
    }
    return {};
  }

  int Run(const AppContext& context) {
    if (Status s = configure(context); !s) {
      print_error(s.message());
      return kExitUsage;
    }
    PluginHost host(PluginHostOptions::from(context.executable_dir, context.options.plugin_paths));
    (void)host.load_all();  // bad plugins are listed as failed; the app goes on without them
    auto created = runtime::App::create(app, host);
    if (!created) return fail(created.error().message);
    runtime::App& runtime_app = **created;
    std::unique_ptr<DemonstrationFeature> demonstration;
    if (demonstrate) {  // before pointing: its capture must see the vest's pose first
      auto made = make_demonstration(runtime_app);
      if (!made) return fail(made.error().message);
      demonstration = std::move(*made);
    }
    std::unique_ptr<editor::EditorFeature> editor;
    if (edit) {
      auto attached = attach_editor(runtime_app);
      if (!attached) return fail(attached.error().message);
      editor = std::move(*attached);
    }
    std::unique_ptr<PointingFeature> pointing;
    if (!no_pointing) {
      PointingOptions options{resolve_content_path(db), cluster, hold_stroke};
      options.turn = !demonstrate;  // demonstrating, a target out of coverage arms the recording instead
      set_pointing_character(options);
      // Any character's, the scenario's included.
      if (Status s = ops::apply_ik_limits_option(options.ik_limits, ik_limits); !s) return fail(s.message());
      pointing = std::make_unique<PointingFeature>(runtime_app, options);
      // A character that lacks a role cannot point at all: an error, not a degraded run.
      if (pointing->session().character_error()) return fail(pointing->load_error());
      if (!pointing->available())
        std::fprintf(stderr, "deixis: pointing unavailable: %s\n", pointing->load_error().c_str());
    }
    if (demonstration) connect_demonstration(runtime_app, *demonstration, pointing.get());
    auto player = attach_sequences(runtime_app, pointing.get());
    if (!player) return fail(player.error().message);
    if (editor && pointing && ik_limits.empty() && app.stage.character_path.empty())
      follow_edited_ik_limits(runtime_app, *editor, pointing->session());
    if (editor && *player)  // the Sequence panel edits and plays the edited scenario
      (*player)->edit_with(editor->session().scenario(), [&editor](size_t& chosen) { editor->draw_sequence_editor(chosen); });
    const Status ran = runtime_app.run();
    if (runtime_app.devices_panel().recording()) {
      const Status stopped = runtime_app.devices_panel().stop_recording();
      std::fprintf(stderr, "deixis: %s\n", runtime_app.devices_panel().message().c_str());
      if (!stopped) return kExitFailed;
    }
    if (!report.empty()) {
      if (Status s = write_report(runtime_app, pointing.get(), demonstration.get(), player->get()); !s) return fail(s.message());
    }
    if (!ran) return fail(ran.message());
    const runtime::AppResult& result = runtime_app.result();
    if (!result.windowed && !result.frames_dir.empty())
      std::fprintf(stderr, "deixis: wrote %d frames to %s\n", result.frames_drawn, result.frames_dir.c_str());
    if (result.minimised_waits > 0)
      std::fprintf(stderr, "deixis: the window was minimised for %d waits\n", result.minimised_waits);
    if (result.validation.errors + result.validation.warnings > 0)
      return fail(fmt::format("vulkan validation reported {} errors and {} warnings", result.validation.errors,
                              result.validation.warnings));
    return kExitOk;
  }

  // --edit: the scenario file opened for editing (the loader's errors name the JSON path); the
  // stage already shows it. Editing needs the window's mouse.
  Result<std::unique_ptr<editor::EditorFeature>> attach_editor(runtime::App& runtime_app) const {
    if (app.stage.scenario_path.empty()) return make_error("--edit: give --scenario FILE (a scenario file to edit)");
    if (!runtime_app.windowed()) return make_error("--edit needs a window (a display; not --offscreen)");
    auto session = editor::EditSession::open(app.stage.scenario_path);
    if (!session) return make_error("--edit: {}", session.error().message);
    return editor::EditorFeature::attach(runtime_app, std::move(*session));
  }

  // --edit: the scenario's own character points with the arm limits as edited (its `ik_limits`,
  // undo and the Humanoid table reset included); --ik-limits or --character override them, as
  // at start. Set each frame before gesture_playback (Animate) solves the editor's re-selection.
  static void follow_edited_ik_limits(runtime::App& runtime_app, const editor::EditorFeature& editor,
                                      PointingSession& session) {
    runtime_app.world().add_system(ecs::Phase::Input, "editor_ik_limits", [&editor, &session](ecs::World&, const ecs::Tick&) {
      const ScenarioCharacter& character = editor.session().scenario().character;
      if (!character.model.empty()) session.set_ik_limits(character.ik_limits);  // as choose_stage_character
    });
  }

  // The Sequence panel for the scenario's training sequences (none without a scenario file),
  // and --sequence NAME started at the first step.
  Result<std::unique_ptr<SequencePlayer>> attach_sequences(runtime::App& runtime_app, PointingFeature* pointing) const {
    if (app.stage.scenario_path.empty()) {
      if (!sequence.empty()) return make_error("--sequence {}: give --scenario FILE (sequences live in scenario files)", sequence);
      return std::unique_ptr<SequencePlayer>();
    }
    auto scenario = load_scenario(app.stage.scenario_path);
    if (!scenario) return scenario.error();  // the stage loaded it: only a file changed meanwhile fails here
    auto player = std::make_unique<SequencePlayer>(runtime_app, pointing ? &pointing->session() : nullptr, std::move(*scenario));
    if (!sequence.empty())
      if (Status s = player->play(sequence); !s) return make_error("--sequence: {}", s.message());
    return player;
  }

  // Pointing retargets the cluster to the character the stage shows (--character, else the
  // scenario's, with its humanoid mapping); docs/retargeting.md.
  void set_pointing_character(PointingOptions& options) const {
    std::optional<Scenario> scenario;
    if (app.stage.character_path.empty() && !app.stage.scenario_path.empty())
      if (auto loaded = load_scenario(app.stage.scenario_path)) scenario = std::move(*loaded);  // else the stage said why
    choose_stage_character(options, app.stage.character_path, scenario ? &*scenario : nullptr);
    if (!app.stage.character_path.empty()) options.humanoid_mapping = app.stage.character_mapping;  // --mapping
  }

  // The demonstration maps the vest onto the stage's character and stores its takes as the
  // trainer's, the skeleton the clusters are kept on: on another character each accepted
  // segment is retargeted back to the trainer by humanoid roles (motion.retarget), as clusters
  // are retargeted from it to point. Unset when the stage's character is the trainer. The
  // runtime names a character's joints by their roles when a VRM extension or a mapping file
  // gives them (App::build_world), so `stage` then gives its roles by name.
  Result<std::optional<demo::StoredSkeleton>> stored_on_trainer(const PluginHost& host, const Skeleton& stage) const {
    PointingOptions chosen;
    set_pointing_character(chosen);
    if (chosen.character_path.empty()) return std::optional<demo::StoredSkeleton>();
    auto trainer = ops::load_retarget_character(resolve_content_path("content/characters/trainer.glb"));
    if (!trainer) return trainer.error();
    if (ops::same_skeleton(trainer->skeleton, stage)) return std::optional<demo::StoredSkeleton>();
    auto character = ops::load_retarget_character(chosen.character_path, chosen.humanoid_mapping);
    if (!character) return character.error();
    // Renamed by the runtime: the names are the roles; else the file's VRM data and mapping file.
    if (character->skeleton.joint_names != stage.joint_names) character->humanoid = {};
    character->skeleton = stage;
    auto from = std::make_shared<const ops::RetargetCharacter>(std::move(*character));
    auto to = std::make_shared<const Skeleton>(std::move(trainer->skeleton));
    if (auto probe = ops::retarget_motions(host, "run", *from, *to, "trainer", {}); !probe) return probe.error();
    demo::StoredSkeleton stored;
    stored.skeleton = to;
    stored.convert = [&host, from, to](const Motion& motion) -> Result<Motion> {
      auto carried = ops::retarget_motions(host, "run", *from, *to, "trainer", std::span<const Motion>(&motion, 1));
      if (!carried) return carried.error();
      return std::move(carried->front());
    };
    return std::optional<demo::StoredSkeleton>(std::move(stored));
  }

  // The demonstration writes to --db; the shipped database is not written: a copy in out/ is.
  Result<std::unique_ptr<DemonstrationFeature>> make_demonstration(runtime::App& runtime_app) {
    auto action = demo::parse_auto_action(auto_action);
    if (!action) return action.error();
    if (db == "content/gestures/default.db") {
      const std::string copy = "out/demonstration.db";
      std::error_code ec;
      std::filesystem::create_directories("out", ec);
      if (!std::filesystem::exists(copy) &&
          !std::filesystem::copy_file(resolve_content_path(db), copy, ec))
        return make_error("--demonstrate: cannot copy {} to {}: {}", db, copy, ec.message());
      std::fprintf(stderr, "deixis: demonstrating into %s (a copy of the default database)\n", copy.c_str());
      db = copy;
    }
    const Skeleton* skeleton = nullptr;
    runtime_app.world().each<runtime::Character>([&](runtime::Character& c) {
      if (!skeleton) skeleton = c.skeleton;
    });
    if (!skeleton) return make_error("--demonstrate: the scenario has no character");
    demo::SessionOptions options;
    options.db_path = db;
    options.cluster = cluster;
    options.auto_action = *action;
    options.skeleton_name = "trainer";
    auto stored = stored_on_trainer(runtime_app.host(), *skeleton);
    if (!stored) return make_error("--demonstrate: {}", stored.error().message);
    options.stored_as = std::move(*stored);
    // Records count from now, in the devices' stream time (the world clock in virtual time).
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    options.time_origin_s = app.virtual_time ? runtime_app.world().clock().time_seconds()
                                             : double(now.tv_sec) + double(now.tv_nsec) * 1e-9;
    auto session = demo::DemonstrationSession::open(options, *skeleton);
    if (!session) return session.error();
    return std::make_unique<DemonstrationFeature>(runtime_app.world(), runtime_app.devices(), std::move(*session));
  }

  // The panel, the coverage sphere, the synthesis reloaded after each change (and the
  // selection solved again), and a demonstration armed when a target is out of coverage.
  static void connect_demonstration(runtime::App& runtime_app, DemonstrationFeature& demonstration,
                                    PointingFeature* pointing) {
    runtime_app.add_panel([&demonstration] { demonstration.draw_panel(); });
    ecs::World& world = runtime_app.world();
    world.add_system(ecs::Phase::Present, "demonstration_debug", [&demonstration](ecs::World& w, const ecs::Tick&) {
      render::Scene* scene = w.resource<render::Scene>();
      if (scene && !scene->characters.empty()) demonstration.draw_debug(scene->debug, scene->characters.front().transform);
    });
    if (!pointing) return;
    demonstration.compare_with([pointing](const glm::vec3& target_world, const PointingCharacter& character) {
      return pointing->session().synthesize(target_world, character);
    });
    demonstration.on_changed([pointing, &world] {
      pointing->reload();
      runtime::Selection* selection = world.resource<runtime::Selection>();
      if (selection && selection->object >= 0) selection->changed = true;
    });
    auto armed_for = std::make_shared<std::string>();
    world.add_system(ecs::Phase::Present, "demonstration_arm", [&demonstration, pointing, armed_for](ecs::World&, const ecs::Tick&) {
      const PointingState& state = pointing->session().state();
      if (state.status != "insufficient_examples") {
        armed_for->clear();
        return;
      }
      if (*armed_for == state.object) return;
      *armed_for = state.object;
      if (!demonstration.session().recording()) demonstration.queue(demo::Command::ToggleRecording);
    });
  }

  // The pointing result (as before) plus the runtime's devices and systems.
  Status write_report(const runtime::App& runtime_app, const PointingFeature* pointing,
                      const DemonstrationFeature* demonstration, const SequencePlayer* player) const {
    nlohmann::ordered_json json =
        pointing ? pointing->session().report_json() : nlohmann::ordered_json{{"status", "off"}};
    // Measured timings differ from run to run; virtual-time reports leave them out (null)
    // unless --timings asks for them, so two such reports compare byte for byte.
    const nlohmann::ordered_json runtime_json = runtime_app.report(timings || !app.virtual_time);
    for (auto it = runtime_json.begin(); it != runtime_json.end(); ++it) json[it.key()] = it.value();
    if (demonstration) json["demonstration"] = demonstration->report_json();
    if (player) json["sequence"] = player->report_json();
    std::ofstream out(report);
    if (!(out << json.dump(2) << "\n")) return make_error("{}: cannot write the report", report);
    return {};
  }

  static int fail(const std::string& message) {
    print_error(message);
    return kExitFailed;
  }
};

void add_device_options(CLI::App* command, RunJob& job) {
  command->add_option("--device", job.devices, "Open a device at start: \"PLUGIN key=value ...\" (repeatable)");
  command->add_option("--replace-device", job.replace_at,
                      "\"FRAME PLUGIN key=value ...\": replace the first device before that frame (repeatable)");
  command->add_option("--close-device", job.close_at, "FRAME: close the first device before that frame (repeatable)");
  command->add_option("--record-dir", job.app.record_dir,
                      "Folder for recordings of the Record button / R key / --record (default out/recordings)");
  command->add_flag("--record", job.app.record, "Record every device sample from the start (see deixis recording)");
  command->add_option("--stall-timeout", job.stall_s, "Seconds without a valid sample before a device is stalled")
      ->capture_default_str();
  command->add_option("--clock", job.clock, "real, or virtual: fixed frames, devices on the world's clock (repeatable runs)")
      ->capture_default_str();
  command->add_option("--input-hz", job.app.input_hz, "Fixed steps per second: device input, animation, IK (1..1000)")
      ->capture_default_str();
  command->add_option("--frame-hz", job.app.frame_hz, "Frames per second of scenario time offscreen and in virtual time")
      ->capture_default_str();
}

void add_view_options(CLI::App* command, RunJob& job) {
  command->add_option("--scenario", job.scenario, "Scenario file ('none': the character alone)")->capture_default_str();
  command->add_option("--character", job.character, "Character glTF/GLB (default: the scenario's)");
  command->add_option("--mapping", job.mapping,
                      "With --character: its humanoid mapping file (role -> joint name, as `deixis info --mapping`)");
  command->add_option("--size", job.size, "Window size WIDTHxHEIGHT")->capture_default_str();
  command->add_option("--frames", job.app.frames, "Stop after N frames (0: until closed; offscreen 30)");
  command->add_flag("--offscreen", job.app.offscreen, "Never open a window: render offscreen");
  command->add_option("--screenshot", job.app.screenshot, "Write the last frame to this PNG");
  command->add_option("--resize", job.app.resize_to, "Resize the window to WxH halfway through --frames");
  command->add_flag("--minimise", job.app.minimise, "Minimise the window after a third of --frames, restore it a second later");
  command->add_option("--select", job.app.select, "Object selected at start");
  command->add_option("--vest", job.vest, "Vest file: which channels feed which body sites (docs/vest.md; 'none': every "
                                          "channel named after a site, no file)")
      ->capture_default_str();
  command->add_option("--calibrate-at", job.app.calibrate_at_s,
                      "Scenario seconds: request the T-pose calibration then (as the Calibrate button does)");
  command->add_option("--frames-dir", job.app.offscreen_dir, "Offscreen: folder for the frames ('-': write none)");
  command->add_option("--gpu", job.gpu, "Use the Vulkan device whose name contains this (also DEIXIS_GPU)");
  command->add_option("--shader-dir", job.shader_dir, "Folder of compiled shaders (also DEIXIS_SHADER_DIR)");
  command->add_flag("--no-vsync", job.no_vsync, "Present without waiting for vertical sync");
  command->add_flag("--no-msaa", job.no_msaa, "Disable 4x multisampling");
  command->add_flag("--validation", job.validation, "Enable Vulkan validation layers; any message fails");
}

void setup(CLI::App& root, AppContext& context) {
  auto job = std::make_shared<RunJob>();
  CLI::App* command = root.add_subcommand("run", "The live runtime: devices, pointing, orbit/pan/zoom, click to select");
  add_view_options(command, *job);
  add_device_options(command, *job);
  command->add_option("--db", job->db, "Gesture database for pointing")->capture_default_str();
  command->add_option("--cluster", job->cluster, "Cluster of pointing examples")->capture_default_str();
  CLI::Option* limits_option = command->add_option("--ik-limits", job->ik_limits, kStageIkLimitsHelp);
  CLI::Option* no_pointing =
      command->add_flag("--no-pointing", job->no_pointing, "Selecting an object does not make the trainer point");
  limits_option->excludes(no_pointing);
  command->add_flag("--hold-stroke", job->hold_stroke, "Hold the stroke posture instead of returning to rest");
  command->add_flag("--demonstrate", job->demonstrate,
                    "Programming by demonstration: the Demonstration panel, keys and the remote's buttons change --db "
                    "(the default database is copied to out/demonstration.db first; docs/demonstration.md)");
  command->add_flag("--edit", job->edit,
                    "Edit the scenario in the window: handles, the Editor panel, undo/redo, Ctrl+S saves "
                    "(docs/scenarios.md, \"The editor\")");
  command->add_option("--auto", job->auto_action, "With --demonstrate: every accepted segment does create, refine or none")
      ->capture_default_str();
  command->add_option("--sequence", job->sequence,
                      "Play this training sequence of the scenario from the start (the Sequence panel plays any; "
                      "docs/scenarios.md)");
  command->add_option("--report", job->report, "Write the pointing result, devices and systems as JSON at exit");
  command->add_flag("--timings", job->timings, "Put measured timings in a virtual-time report too");
  command->callback([job, &context] { context.exit_code = job->Run(context); });
}

}  // namespace
DEIXIS_COMMAND(run, setup);
}  // namespace dx::app

// `deixis demonstrate`: programming by demonstration without a window. The runtime's own
// systems (device input, the vest's calibration and mapping) drive a character; the
// demonstration feature segments its motion and turns button presses (or, with --auto, every
// accepted segment) into gesture-database changes. docs/demonstration.md.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "deixis/app/command.hpp"
#include "deixis/app/demonstration_feature.hpp"
#include "deixis/asset/load_model.hpp"
#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/runtime/systems.hpp"

namespace dx::app {
namespace {

constexpr const char* kCommand = "demonstrate";

Result<glm::vec3> parse_vec3(const std::string& text, const char* option) {
  glm::vec3 v;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%f,%f,%f%c", &v.x, &v.y, &v.z, &tail) != 3 || !std::isfinite(v.x + v.y + v.z))
    return make_error("{} '{}': expected X,Y,Z (three numbers)", option, text);
  return v;
}

// The synthesis towards `target` with the cluster as the database holds it now.
nlohmann::ordered_json solve_json(const PluginHost& host, const std::string& db, const std::string& cluster,
                                  const glm::vec3& target) {
  auto source = ops::load_cluster_source(host, kCommand, db, cluster);
  if (!source) return {{"status", "error"}, {"reason", source.error().message}};
  ops::BlendClient client(host, kCommand, **source);
  ops::BlendRequest request;
  request.target = target;
  auto outcome = client.solve(request);
  if (!outcome) return {{"status", "error"}, {"reason", outcome.error().message}};
  return {{"status", ops::blend_status_name(outcome->status)},
          {"reason", outcome->reason},
          {"final_error_mm", outcome->final_error_mm}};
}

struct DemonstrateJob {
  std::vector<std::string> devices;
  std::string vest = "content/vests/paper.json";
  std::string db;
  std::string cluster;
  std::string auto_action = "none";
  std::string character;
  std::string segmentation;
  std::string clock = "real";
  std::string target;
  std::string commands;
  double seconds = 60;
  double calibrate_at = 0.5;
  double countdown = -1;
  double input_hz = 120;
  double stall_s = 2.0;
  bool json = false;

  struct Parsed {
    std::vector<DeviceSpec> devices;
    demo::SessionOptions session;
    std::optional<glm::vec3> target;
    std::vector<std::pair<double, demo::Command>> commands;  // scripted, by stream time
    bool virtual_time = false;
  };

  // "t:name,t:name" (names as in docs/demonstration.md: create, refine, undo, ...).
  static Result<std::vector<std::pair<double, demo::Command>>> parse_commands(const std::string& text) {
    std::vector<std::pair<double, demo::Command>> out;
    size_t pos = 0;
    while (!text.empty() && pos <= text.size()) {
      const size_t end = std::min(text.find(',', pos), text.size());
      const std::string item = text.substr(pos, end - pos);
      const size_t colon = item.find(':');
      char* stop = nullptr;
      const double t = colon == std::string::npos ? -1 : std::strtod(item.c_str(), &stop);
      const auto command = colon == std::string::npos ? std::nullopt : demo::parse_command(item.substr(colon + 1));
      if (!(t >= 0) || stop != item.c_str() + colon || !command)
        return make_error("--commands '{}': expected t:command with t >= 0 seconds and a command of "
                          "docs/demonstration.md (create, refine, replace, delete, discard, undo, ...)", item);
      out.emplace_back(t, *command);
      pos = end + 1;
    }
    std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    return out;
  }

  Result<Parsed> parse() const {
    Parsed p;
    if (devices.empty()) return make_error("--device: at least one device is needed (e.g. \"sim_device motion=clip.bvh\")");
    for (const std::string& text : devices) {
      auto spec = DeviceSpec::parse(text);
      if (!spec) return make_error("--device '{}': {}", text, spec.error().message);
      p.devices.push_back(*spec);
    }
    auto action = demo::parse_auto_action(auto_action);
    if (!action) return action.error();
    if (clock != "real" && clock != "virtual") return make_error("--clock '{}': expected real or virtual", clock);
    if (!(seconds > 0) || !(input_hz >= 10 && input_hz <= 1000))
      return make_error("--seconds must be > 0 and --input-hz within 10..1000");
    p.virtual_time = clock == "virtual";
    p.session.db_path = db;
    p.session.cluster = cluster;
    p.session.auto_action = *action;
    p.session.record_at_start = *action != demo::AutoAction::None;
    if (!segmentation.empty()) {
      auto options = demo::parse_segmentation(segmentation);
      if (!options) return make_error("--segmentation: {}", options.error().message);
      p.session.segmentation = *options;
    }
    auto scripted = parse_commands(commands);
    if (!scripted) return scripted.error();
    p.commands = std::move(*scripted);
    if (!target.empty()) {
      auto v = parse_vec3(target, "--target");
      if (!v) return v.error();
      p.target = *v;
    }
    return p;
  }

  // --character, else the cluster's own skeleton, else the default trainer.
  Result<Skeleton> load_skeleton(std::string* name) const {
    if (!character.empty()) {
      auto model = load_model(resolve_content_path(character));
      if (!model) return model.error();
      *name = std::filesystem::path(character).stem().string();
      return std::move(model->skeleton);
    }
    if (std::filesystem::exists(db)) {
      auto opened = GestureDatabase::open(db, DbOpenMode::kReadOnly);
      if (!opened) return opened.error();
      auto clusters = opened->list_clusters();
      if (!clusters) return clusters.error();
      for (const ClusterInfo& c : *clusters) {
        if (c.name != cluster) continue;
        auto loaded = opened->load_cluster(cluster);
        if (!loaded) return loaded.error();
        *name = loaded->skeleton_name;
        return std::move(loaded->skeleton);
      }
    }
    auto model = load_model(resolve_content_path("content/characters/trainer.glb"));
    if (!model) return model.error();
    *name = "trainer";
    return std::move(model->skeleton);
  }

  int Run(const AppContext& context) {
    auto parsed = parse();
    if (!parsed) {
      print_error(parsed.error().message);
      return kExitUsage;
    }
    std::string skeleton_name;
    auto skeleton = load_skeleton(&skeleton_name);
    if (!skeleton) return fail(skeleton.error().message);
    parsed->session.skeleton_name = skeleton_name;
    const uint64_t open_ns = parsed->virtual_time ? 0 : now_ns();  // devices' stream time 0
    parsed->session.time_origin_s = double(open_ns) * 1e-9;
    auto session = demo::DemonstrationSession::open(parsed->session, *skeleton);
    if (!session) return fail(session.error().message);
    const size_t examples_before = (*session)->example_count();

    PluginHost host(PluginHostOptions::from(context.executable_dir, context.options.plugin_paths));
    (void)host.load_all();
    nlohmann::ordered_json before_json;
    if (parsed->target && examples_before > 0) before_json = solve_json(host, db, cluster, *parsed->target);
    else if (parsed->target) before_json = {{"status", "insufficient_examples"}, {"reason", "the cluster has no examples"}};

    WatchdogOptions watchdog;
    watchdog.stall_after_s = stall_s;
    watchdog.background_reopen = !parsed->virtual_time;  // virtual: reopens follow the virtual clock
    DeviceManager manager(host, watchdog);
    auto world = make_world(*parsed, manager, *skeleton);
    if (!world) return fail(world.error().message);
    DemonstrationFeature feature(**world, manager, std::move(*session));
    add_scripted_commands(**world, feature, parsed->commands);
    for (const DeviceSpec& spec : parsed->devices) manager.open(spec, open_ns);
    run_loop(**world, feature, parsed->virtual_time);

    const demo::DemonstrationSession& s = feature.session();
    nlohmann::ordered_json out;
    out["segments"] = nlohmann::ordered_json::array();
    for (const demo::SegmentRecord& r : s.records()) out["segments"].push_back(segment_json(r));
    out["examples_before"] = examples_before;
    out["examples_after"] = s.example_count();
    out["cluster"] = s.cluster();
    out["feedback"] = feature.feedback_log();
    if (parsed->target) {
      out["target"] = {{"position", {parsed->target->x, parsed->target->y, parsed->target->z}},
                       {"before", before_json},
                       {"after", solve_json(host, db, cluster, *parsed->target)}};
    }
    const std::string failed = failed_devices(manager, (*world)->resource<runtime::Devices>()->now_ns);
    out["device_errors"] = failed;
    if (json) std::cout << out.dump(2) << "\n";
    else print_summary(s, examples_before);
    if (!failed.empty()) return fail(failed);
    if (!s.database_error().empty()) return fail(s.database_error());
    return kExitOk;
  }

  Result<std::unique_ptr<ecs::World>> make_world(const Parsed& p, DeviceManager& manager, const Skeleton& skeleton) {
    ecs::ClockConfig clock;
    clock.step_hz = input_hz;
    clock.deterministic = p.virtual_time;
    clock.steps_per_frame = std::max<uint32_t>(1, uint32_t(std::lround(input_hz / 10)));
    clock.max_steps_per_frame = std::max<uint32_t>(8, uint32_t(std::ceil(input_hz / 10.0)));
    auto world = std::make_unique<ecs::World>(clock);
    world->set_resource<runtime::Devices>(runtime::Devices{&manager, {}, {}, p.virtual_time});
    runtime::VestSettings settings{runtime::default_vest(), false, calibrate_at};
    if (vest != "none") {
      auto loaded = vest::load_vest(resolve_content_path(vest));
      if (!loaded) return loaded.error();
      settings.vest = std::move(*loaded);
    }
    if (countdown >= 0) settings.vest.countdown_s = countdown;
    world->set_resource<runtime::VestSettings>(std::move(settings));
    const ecs::Entity e = world->create();
    world->add(e, runtime::Name{"demonstrator"});
    world->add(e, runtime::Character{-1, glm::mat4(1.0f), &skeleton, nullptr});
    world->add(e, runtime::CharacterPose{});
    world->add_system(ecs::Phase::Input, "device_poll", runtime::device_poll);
    world->add_system(ecs::Phase::Input, "device_lifecycle", runtime::device_lifecycle);
    world->add_system(ecs::Phase::Animate, "animation_playback", runtime::animation_playback);
    world->add_system(ecs::Phase::Animate, "vest_calibrate", runtime::vest_calibrate);
    world->add_system(ecs::Phase::Animate, "device_drive", runtime::device_drive);
    return world;
  }

  // Scripted commands are queued at the first input step at or after their time (before the
  // demonstration's own input system runs them, as a key press would be).
  static void add_scripted_commands(ecs::World& world, DemonstrationFeature& feature,
                                    std::vector<std::pair<double, demo::Command>> commands) {
    auto pending = std::make_shared<std::vector<std::pair<double, demo::Command>>>(std::move(commands));
    world.add_system(ecs::Phase::Input, "scripted_commands", [&feature, pending](ecs::World&, const ecs::Tick& tick) {
      size_t done = 0;
      while (done < pending->size() && (*pending)[done].first <= tick.time) feature.queue((*pending)[done++].second);
      pending->erase(pending->begin(), pending->begin() + long(done));
    });
  }

  // Frames of 0.1 s of stream time: as fast as possible in virtual time, else paced by the
  // wall clock. Progress on a terminal once a second.
  void run_loop(ecs::World& world, DemonstrationFeature& feature, bool virtual_time) const {
    const bool tty = isatty(STDERR_FILENO);
    const auto start = std::chrono::steady_clock::now();
    double shown = 0;
    while (world.clock().time_seconds() < seconds) {
      if (!virtual_time) {
        const auto due = start + std::chrono::duration<double>(world.clock().time_seconds() + 0.1);
        std::this_thread::sleep_until(due);
      }
      world.progress(0.1);
      if (tty && world.clock().time_seconds() - shown >= 1.0) {
        shown = world.clock().time_seconds();
        size_t accepted = 0;
        for (const auto& r : feature.session().records()) accepted += r.accepted;
        std::fprintf(stderr, "\rdemonstrate: %.0f/%.0f s, %zu segments (%zu accepted), %zu examples   ", shown, seconds,
                     feature.session().records().size(), accepted, feature.session().example_count());
      }
    }
    if (tty) std::fprintf(stderr, "\n");
  }

  static std::string failed_devices(DeviceManager& manager, uint64_t now) {
    std::string failed;
    for (const DeviceSnapshot& snap : manager.snapshot(now)) {
      if (snap.status != SlotStatus::Failed) continue;
      failed += fmt::format("{}device '{}' failed: {}", failed.empty() ? "" : "; ", snap.spec, snap.reason);
    }
    return failed;
  }

  static void print_summary(const demo::DemonstrationSession& s, size_t before) {
    for (const demo::SegmentRecord& r : s.records())
      std::printf("%7.2f-%7.2f s  %-8s %-9s %s%s\n", r.start_s, r.end_s, r.accepted ? "accepted" : "rejected",
                  r.action.c_str(), r.example.c_str(), r.reason.empty() ? "" : (" (" + r.reason + ")").c_str());
    std::printf("cluster '%s': %zu examples before, %zu after\n", s.cluster().c_str(), before, s.example_count());
  }

  static uint64_t now_ns() {
    return uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::steady_clock::now().time_since_epoch()).count());
  }

  static int fail(const std::string& message) {
    print_error(message);
    return kExitFailed;
  }
};

void setup(CLI::App& root, AppContext& context) {
  auto job = std::make_shared<DemonstrateJob>();
  CLI::App* c = root.add_subcommand("demonstrate", "Programming by demonstration without a window: segment the vest's "
                                                   "motion and maintain a gesture cluster (docs/demonstration.md)");
  c->add_option("--device", job->devices, "A device: \"PLUGIN key=value ...\" (repeatable)")->required();
  c->add_option("--vest", job->vest, "Vest file ('none': channels named after sites)")->capture_default_str();
  c->add_option("--db", job->db, "Gesture database (created when missing)")->required();
  c->add_option("--cluster", job->cluster, "Cluster the demonstrations go to")->required();
  c->add_option("--auto", job->auto_action, "What every accepted segment does: create, refine or none (buttons decide)")
      ->capture_default_str();
  c->add_option("--seconds", job->seconds, "Stream seconds to run")->capture_default_str();
  c->add_option("--character", job->character, "Skeleton the vest maps onto (default: the cluster's, else the trainer)");
  c->add_option("--segmentation", job->segmentation, "Segmentation parameters \"key=value ...\" (stored in the cluster)");
  c->add_option("--calibrate-at", job->calibrate_at, "Stream seconds: the T-pose calibration request")->capture_default_str();
  c->add_option("--countdown", job->countdown, "Calibration countdown in seconds (default: the vest file's)");
  c->add_option("--clock", job->clock, "real, or virtual (devices with clock=virtual: as fast as possible)")
      ->capture_default_str();
  c->add_option("--input-hz", job->input_hz, "Fixed steps per second")->capture_default_str();
  c->add_option("--stall-timeout", job->stall_s, "Seconds without a sample before a device is stalled")->capture_default_str();
  c->add_option("--commands", job->commands, "Scripted commands \"t:name,...\" at stream seconds (create, refine, "
                                             "replace, delete, discard, undo, toggle_recording, ...; as keys would)");
  c->add_option("--target", job->target, "X,Y,Z (the character's model space): synthesize towards it before and after");
  c->add_flag("--json", job->json, "Print the segments and the result as JSON");
  c->callback([job, &context] { context.exit_code = job->Run(context); });
}

}  // namespace
DEIXIS_COMMAND(demonstrate, setup);
}  // namespace dx::app

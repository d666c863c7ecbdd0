// `deixis run`: the interactive viewer (window), or an offscreen playback without a display.
#include <cstdio>
#include <filesystem>

#include "deixis/app/command.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/render/viewer.hpp"
#if DEIXIS_RUN_POINTING
#include <fstream>

#include "deixis/app/pointing_session.hpp"
#endif

namespace dx::app {
namespace {

struct RunJob {
  std::string scenario = "content/scenarios/default.json";
  std::string character;
  std::string size = "1280x720";
  std::string gpu;
  std::string shader_dir;
  bool no_vsync = false;
  bool no_msaa = false;
  bool validation = false;
  std::string db = "content/gestures/default.db";
  std::string cluster = "point";
  bool no_pointing = false;
  bool hold_stroke = false;
  std::string report;
  render::ViewerOptions viewer;

  int Run() {
    auto size = render::parse_size(this->size);
    if (!size) return fail(size.error().message);
    viewer.renderer.width = size->x;
    viewer.renderer.height = size->y;
    viewer.renderer.gpu.gpu = gpu;
    viewer.renderer.gpu.validation = validation;
    viewer.renderer.shader_dir = shader_dir;
    viewer.renderer.msaa = !no_msaa;
    viewer.vsync = !no_vsync;
    const std::string scenario_path = resolve_content_path(scenario);
    const bool bare_character = !character.empty() && scenario == "content/scenarios/default.json" &&
                                !std::filesystem::exists(scenario_path);
    viewer.stage.scenario_path = (scenario == "none" || bare_character) ? "" : scenario_path;
    viewer.stage.character_path = character.empty() ? "" : resolve_content_path(character);
#if DEIXIS_RUN_POINTING
    // Pointing (docs/rendering.md): a database that cannot be loaded leaves the viewer running;
    // the panel and one line here say why.
    std::unique_ptr<PointingSession> pointing;
    if (!no_pointing) {
      pointing = std::make_unique<PointingSession>(PointingOptions{resolve_content_path(db), cluster, hold_stroke});
      if (!pointing->available()) std::fprintf(stderr, "deixis: pointing unavailable: %s\n", pointing->load_error().c_str());
    }
    auto result = pointing ? render::run_viewer(viewer, pointing->hooks()) : render::run_viewer(viewer);
    if (!result) return fail(result.error().message);
    if (!report.empty()) {
      const nlohmann::ordered_json json = pointing ? pointing->report_json() : nlohmann::ordered_json{{"status", "off"}};
      std::ofstream out(report);
      if (!(out << json.dump(2) << "\n")) return fail(report + ": cannot write the report");
    }
#else
    auto result = render::run_viewer(viewer);
    if (!result) return fail(result.error().message);
#endif
    if (!result->windowed) std::fprintf(stderr, "deixis: wrote %d frames to %s\n", result->frames_drawn, result->frames_dir.c_str());
    if (result->minimised_waits > 0)
      std::fprintf(stderr, "deixis: the window was minimised for %d waits\n", result->minimised_waits);
    if (result->validation.errors + result->validation.warnings > 0)
      return fail(fmt::format("vulkan validation reported {} errors and {} warnings", result->validation.errors,
                              result->validation.warnings));
    return kExitOk;
  }

  static int fail(const std::string& message) {
    print_error(message);
    return kExitFailed;
  }
};

void setup(CLI::App& root, AppContext& context) {
  auto job = std::make_shared<RunJob>();
  CLI::App* command = root.add_subcommand("run", "Interactive viewer: orbit/pan/zoom, click objects to select them");
  command->add_option("--scenario", job->scenario, "Scenario file ('none': the character alone)")->capture_default_str();
  command->add_option("--character", job->character, "Character glTF/GLB (default: the scenario's)");
  command->add_option("--size", job->size, "Window size WIDTHxHEIGHT")->capture_default_str();
  command->add_option("--frames", job->viewer.frames, "Stop after N frames (0: run until closed)");
  command->add_option("--screenshot", job->viewer.screenshot, "Write the last frame to this PNG");
  command->add_option("--resize", job->viewer.resize_to, "Resize the window to WxH halfway through --frames");
  command->add_flag("--minimise", job->viewer.minimise, "Minimise the window after a third of --frames, restore it a second later");
  command->add_option("--select", job->viewer.select, "Object selected at start");
  command->add_option("--frames-dir", job->viewer.offscreen_dir, "Without a display: folder for the frames");
  command->add_option("--gpu", job->gpu, "Use the Vulkan device whose name contains this (also DEIXIS_GPU)");
  command->add_option("--shader-dir", job->shader_dir, "Folder of compiled shaders (also DEIXIS_SHADER_DIR)");
  command->add_flag("--no-vsync", job->no_vsync, "Present without waiting for vertical sync");
  command->add_flag("--no-msaa", job->no_msaa, "Disable 4x multisampling");
  command->add_flag("--validation", job->validation, "Enable Vulkan validation layers; any message fails");
#if DEIXIS_RUN_POINTING
  command->add_option("--db", job->db, "Gesture database for pointing")->capture_default_str();
  command->add_option("--cluster", job->cluster, "Cluster of pointing examples")->capture_default_str();
  command->add_flag("--no-pointing", job->no_pointing, "Selecting an object does not make the trainer point");
  command->add_flag("--hold-stroke", job->hold_stroke, "Hold the stroke posture instead of returning to rest");
  command->add_option("--report", job->report, "Write the last pointing result as JSON at exit");
#endif
  command->callback([job, &context] { context.exit_code = job->Run(); });
}

}  // namespace
DEIXIS_COMMAND(run, setup);
}  // namespace dx::app

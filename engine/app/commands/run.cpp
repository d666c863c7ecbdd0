// `deixis run`: the interactive viewer (window), or an offscreen playback without a display.
#include <cstdio>
#include <filesystem>

#include "deixis/app/command.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/render/viewer.hpp"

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
    auto result = render::run_viewer(viewer);
    if (!result) return fail(result.error().message);
    if (!result->windowed) std::fprintf(stderr, "deixis: wrote %d frames to %s\n", result->frames_drawn, result->frames_dir.c_str());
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
  command->add_option("--select", job->viewer.select, "Object selected at start");
  command->add_option("--frames-dir", job->viewer.offscreen_dir, "Without a display: folder for the frames");
  command->add_option("--gpu", job->gpu, "Use the Vulkan device whose name contains this (also DEIXIS_GPU)");
  command->add_option("--shader-dir", job->shader_dir, "Folder of compiled shaders (also DEIXIS_SHADER_DIR)");
  command->add_flag("--no-vsync", job->no_vsync, "Present without waiting for vertical sync");
  command->add_flag("--no-msaa", job->no_msaa, "Disable 4x multisampling");
  command->add_flag("--validation", job->validation, "Enable Vulkan validation layers; any message fails");
  command->callback([job, &context] { context.exit_code = job->Run(); });
}

}  // namespace
DEIXIS_COMMAND(run, setup);
}  // namespace dx::app

// `deixis render`: one frame of a scenario offscreen, written as PNG.
#include <filesystem>

#include <spdlog/spdlog.h>

#include "deixis/app/command.hpp"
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
  command->add_option("--out", job->out, "Output PNG file")->required();
  command->add_option("--gpu", job->gpu, "Use the Vulkan device whose name contains this (also DEIXIS_GPU)");
  command->add_option("--shader-dir", job->shader_dir, "Folder of compiled shaders (also DEIXIS_SHADER_DIR)");
  command->add_flag("--no-msaa", job->no_msaa, "Disable 4x multisampling");
  command->add_flag("--no-lod", job->no_lod, "Always draw meshes at full detail (no simplified levels)");
  command->add_flag("--validation", job->validation, "Enable Vulkan validation layers; any message fails");
  command->callback([job, &context] { context.exit_code = job->Run(); });
}

}  // namespace
DEIXIS_COMMAND(render, setup);
}  // namespace dx::app

// `deixis bench render`: offscreen frame rate of the default scenario with the character
// animating. Frames are timed from submit to GPU completion; no readback.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "deixis/app/command.hpp"
#include "deixis/render/renderer.hpp"
#include "deixis/render/stage.hpp"

namespace dx::app {
namespace {

struct BenchRenderJob {
  std::string scenario = "content/scenarios/default.json";
  std::string character;
  std::string size = "640x480";
  int frames = 300;
  bool json = false;
  std::string gpu;
  bool no_msaa = false;
  bool no_lod = false;
  uint32_t shadow_size = 1024;

  int Run() const {
    auto size = render::parse_size(this->size);
    if (!size) return fail(size.error().message);
    if (frames < 1) return fail("--frames must be at least 1");
    render::RendererOptions options;
    options.width = size->x;
    options.height = size->y;
    options.gpu.gpu = gpu;
    options.msaa = !no_msaa;
    if (no_lod) options.lod_pixel_error = 0.0f;
    options.ui = false;
    options.shadow_size = shadow_size;
    auto renderer = render::Renderer::create(options);
    if (!renderer) return fail(renderer.error().message);
    render::StageOptions stage_options;
    const std::string scenario_path = resolve_content_path(scenario);
    const bool bare = !character.empty() && scenario == "content/scenarios/default.json" &&
                      !std::filesystem::exists(scenario_path);
    stage_options.scenario_path = (scenario == "none" || bare) ? "" : scenario_path;
    stage_options.character_path = character.empty() ? "" : resolve_content_path(character);
    auto stage = render::load_stage(**renderer, stage_options);
    if (!stage) return fail(stage.error().message);

    // Warm-up frames (pipeline and driver caches), then timed ones. The renderer keeps two
    // frames in flight, as an application does: a frame's time is the interval between
    // consecutive frames (draw() returns once the frame two back has finished), and fps counts
    // from the first timed frame to the completion of the last.
    std::vector<double> ms;
    ms.reserve(size_t(frames));
    const int warmup = std::min(10, frames);
    using clock = std::chrono::steady_clock;
    auto begin = clock::now(), previous = begin;
    for (int i = -warmup; i < frames; ++i) {
      if (i == 0) {
        if (Status s = (*renderer)->wait(); !s) return fail(s.message());
        begin = previous = clock::now();
      }
      stage->update(**renderer, std::max(i, 0) / 60.0);
      if (Status s = (*renderer)->draw(stage->scene); !s) return fail(s.message());
      if (i >= 0) {
        const auto now = clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(now - previous).count());
        previous = now;
      }
    }
    if (Status s = (*renderer)->wait(); !s) return fail(s.message());
    const double total = std::chrono::duration<double, std::milli>(clock::now() - begin).count();
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double p99 = sorted[std::min(sorted.size() - 1, size_t(double(sorted.size()) * 0.99))];
    const double fps = 1000.0 * double(ms.size()) / total;
    const render::FrameStats stats = (*renderer)->last_frame_stats();
    if (json) {
      nlohmann::json out{{"fps", fps},
                         {"frame_ms_median", median},
                         {"frame_ms_p99", p99},
                         {"frames", frames},
                         {"width", size->x},
                         {"height", size->y},
                         {"msaa", int((*renderer)->samples())},
                         {"draws", stats.draws},
                         {"triangles", stats.triangles},
                         {"shadow_triangles", stats.shadow_triangles},
                         {"device", (*renderer)->device_name()}};
      std::printf("%s\n", out.dump().c_str());
    } else {
      std::printf("%s, %ux%u, %d frames, msaa %dx: %.1f fps, median %.2f ms, p99 %.2f ms (%u draws, %llu + %llu shadow triangles)\n",
                  (*renderer)->device_name().c_str(), size->x, size->y, frames, int((*renderer)->samples()), fps,
                  median, p99, stats.draws, (unsigned long long)stats.triangles, (unsigned long long)stats.shadow_triangles);
    }
    return kExitOk;
  }

  static int fail(const std::string& message) {
    print_error(message);
    return kExitFailed;
  }
};

void setup(CLI::App& root, AppContext& context) {
  // `bench` is shared: another file may add its own bench subcommands to it.
  CLI::App* bench = nullptr;
  for (CLI::App* sub : root.get_subcommands([](CLI::App*) { return true; }))
    if (sub->get_name() == "bench") bench = sub;
  if (!bench) {
    bench = root.add_subcommand("bench", "Benchmarks");
    bench->require_subcommand(1);
  }
  auto job = std::make_shared<BenchRenderJob>();
  CLI::App* command = bench->add_subcommand("render", "Offscreen frame rate of a scenario (readback excluded)");
  command->add_option("--scenario", job->scenario, "Scenario file ('none': the character alone)")->capture_default_str();
  command->add_option("--character", job->character, "Character glTF/GLB (default: the scenario's)");
  command->add_option("--size", job->size, "Frame size WIDTHxHEIGHT")->capture_default_str();
  command->add_option("--frames", job->frames, "Timed frames")->capture_default_str();
  command->add_flag("--json", job->json, "Print one JSON object: fps, frame_ms_median, frame_ms_p99, device");
  command->add_option("--gpu", job->gpu, "Use the Vulkan device whose name contains this (also DEIXIS_GPU)");
  command->add_flag("--no-msaa", job->no_msaa, "Disable 4x multisampling");
  command->add_flag("--no-lod", job->no_lod, "Always draw meshes at full detail (no simplified levels)");
  command->add_option("--shadow-size", job->shadow_size, "Shadow map texels per side (0: no shadow pass)")->capture_default_str();
  command->callback([job, &context] { context.exit_code = job->Run(); });
}

}  // namespace
DEIXIS_COMMAND(bench_render, setup);
}  // namespace dx::app

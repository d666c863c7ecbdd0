// `deixis convert IN OUT`: a BVH or glTF animation in, glTF (.glb or .gltf) out, so Blender or
// three.js can open it. glTF input keeps its meshes and skins unless --no-mesh. Exit 0 ok, 1 when
// reading or writing fails, 2 for bad usage.
#include <cstdio>
#include <memory>

#include "deixis/app/command.hpp"
#include "deixis/asset/gltf_export.hpp"
#include "deixis/asset/load_model.hpp"

namespace dx::app {
namespace {

struct ConvertJob {
  std::string input;
  std::string output;
  float frame_rate = 30.0f;   // resampling rate of glTF input animations
  float scale = 0.01f;        // BVH units to metres
  bool keep_end_sites = false;
  bool no_mesh = false;
  std::string animation;      // only this clip (glTF input with several); empty: all

  int Run() const {
    if (asset_format(output) != AssetFormat::kGltf || output.ends_with(".vrm")) {
      print_error(fmt::format("{}: output must end in .glb or .gltf", output));
      return kExitUsage;
    }
    LoadModelOptions options;
    options.gltf.frame_rate = frame_rate;
    options.gltf.decode_images = !no_mesh;
    options.bvh.scale = scale;
    options.bvh.keep_end_sites = keep_end_sites;
    auto model = load_model(resolve_content_path(input), options);
    if (!model) return fail(model.error().message);
    std::vector<Motion> motions;
    for (const auto& motion : model->animations)
      if (animation.empty() || motion.name == animation) motions.push_back(motion);
    if (!animation.empty() && motions.empty())
      return fail(fmt::format("{}: no animation named '{}'", input, animation));
    const bool with_mesh = !no_mesh && !model->meshes.empty();
    if (motions.empty() && !with_mesh) return fail(fmt::format("{}: no animation and no mesh to convert", input));
    Status status = save_gltf_animation(output, model->skeleton, motions, with_mesh ? &*model : nullptr);
    if (!status) return fail(status.message());
    std::printf("%s: %zu joints, %zu animations%s\n", output.c_str(), model->skeleton.size(), motions.size(),
                with_mesh ? fmt::format(", {} meshes", model->meshes.size()).c_str() : "");
    return kExitOk;
  }

  static int fail(const std::string& message) {
    print_error(message);
    return kExitFailed;
  }
};

void setup_convert(CLI::App& root, AppContext& context) {
  auto job = std::make_shared<ConvertJob>();
  CLI::App* command = root.add_subcommand("convert", "Convert a BVH or glTF animation to glTF (.glb or .gltf)");
  command->add_option("IN", job->input, "Input .bvh, .glb, .gltf or .vrm")->required();
  command->add_option("OUT", job->output, "Output .glb or .gltf")->required();
  command->add_option("--fps", job->frame_rate, "Frame rate glTF input animations are resampled at")
      ->capture_default_str()->check(CLI::Range(1.0f, 1000.0f));
  command->add_option("--scale", job->scale, "BVH units to metres (0.01: centimetres)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  command->add_flag("--end-sites", job->keep_end_sites, "Keep BVH End Sites as joints named <parent>_end");
  command->add_flag("--no-mesh", job->no_mesh, "Write only the skeleton and animations");
  command->add_option("--animation", job->animation, "Convert only the clip with this name");
  command->callback([job, &context] { context.exit_code = job->Run(); });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(convert, dx::app::setup_convert);

// `deixis info FILE [--json] [--mapping FILE]`: what a .glb/.gltf/.vrm/.bvh file holds: joints
// and parents, humanoid roles found and missing, meshes, skins, animations. Exit 0 ok, 1 when
// the file cannot be loaded, 2 for bad usage. JSON keys: docs/assets.md.
#include <cstdio>
#include <memory>

#include "deixis/anim/humanoid.hpp"
#include "deixis/app/command.hpp"
#include "deixis/asset/asset_info.hpp"
#include "deixis/asset/load_model.hpp"

namespace dx::app {
namespace {

struct InfoJob {
  std::string file;          // input asset
  std::string mapping_file;  // optional humanoid mapping override (role -> joint name)
  float frame_rate = 30.0f;  // glTF animations are resampled at this rate
  bool json = false;

  int Run() const {
    LoadModelOptions options;
    options.gltf.frame_rate = frame_rate;
    options.gltf.decode_images = false;  // info needs no pixels
    auto model = load_model(resolve_content_path(file), options);
    if (!model) {
      print_error(model.error().message);
      return kExitFailed;
    }
    HumanoidOptions humanoid = humanoid_options_from_extras(model->extras);
    humanoid.mapping_file = mapping_file;
    auto mapping = map_humanoid(model->skeleton, humanoid);
    if (!mapping) {
      print_error(mapping.error().message);
      return kExitFailed;
    }
    const auto info = describe_model(*model, &*mapping);
    if (json) std::printf("%s\n", info.dump(2).c_str());
    else std::fputs(describe_model_text(info).c_str(), stdout);
    return kExitOk;
  }
};

void setup_info(CLI::App& root, AppContext& context) {
  auto job = std::make_shared<InfoJob>();
  CLI::App* command = root.add_subcommand("info", "Describe a .glb/.gltf/.vrm/.bvh file: joints, humanoid roles, meshes, skins, animations");
  command->add_option("FILE", job->file, "Asset file")->required();
  command->add_flag("--json", job->json,
                    "Print JSON: {joints, parents, roles, missing_roles, meshes, skins, animations: [{name, duration_s, frames}], ...}");
  command->add_option("--mapping", job->mapping_file, "Humanoid mapping file (JSON: role -> joint name) that overrides the automatic one");
  command->add_option("--fps", job->frame_rate, "Frame rate glTF animations are resampled at")->capture_default_str()->check(CLI::Range(1.0f, 1000.0f));
  command->callback([job, &context] { context.exit_code = job->Run(); });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(info, dx::app::setup_info);

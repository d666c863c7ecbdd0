// `deixis convert IN OUT`: a BVH or glTF animation in, glTF (.glb or .gltf) out, so Blender or
// three.js can open it. glTF input keeps its meshes and skins unless --no-mesh.
// `deixis convert --join A B ... --out S.bvh [--rest S] [--transition S]`: captures on one
// skeleton joined into one continuous stream (dx::join_motions: holds of each clip's first and
// last pose, minimum-jerk slerp transitions), written as BVH (or glTF), for demonstration
// streams. Exit 0 ok, 1 when reading or writing fails, 2 for bad usage.
#include <cstdio>
#include <memory>

#include "deixis/anim/motion_join.hpp"
#include "deixis/app/command.hpp"
#include "deixis/asset/gltf_export.hpp"
#include "deixis/asset/load_model.hpp"
#include "deixis/gesture/bvh_export.hpp"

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
  std::vector<std::string> join;  // --join: the captures to join, in order
  std::string join_output;        // --out
  MotionJoinOptions join_options;

  int Run() const {
    if (!join.empty() || !join_output.empty()) return RunJoin();
    if (input.empty() || output.empty()) {
      print_error("convert: needs IN and OUT, or --join FILE... --out FILE");
      return kExitUsage;
    }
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

  LoadModelOptions load_options() const {
    LoadModelOptions options;
    options.gltf.frame_rate = frame_rate;
    options.gltf.decode_images = false;
    options.bvh.scale = scale;
    options.bvh.keep_end_sites = keep_end_sites;
    return options;
  }

  // One capture's motion: its clip named --animation, else its first.
  Result<Motion> load_clip(const std::string& path, Skeleton& skeleton) const {
    auto model = load_model(resolve_content_path(path), load_options());
    if (!model) return model.error();
    const Motion* clip = nullptr;
    for (const Motion& motion : model->animations)
      if (!clip && (animation.empty() || motion.name == animation)) clip = &motion;
    if (!clip) return make_error("{}: {}", path, animation.empty() ? "no animation" : "no animation named '" + animation + "'");
    if (skeleton.size() == 0) skeleton = model->skeleton;
    else if (model->skeleton.joint_names != skeleton.joint_names || model->skeleton.parents != skeleton.parents)
      return make_error("{}: its skeleton differs from the first file's (joints or hierarchy); --join needs one skeleton", path);
    return *clip;
  }

  int RunJoin() const {
    if (!input.empty() || !output.empty()) {
      print_error("convert --join: give the files after --join and the result with --out, not IN OUT");
      return kExitUsage;
    }
    const bool bvh_out = join_output.ends_with(".bvh");
    if (join.empty() || (!bvh_out && asset_format(join_output) != AssetFormat::kGltf) || join_output.ends_with(".vrm")) {
      print_error(fmt::format("convert --join: needs FILE... and --out ending in .bvh, .glb or .gltf (got '{}')", join_output));
      return kExitUsage;
    }
    Skeleton skeleton;
    std::vector<Motion> clips;
    for (const std::string& path : join) {
      auto clip = load_clip(path, skeleton);
      if (!clip) return fail(clip.error().message);
      clips.push_back(std::move(*clip));
    }
    auto joined = join_motions(skeleton, clips, join_options);
    if (!joined) return fail(joined.error().message);
    const Status status = bvh_out ? save_bvh(join_output, skeleton, joined->motion, {1.0f / scale})
                                  : save_gltf_animation(join_output, skeleton, {joined->motion}, nullptr);
    if (!status) return fail(status.message());
    std::printf("%s: %zu clips, %.2f s, %zu frames at %g fps\n", join_output.c_str(), clips.size(),
                joined->motion.duration(), joined->motion.frame_count(), joined->motion.frame_rate);
    for (size_t c = 0; c < joined->clips.size(); ++c)
      std::printf("  %s: %.3f .. %.3f s (%s)\n", joined->clips[c].name.c_str(), joined->clips[c].start_s,
                  joined->clips[c].end_s, join[c].c_str());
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
  command->add_option("IN", job->input, "Input .bvh, .glb, .gltf or .vrm");
  command->add_option("OUT", job->output, "Output .glb or .gltf");
  command->add_option("--fps", job->frame_rate, "Frame rate glTF input animations are resampled at")
      ->capture_default_str()->check(CLI::Range(1.0f, 1000.0f));
  command->add_option("--scale", job->scale, "BVH units to metres (0.01: centimetres)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  command->add_flag("--end-sites", job->keep_end_sites, "Keep BVH End Sites as joints named <parent>_end");
  command->add_flag("--no-mesh", job->no_mesh, "Write only the skeleton and animations");
  command->add_option("--animation", job->animation, "Convert only the clip with this name");
  command->add_option("--join", job->join, "Join these captures (one skeleton) into one stream; needs --out");
  command->add_option("--out", job->join_output, "The joined stream: .bvh, .glb or .gltf");
  command->add_option("--rest", job->join_options.rest_s, "Hold of each clip's first and last pose, seconds")
      ->capture_default_str()->check(CLI::Range(0.0, 3600.0));
  command->add_option("--transition", job->join_options.transition_s, "Blend between consecutive clips, seconds")
      ->capture_default_str()->check(CLI::Range(0.0, 3600.0));
  command->add_option("--join-fps", job->join_options.frame_rate, "Frame rate of the stream (default: the first clip's)")
      ->check(CLI::Range(1.0f, 1000.0f));
  command->callback([job, &context] { context.exit_code = job->Run(); });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(convert, dx::app::setup_convert);

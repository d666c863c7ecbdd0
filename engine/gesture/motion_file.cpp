#include "deixis/gesture/motion_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "deixis/asset/gltf_import.hpp"
#if __has_include("deixis/asset/bvh_import.hpp")
#include "deixis/asset/bvh_import.hpp"
#define DEIXIS_GESTURE_HAS_BVH 1
#endif

namespace dx {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

Result<std::vector<FileMotion>> from_model(const std::string& path, Model model) {
  const std::string stem = std::filesystem::path(path).stem().string();
  if (model.animations.empty()) return make_error("{}: no animation to import", path);
  std::vector<FileMotion> result;
  for (auto& animation : model.animations) {
    FileMotion item;
    item.name = model.animations.size() == 1 || animation.name.empty() ? stem : stem + ":" + animation.name;
    item.skeleton_name = stem;
    item.skeleton = model.skeleton;
    item.motion = std::move(animation);
    item.motion.name = item.name;
    result.push_back(std::move(item));
  }
  // Unnamed animations in a file with several: number them so names stay unique.
  if (result.size() > 1)
    for (size_t i = 0; i < result.size(); ++i)
      if (result[i].name == stem) result[i].name = result[i].motion.name = stem + ":" + std::to_string(i);
  return result;
}

}  // namespace

Result<std::vector<FileMotion>> load_motions(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return make_error("{}: no such file", path);
  const std::string ext = lower_extension(path);
  if (ext == ".glb" || ext == ".gltf" || ext == ".vrm") {
    auto model = load_gltf(path);
    if (!model) return model.error();
    return from_model(path, std::move(*model));
  }
  if (ext == ".bvh") {
#ifdef DEIXIS_GESTURE_HAS_BVH
    auto data = load_bvh(path);
    if (!data) return data.error();
    return from_model(path, bvh_to_model(std::move(*data), path));
#else
    return make_error("{}: BVH import is not available in this build", path);
#endif
  }
  return make_error("{}: unknown motion format '{}' (expected .glb, .gltf, .vrm or .bvh)", path, ext);
}

}  // namespace dx

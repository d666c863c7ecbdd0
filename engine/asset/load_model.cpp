#include "deixis/asset/load_model.hpp"

#include <algorithm>
#include <filesystem>

namespace dx {

AssetFormat asset_format(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  if (extension == ".gltf" || extension == ".glb" || extension == ".vrm") return AssetFormat::kGltf;
  if (extension == ".bvh") return AssetFormat::kBvh;
  return AssetFormat::kUnknown;
}

Result<Model> load_model(const std::string& path, const LoadModelOptions& options) {
  switch (asset_format(path)) {
    case AssetFormat::kGltf:
      return load_gltf(path, options.gltf);
    case AssetFormat::kBvh: {
      auto data = load_bvh(path, options.bvh);
      if (!data) return data.error();
      return bvh_to_model(std::move(*data), path);
    }
    case AssetFormat::kUnknown:
      break;
  }
  return make_error("{}: unknown asset format (expected .gltf, .glb, .vrm or .bvh)", path);
}

}  // namespace dx

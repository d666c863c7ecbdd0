#pragma once
// Loads any supported asset by its extension: .gltf/.glb/.vrm through load_gltf, .bvh through
// load_bvh (a Model with the skeleton and one animation, no meshes).
#include <string>

#include "deixis/asset/bvh_import.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace dx {

struct LoadModelOptions {
  GltfImportOptions gltf;
  BvhImportOptions bvh;
};

enum class AssetFormat { kUnknown, kGltf, kBvh };
// Format from the file name's extension (case-insensitive).
AssetFormat asset_format(const std::string& path);

Result<Model> load_model(const std::string& path, const LoadModelOptions& options = {});

}  // namespace dx

#pragma once
// Internal to the glTF importer: glTF animations resampled into dx::Motion.
#include <vector>

#include "deixis/asset/gltf_accessor.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace dx::gltf_detail {

struct AnimationImport {
  const tinygltf::Model* gltf = nullptr;     // input
  const Skeleton* skeleton = nullptr;        // input, built from the nodes
  std::vector<int> node_to_joint;            // input, glTF node index -> joint index
  GltfImportOptions options;                 // input
  AccessorLimits limits;                     // input
  uint64_t file_bytes = 0;                   // input: size of everything read, for the memory cap
  int ignored_channels = 0;                  // output: scale, weights, non-root translation

  Result<Motion> run(int animation_index);
};

}  // namespace dx::gltf_detail

#pragma once
// glTF 2.0 import (.gltf, .glb, .vrm) into dx::Model, through Debian's tinygltf.
//
// Every node of the file becomes one skeleton joint (parents first; several roots allowed).
// Meshes, skins, materials, base-colour images and animations are converted; animations are
// resampled at a fixed frame rate into dx::Motion (joint rotations plus the translation of the
// first root joint). docs/assets.md lists what is imported, what is ignored, and the limits.
//
// Safety: the importer refuses buffer/image URIs that are absolute or contain "..", never
// searches outside the asset's folder, checks every accessor against its buffer before reading,
// caps what a file can make it allocate, and rejects node cycles. Every failure is one line
// naming the file and the reason.
#include <cstdint>
#include <string>

#include "deixis/asset/model.hpp"
#include "deixis/core/error.hpp"

namespace dx {

struct GltfImportOptions {
  float frame_rate = 30.0f;             // animations are resampled at this rate
  bool load_animations = true;
  bool decode_images = true;            // false: Model::images keep names and sizes 0, no pixels
  double max_animation_duration_s = 3600.0;
  uint64_t max_file_bytes = 1ull << 30;       // the .gltf/.glb itself and each external file
  uint64_t max_image_pixels = 1ull << 26;     // per image (64 Mpx = 256 MiB of RGBA)
  // Resampled animation data may take at most this many bytes per byte of input file
  // (or 64 MiB, whichever is larger): a tiny file with two keys 1e6 s apart is refused.
  uint64_t max_animation_bytes_per_file_byte = 64;
};

Result<Model> load_gltf(const std::string& path, const GltfImportOptions& options = {});

}  // namespace dx

#pragma once
// Internal to the glTF importer: bounds-checked reading of glTF accessors (byteStride,
// normalized integer types, sparse substitution, accessors without a bufferView).
// Includes tinygltf, so only the importer's .cpp files include it.
#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "deixis/core/error.hpp"

namespace dx::gltf_detail {

struct AccessorLimits {
  // An accessor without a bufferView (all zeros, optionally sparse) may hold at most this many
  // bytes of elements: it must not let a few bytes of JSON allocate gigabytes.
  uint64_t max_bytes_without_data = 1u << 20;
};

// Reads accessor `index` as floats, `components` per element (the accessor's own count of
// components must equal it). Integer types are converted: normalized ones to [0,1] / [-1,1]
// as the glTF spec says, others as plain numbers. `what` names the use in error messages.
Result<std::vector<float>> read_floats(const tinygltf::Model& model, int index, int components,
                                       const std::string& what, const AccessorLimits& limits);

// Reads accessor `index` as unsigned integers (indices, joint indices); integer component
// types only, no normalization.
Result<std::vector<uint32_t>> read_uints(const tinygltf::Model& model, int index, int components,
                                         const std::string& what, const AccessorLimits& limits);

}  // namespace dx::gltf_detail

#pragma once
// Reading back the .glb files the project writes, to check what the glTF 2.0 spec asks of them
// without a loader in between: accessor bounds equal to the stored floats, unused joint slots
// named 0, no animation channel on a node that carries a skinned mesh.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace dx::test {

struct GlbFile {
  nlohmann::json doc;
  std::vector<uint8_t> bin;  // the BIN chunk (empty when there is none)
};

// The JSON and BIN chunks of a .glb; `error` says why not when it returns false.
inline bool read_glb(const std::string& path, GlbFile& out, std::string& error) {
  std::ifstream file(path, std::ios::binary);
  const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
  auto u32 = [&](size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 20 || std::memcmp(bytes.data(), "glTF", 4) != 0) return error = path + ": not a .glb", false;
  const size_t json_size = u32(12);
  if (u32(16) != 0x4E4F534A || 20 + json_size > bytes.size()) return error = path + ": bad JSON chunk", false;
  out.doc = nlohmann::json::parse(bytes.begin() + 20, bytes.begin() + 20 + json_size, nullptr, false);
  if (out.doc.is_discarded()) return error = path + ": JSON chunk does not parse", false;
  const size_t bin_at = 20 + json_size;
  if (bin_at + 8 <= bytes.size()) {
    const size_t bin_size = u32(bin_at);
    if (u32(bin_at + 4) != 0x004E4942 || bin_at + 8 + bin_size > bytes.size())
      return error = path + ": bad BIN chunk", false;
    out.bin.assign(bytes.begin() + bin_at + 8, bytes.begin() + bin_at + 8 + bin_size);
  }
  return true;
}

inline int component_count(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4" || type == "MAT2") return 4;
  return type == "MAT3" ? 9 : 16;
}

// Element `e`, component `c` of a tightly packed accessor (the writers never interleave).
template <class T>
T accessor_value(const GlbFile& glb, const nlohmann::json& accessor, size_t e, int c) {
  const auto& view = glb.doc["bufferViews"][accessor["bufferView"].get<size_t>()];
  const size_t at = view.value("byteOffset", size_t(0)) + accessor.value("byteOffset", size_t(0)) +
                    (e * component_count(accessor["type"]) + c) * sizeof(T);
  T v{};
  std::memcpy(&v, glb.bin.data() + at, sizeof(T));
  return v;
}

// Every float accessor's declared min/max against the min/max of its stored floats: they must be
// equal as float32 values (the validator's ACCESSOR_MIN_MISMATCH / ACCESSOR_MAX_MISMATCH). Returns
// one line per mismatch, and counts the bounds it compared in `checked`.
inline std::vector<std::string> float_bound_mismatches(const GlbFile& glb, size_t& checked) {
  std::vector<std::string> out;
  checked = 0;
  const auto& accessors = glb.doc.value("accessors", nlohmann::json::array());
  for (size_t a = 0; a < accessors.size(); ++a) {
    const auto& accessor = accessors[a];
    if (accessor["componentType"] != 5126 || !accessor.contains("min") || !accessor.contains("max")) continue;
    const int components = component_count(accessor["type"]);
    const size_t count = accessor["count"];
    for (int c = 0; c < components; ++c) {
      float lo = accessor_value<float>(glb, accessor, 0, c), hi = lo;
      for (size_t e = 1; e < count; ++e) {
        lo = std::min(lo, accessor_value<float>(glb, accessor, e, c));
        hi = std::max(hi, accessor_value<float>(glb, accessor, e, c));
      }
      const double declared_lo = accessor["min"][c], declared_hi = accessor["max"][c];
      if (declared_lo != double(lo) || declared_hi != double(hi))
        out.push_back(fmt::format("accessor {} component {}: declared [{}, {}], stored [{}, {}]", a, c, declared_lo,
                                  declared_hi, lo, hi));
      checked += 2;
    }
  }
  return out;
}

// JOINTS_0 slots whose WEIGHTS_0 is zero but whose joint index is not (the validator's
// ACCESSOR_JOINTS_USED_ZERO_WEIGHT); counts the slots with zero weight in `zero_slots`.
inline size_t zero_weight_slots_naming_a_joint(const GlbFile& glb, size_t& zero_slots) {
  size_t bad = 0;
  zero_slots = 0;
  for (const auto& mesh : glb.doc.value("meshes", nlohmann::json::array()))
    for (const auto& primitive : mesh["primitives"]) {
      const auto& attributes = primitive["attributes"];
      if (!attributes.contains("JOINTS_0") || !attributes.contains("WEIGHTS_0")) continue;
      const auto& joints = glb.doc["accessors"][attributes["JOINTS_0"].get<size_t>()];
      const auto& weights = glb.doc["accessors"][attributes["WEIGHTS_0"].get<size_t>()];
      for (size_t v = 0; v < joints["count"].get<size_t>(); ++v)
        for (int c = 0; c < 4; ++c)
          if (accessor_value<float>(glb, weights, v, c) == 0.0f) {
            ++zero_slots;
            bad += accessor_value<uint16_t>(glb, joints, v, c) != 0;
          }
    }
  return bad;
}

// Animation channels that target a node with a skinned mesh (the validator's
// ANIMATION_CHANNEL_TARGET_NODE_SKIN).
inline size_t channels_on_skinned_mesh_nodes(const GlbFile& glb) {
  size_t bad = 0;
  const auto& nodes = glb.doc.value("nodes", nlohmann::json::array());
  for (const auto& animation : glb.doc.value("animations", nlohmann::json::array()))
    for (const auto& channel : animation["channels"])
      bad += nodes[channel["target"]["node"].get<size_t>()].contains("skin");
  return bad;
}

}  // namespace dx::test

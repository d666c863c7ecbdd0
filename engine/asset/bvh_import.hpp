#pragma once
// BVH (Biovision hierarchy) import: skeleton plus one motion.
//
// Any channel order, 0 to 6 channels per joint, several ROOTs (the first root's position
// channels drive Motion::root_translations), End Sites kept as joints or dropped. Euler
// channels compose in the order they are listed (Zrotation Xrotation Yrotation gives
// Rz * Rx * Ry). Position channels of non-root joints are ignored (the joint keeps its OFFSET),
// except those of the root's only child, which are folded into the root translation.
// Errors name the file and line.
#include <cstdint>
#include <string>
#include <string_view>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/asset/model.hpp"
#include "deixis/core/error.hpp"

namespace dx {

struct BvhImportOptions {
  float scale = 0.01f;          // file units to metres; BVH files are usually in centimetres
  bool keep_end_sites = false;  // true: each End Site becomes a joint "<parent>_end" (no channels)
  // When the first root has exactly one child (joint, or kept End Site) and that child has
  // position channels, its movement is carried by the root translation (exact in that case).
  bool fold_child_translation = true;
  uint64_t max_file_bytes = 1ull << 30;
  int max_joints = 4096;
};

struct BvhData {
  Skeleton skeleton;        // rest rotations identity, rest translations = OFFSET * scale
  Motion motion;            // at 1 / Frame Time; may have 0 frames (a skeleton-only file)
  int channel_count = 0;    // numbers per frame in the file
  float frame_time_s = 0.0f;
};

// Reads a .bvh file. The motion is named after the file (stem).
Result<BvhData> load_bvh(const std::string& path, const BvhImportOptions& options = {});

// Parses BVH text already in memory; `source` names it in errors.
Result<BvhData> parse_bvh(std::string_view text, const std::string& source, const BvhImportOptions& options = {});

// A Model holding the BVH skeleton and its motion (no meshes), for tools that take any asset.
Model bvh_to_model(BvhData data, const std::string& source_path);

}  // namespace dx

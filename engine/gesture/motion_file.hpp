#pragma once
// Motions from files, for import into the gesture database: every animation of a glTF file
// (.gltf/.glb/.vrm, dx::load_gltf) or the motion of a BVH file (dx::load_bvh), each with the
// file's skeleton.
#include <string>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"

namespace dx {

struct FileMotion {
  std::string name;       // the file's stem; "stem:animation" when the file has several
  std::string skeleton_name;  // the file's stem
  Skeleton skeleton;
  Motion motion;
};

// Fails (naming the file) when it cannot be read or has no animation.
Result<std::vector<FileMotion>> load_motions(const std::string& path);

}  // namespace dx

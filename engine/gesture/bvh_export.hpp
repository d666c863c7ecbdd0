#pragma once
// BVH export of a motion on its skeleton (the importer is dx::load_bvh, engine/asset). The
// first root gets 6 channels (Xposition Yposition Zposition Zrotation Xrotation Yrotation),
// every other joint 3 (Zrotation Xrotation Yrotation: R = Rz * Rx * Ry, as the importer
// composes them). BVH has no rest rotations and no scale: a joint's channels hold its whole
// local rotation (Motion stores exactly that), its OFFSET is the rest translation. Leaves get
// a zero End Site. Whitespace in joint names becomes '_'.
#include <string>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"

namespace dx {

struct BvhExportOptions {
  float scale = 100.0f;  // skeleton units to file units: metres to centimetres (load_bvh's default 0.01 undoes it)
};

Status save_bvh(const std::string& path, const Skeleton& skeleton, const Motion& motion, const BvhExportOptions& options = {});

// The Euler angles (degrees, z, x, y) with R = Rz(z) * Rx(x) * Ry(y).
glm::vec3 euler_zxy_deg(const glm::quat& q);

}  // namespace dx

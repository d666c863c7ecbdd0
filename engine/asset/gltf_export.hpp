#pragma once
// glTF 2.0 export of motions on their skeleton (and optionally the meshes of a model), so that
// Blender or three.js open the result: one node per joint with its rest TRS, one animation per
// Motion with LINEAR rotation channels per joint and a translation channel for the root joints.
// Joints whose rotation never leaves the rest pose get no channel (glTF keeps the node's rest).
// .glb writes one binary file; .gltf writes JSON with the buffer embedded as a data: URI.
#include <string>
#include <vector>

#include "deixis/asset/model.hpp"
#include "deixis/core/error.hpp"

namespace dx {

// `mesh_model` (optional): meshes, skins, materials and images to include. Its skeleton must
// have as many joints as `skeleton` (skins and mesh instances refer to joint indices).
Status save_gltf_animation(const std::string& path, const Skeleton& skeleton, const std::vector<Motion>& motions,
                           const Model* mesh_model = nullptr);

// The same, for a whole model: its skeleton, animations, meshes.
Status save_gltf(const std::string& path, const Model& model);

}  // namespace dx

#pragma once
// What `deixis info` reports about a loaded asset, as JSON (docs/assets.md lists the keys).
#include <nlohmann/json.hpp>

#include "deixis/anim/humanoid.hpp"
#include "deixis/asset/model.hpp"

namespace dx {

// Keys: file, joints (names), parents (indices, -1 for roots), roles (role -> joint name),
// missing_roles (required roles not found), missing_optional_roles, role_source, meshes
// ({name, primitives, vertices, triangles, skinned}), skins ({name, joints: names}),
// animations ({name, duration_s, frames, frame_rate}), warnings.
// `mapping` may be null (no role mapping available): roles stay empty, missing_roles too.
nlohmann::ordered_json describe_model(const Model& model, const HumanoidMapping* mapping);

// The same facts as readable text.
std::string describe_model_text(const nlohmann::ordered_json& info);

}  // namespace dx

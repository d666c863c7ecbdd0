#pragma once
// A character's arm limits (CharacterArmLimits, deixis/asset/arm_limits.hpp) as blend.inverse
// takes them (BlendRequest::ik_limits, `dx_ik_limits` of plugin.h): every field, the humanoid
// table's where the author gave none.
#include <optional>

#include "deixis/asset/arm_limits.hpp"
#include <deixis/plugin.h>

namespace dx::ops {

dx_ik_limits to_ik_limits(const CharacterArmLimits& limits);
// None stays none: blend.inverse then uses the humanoid table itself.
std::optional<dx_ik_limits> to_ik_limits(const std::optional<CharacterArmLimits>& limits);

}  // namespace dx::ops

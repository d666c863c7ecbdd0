#pragma once
// A character's arm limits (CharacterArmLimits, deixis/asset/arm_limits.hpp) as blend.inverse
// takes them (BlendRequest::ik_limits, `dx_ik_limits` of plugin.h): every field, the humanoid
// table's where the author gave none.
#include <optional>
#include <string>

#include "deixis/asset/arm_limits.hpp"
#include <deixis/plugin.h>

namespace dx::ops {

dx_ik_limits to_ik_limits(const CharacterArmLimits& limits);
// None stays none: blend.inverse then uses the humanoid table itself.
std::optional<dx_ik_limits> to_ik_limits(const std::optional<CharacterArmLimits>& limits);

// `--ik-limits FILE` of `point`, `run` and `render sequence`: a file replaces the limits the
// pointing character had (the scenario character's, or none), whichever character points; ""
// leaves them. Errors read "--ik-limits <file>: <reason>" (load_character_arm_limits).
Status apply_ik_limits_option(std::optional<CharacterArmLimits>& limits, const std::string& file);

}  // namespace dx::ops

#include "deixis/ops/arm_limits.hpp"

namespace dx::ops {

dx_ik_limits to_ik_limits(const CharacterArmLimits& l) {
  return {sizeof(dx_ik_limits),     l.enabled ? 1u : 0u,        l.shoulder_swing_max_deg, l.shoulder_swing_forward_deg,
          l.shoulder_swing_up_deg,  l.shoulder_twist_min_deg,   l.shoulder_twist_max_deg, l.elbow_flexion_min_deg,
          l.elbow_flexion_max_deg,  l.wrist_swing_max_deg,      l.wrist_twist_min_deg,    l.wrist_twist_max_deg};
}

std::optional<dx_ik_limits> to_ik_limits(const std::optional<CharacterArmLimits>& limits) {
  if (!limits) return std::nullopt;
  return to_ik_limits(*limits);
}

Status apply_ik_limits_option(std::optional<CharacterArmLimits>& limits, const std::string& file) {
  if (file.empty()) return {};
  auto loaded = load_character_arm_limits(file);
  if (!loaded) return make_error("--ik-limits {}", loaded.error().message);
  limits = *loaded;
  return {};
}

}  // namespace dx::ops

#pragma once
// A character's arm joint limits for the final arm IK ("ik.arm", docs/ik.md): the humanoid table
// unless the character's author overrides some of its fields, in a scenario's character entry
// (`ik_limits`, docs/scenarios.md) or a file (`deixis point --ik-limits FILE.json`).
// Reading is strict, as scenarios are: an unknown key, a wrong type, a value out of range or an
// empty range is an error naming the source and the JSON path.
#include <cstdint>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "deixis/core/error.hpp"

namespace dx {

// Degrees; the defaults are the humanoid table (plugins/ik's ArmLimits::humanoid(), checked
// field by field in tests/arm_limits). `given` records which fields the author wrote, so saving writes
// back exactly those and the others keep following the table.
struct CharacterArmLimits {
  bool enabled = true;  // false: no limits
  float shoulder_swing_max_deg = 95.0f;
  float shoulder_swing_forward_deg = 40.0f;
  float shoulder_swing_up_deg = 0.0f;
  float shoulder_twist_min_deg = -100.0f;
  float shoulder_twist_max_deg = 100.0f;
  float elbow_flexion_min_deg = 0.0f;
  float elbow_flexion_max_deg = 150.0f;
  float wrist_swing_max_deg = 80.0f;
  float wrist_twist_min_deg = -90.0f;
  float wrist_twist_max_deg = 90.0f;
  uint32_t given = 0;  // bit i: field i of the JSON form was written (0: enabled, then the order above)
  bool operator==(const CharacterArmLimits&) const = default;
};

// The numeric fields after `enabled`, in the JSON's (and the table's) order, with the range the
// loader accepts: what the scenario editor lists. Field i is bit arm_limit_field_bit(i) of `given`.
struct ArmLimitField {
  const char* name;  // the JSON key, e.g. "elbow_flexion_max_deg"
  float CharacterArmLimits::*member;
  float min_deg, max_deg;
};
std::span<const ArmLimitField> arm_limit_fields();
inline constexpr uint32_t kArmLimitsEnabledBit = 1u;  // `given` bit of "enabled"
constexpr uint32_t arm_limit_field_bit(size_t i) { return 2u << i; }

// Limits as the loader would read back their JSON form (character_arm_limits_json), the same
// errors included: how an edit is checked before it is applied.
Result<CharacterArmLimits> reread_character_arm_limits(const CharacterArmLimits& limits, const std::string& source,
                                                       const std::string& path);

// An object of overrides, e.g. {"elbow_flexion_max_deg": 20}. Errors read
// "<source>: <path>/<key>: <reason>" (path "" for a file of its own, "/character/ik_limits" in a scenario).
Result<CharacterArmLimits> parse_character_arm_limits(const nlohmann::json& j, const std::string& source,
                                                      const std::string& path);
// The fields that were given, in the table's order: parse(json(l)) == l.
nlohmann::ordered_json character_arm_limits_json(const CharacterArmLimits& limits);
// A file holding such an object (`--ik-limits FILE`); errors name the file.
Result<CharacterArmLimits> load_character_arm_limits(const std::string& path);

}  // namespace dx

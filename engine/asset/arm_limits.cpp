#include "deixis/asset/arm_limits.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace dx {
namespace {

using nlohmann::json;

// The numeric fields after `enabled` (bit 0), in the table's order, with the bounds ik.arm
// accepts (ArmLimits::validate), so a bad value is refused where the author wrote it.
constexpr ArmLimitField kNumberFields[] = {
    {"shoulder_swing_max_deg", &CharacterArmLimits::shoulder_swing_max_deg, 0.0f, 180.0f},
    {"shoulder_swing_forward_deg", &CharacterArmLimits::shoulder_swing_forward_deg, -90.0f, 90.0f},
    {"shoulder_swing_up_deg", &CharacterArmLimits::shoulder_swing_up_deg, -90.0f, 90.0f},
    {"shoulder_twist_min_deg", &CharacterArmLimits::shoulder_twist_min_deg, -180.0f, 180.0f},
    {"shoulder_twist_max_deg", &CharacterArmLimits::shoulder_twist_max_deg, -180.0f, 180.0f},
    {"elbow_flexion_min_deg", &CharacterArmLimits::elbow_flexion_min_deg, 0.0f, 180.0f},
    {"elbow_flexion_max_deg", &CharacterArmLimits::elbow_flexion_max_deg, 0.0f, 180.0f},
    {"wrist_swing_max_deg", &CharacterArmLimits::wrist_swing_max_deg, 0.0f, 180.0f},
    {"wrist_twist_min_deg", &CharacterArmLimits::wrist_twist_min_deg, -180.0f, 180.0f},
    {"wrist_twist_max_deg", &CharacterArmLimits::wrist_twist_max_deg, -180.0f, 180.0f},
};
constexpr uint32_t kEnabledBit = kArmLimitsEnabledBit;
constexpr uint32_t number_bit(size_t i) { return arm_limit_field_bit(i); }

// Each min/max pair must stay ordered once merged with the table (a max below the table's min
// is as wrong as a reversed pair); the error names the field the author gave.
Status check_ranges(const CharacterArmLimits& l, const std::string& prefix) {
  for (size_t i = 0; i + 1 < std::size(kNumberFields); ++i) {
    const std::string min_name = kNumberFields[i].name, max_name = kNumberFields[i + 1].name;
    if (!min_name.ends_with("_min_deg")) continue;
    const float lo = l.*kNumberFields[i].member, hi = l.*kNumberFields[i + 1].member;
    if (lo <= hi) continue;
    const std::string& named = (l.given & number_bit(i + 1)) ? max_name : min_name;
    return make_error("{}/{}: the range is empty ({} = {} > {} = {})", prefix, named, min_name, lo, max_name, hi);
  }
  return {};
}

double number_out(float v) { return std::stod(fmt::format("{}", v)); }  // shortest round-trip form

}  // namespace

Result<CharacterArmLimits> parse_character_arm_limits(const json& j, const std::string& source, const std::string& path) {
  const std::string prefix = source + ": " + path;
  if (!j.is_object()) return make_error("{}: expected an object of arm limits (degrees)", path.empty() ? source + ": /" : prefix);
  CharacterArmLimits limits;
  for (const auto& [key, value] : j.items()) {
    if (key == "enabled") {
      if (!value.is_boolean()) return make_error("{}/enabled: expected true or false", prefix);
      limits.enabled = value.get<bool>();
      limits.given |= kEnabledBit;
      continue;
    }
    size_t i = 0;
    while (i < std::size(kNumberFields) && key != kNumberFields[i].name) ++i;
    if (i == std::size(kNumberFields)) return make_error("{}/{}: unknown key", prefix, key);
    const ArmLimitField& field = kNumberFields[i];
    const double v = value.is_number() ? value.get<double>() : NAN;
    if (!std::isfinite(v) || v < field.min_deg || v > field.max_deg)
      return make_error("{}/{}: expected a number of degrees in [{}, {}]", prefix, key, field.min_deg, field.max_deg);
    limits.*field.member = static_cast<float>(v);
    limits.given |= number_bit(i);
  }
  if (Status s = check_ranges(limits, prefix); !s) return s.error();
  return limits;
}

std::span<const ArmLimitField> arm_limit_fields() { return kNumberFields; }

Result<CharacterArmLimits> reread_character_arm_limits(const CharacterArmLimits& limits, const std::string& source,
                                                       const std::string& path) {
  return parse_character_arm_limits(json::parse(character_arm_limits_json(limits).dump()), source, path);
}

nlohmann::ordered_json character_arm_limits_json(const CharacterArmLimits& limits) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  if (limits.given & kEnabledBit) out["enabled"] = limits.enabled;
  for (size_t i = 0; i < std::size(kNumberFields); ++i)
    if (limits.given & number_bit(i)) out[kNumberFields[i].name] = number_out(limits.*kNumberFields[i].member);
  return out;
}

Result<CharacterArmLimits> load_character_arm_limits(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return make_error("{}: no such file (arm limits)", path);
  if (std::filesystem::file_size(path, ec) > (1u << 20)) return make_error("{}: too large for arm limits (limit 1 MiB)", path);
  std::ifstream file(path, std::ios::binary);
  if (!file) return make_error("{}: cannot open", path);
  std::stringstream text;
  text << file.rdbuf();
  const json j = json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return make_error("{}: not valid JSON", path);
  return parse_character_arm_limits(j, path, "");
}

}  // namespace dx

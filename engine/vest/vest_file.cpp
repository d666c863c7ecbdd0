#include "deixis/vest/vest_file.hpp"

#include <array>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "deixis/anim/humanoid.hpp"
#include "deixis/vest/frame_preset.hpp"

namespace dx::vest {
namespace {

using Json = nlohmann::json;

constexpr std::array<std::pair<std::string_view, std::string_view>, 23> kSiteAliases = {{
    {"pelvis", "hips"},
    {"spine", "spine"},
    {"chest", "chest"},
    {"upper_chest", "upperChest"},
    {"neck", "neck"},
    {"head", "head"},
    {"right_shoulder", "rightShoulder"},
    {"right_upper_arm", "rightUpperArm"},
    {"right_forearm", "rightLowerArm"},
    {"right_hand", "rightHand"},
    {"left_shoulder", "leftShoulder"},
    {"left_upper_arm", "leftUpperArm"},
    {"left_forearm", "leftLowerArm"},
    {"left_hand", "leftHand"},
    {"right_upper_leg", "rightUpperLeg"},
    {"right_lower_leg", "rightLowerLeg"},
    {"right_foot", "rightFoot"},
    {"left_upper_leg", "leftUpperLeg"},
    {"left_lower_leg", "leftLowerLeg"},
    {"left_foot", "leftFoot"},
    {"right_thigh", "rightUpperLeg"},
    {"left_thigh", "leftUpperLeg"},
    {"hips", "hips"},
}};

// Every key of `object` must be in `known`; the error names the JSON path.
Status check_keys(const Json& object, std::string_view path, std::initializer_list<std::string_view> known,
                  std::string_view source) {
  for (const auto& [key, value] : object.items()) {
    bool ok = false;
    for (std::string_view k : known) ok = ok || key == k;
    if (ok) continue;
    std::string names;
    for (std::string_view k : known) names += (names.empty() ? "" : ", ") + std::string(k);
    return make_error("{}: {}/{}: unknown key (known: {})", source, path, key, names);
  }
  return Status::Ok();
}

Result<std::string> string_field(const Json& object, std::string_view path, const char* key, bool required,
                                 std::string_view source) {
  if (!object.contains(key)) {
    if (required) return make_error("{}: {}/{}: missing", source, path, key);
    return std::string();
  }
  const Json& value = object.at(key);
  if (!value.is_string() || value.get<std::string>().empty()) {
    return make_error("{}: {}/{}: expected a non-empty string", source, path, key);
  }
  return value.get<std::string>();
}

Result<Site> parse_site(const Json& entry, size_t index, std::string_view source) {
  const std::string path = "/sites/" + std::to_string(index);
  if (!entry.is_object()) return make_error("{}: {}: expected an object", source, path);
  if (Status s = check_keys(entry, path, {"site", "role", "channel", "device", "frame"}, source); !s) return s.error();
  Site site;
  auto name = string_field(entry, path, "site", true, source);
  if (!name) return name.error();
  site.name = *name;
  auto role = string_field(entry, path, "role", false, source);
  auto channel = string_field(entry, path, "channel", false, source);
  auto device = string_field(entry, path, "device", false, source);
  auto frame = string_field(entry, path, "frame", false, source);
  for (auto* r : {&role, &channel, &device, &frame}) {
    if (!*r) return r->error();
  }
  site.role = role->empty() ? site_role(site.name) : *role;
  if (site.role.empty()) {
    return make_error("{}: {}/site: '{}' is not a known site (pelvis, spine, chest, head, right_upper_arm, ...) "
                      "or humanoid role; give \"role\"", source, path, site.name);
  }
  if (!is_humanoid_role(site.role)) return make_error("{}: {}/role: '{}' is not a humanoid role", source, path, site.role);
  site.channel = channel->empty() ? site.name : *channel;
  site.device = *device;
  site.frame = *frame;
  if (!site.frame.empty()) {
    if (auto preset = find_frame_preset(site.frame); !preset) {
      return make_error("{}: {}/frame: {}", source, path, preset.error().message);
    }
  }
  return site;
}

Status parse_sites(const Json& root, VestFile& vest, std::string_view source) {
  if (!root.contains("sites") || !root.at("sites").is_array() || root.at("sites").empty()) {
    return make_error("{}: /sites: expected a non-empty array of sites", source);
  }
  std::set<std::string> names, roles;
  const Json& sites = root.at("sites");
  for (size_t i = 0; i < sites.size(); ++i) {
    auto site = parse_site(sites[i], i, source);
    if (!site) return site.error();
    if (!names.insert(site->name).second) return make_error("{}: /sites/{}/site: '{}' given twice", source, i, site->name);
    if (!roles.insert(site->role).second) {
      return make_error("{}: /sites/{}: role '{}' is fed by two sites", source, i, site->role);
    }
    vest.sites.push_back(std::move(*site));
  }
  return Status::Ok();
}

Status parse_heading(const Json& root, VestFile& vest, std::string_view source) {
  auto heading = string_field(root, "", "heading", false, source);
  if (!heading) return heading.error();
  if (heading->empty() || *heading == "sensor") vest.heading = HeadingMode::Sensor;
  else if (*heading == "north") vest.heading = HeadingMode::North;
  else if (*heading == "free") vest.heading = HeadingMode::Free;
  else return make_error("{}: /heading: '{}' is not north, sensor or free", source, *heading);
  auto heading_site = string_field(root, "", "heading_site", false, source);
  if (!heading_site) return heading_site.error();
  vest.heading_site = heading_site->empty() ? vest.sites.front().name : *heading_site;
  if (vest.site(vest.heading_site) == nullptr) {
    return make_error("{}: /heading_site: '{}' is not one of the sites", source, vest.heading_site);
  }
  return Status::Ok();
}

Status parse_glove(const Json& root, VestFile& vest, std::string_view source) {
  if (!root.contains("glove")) return Status::Ok();
  const Json& glove = root.at("glove");
  if (!glove.is_object()) return make_error("{}: /glove: expected an object", source);
  if (Status s = check_keys(glove, "/glove", {"channel", "device"}, source); !s) return s;
  auto channel = string_field(glove, "/glove", "channel", true, source);
  auto device = string_field(glove, "/glove", "device", false, source);
  if (!channel) return channel.error();
  if (!device) return device.error();
  vest.glove = GloveBinding{*channel, *device};
  return Status::Ok();
}

// An optional number of seconds in 0..60 at the root; `value` keeps its default when absent.
Status seconds_field(const Json& root, const char* key, std::string_view source, double& value) {
  if (!root.contains(key)) return Status::Ok();
  const Json& field = root.at(key);
  if (!field.is_number() || field.get<double>() < 0 || field.get<double>() > 60) {
    return make_error("{}: /{}: expected a number of seconds in 0..60", source, key);
  }
  value = field.get<double>();
  return Status::Ok();
}

}  // namespace

const char* to_string(HeadingMode mode) {
  switch (mode) {
    case HeadingMode::North: return "north";
    case HeadingMode::Sensor: return "sensor";
    case HeadingMode::Free: return "free";
  }
  return "sensor";
}

const Site* VestFile::site(std::string_view name) const {
  for (const Site& s : sites) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::string site_role(std::string_view site_name) {
  for (const auto& [alias, role] : kSiteAliases) {
    if (alias == site_name) return std::string(role);
  }
  return is_humanoid_role(site_name) ? std::string(site_name) : std::string();
}

Result<VestFile> parse_vest(std::string_view json_text, std::string_view source) {
  Json root = Json::parse(json_text, nullptr, false);
  if (root.is_discarded()) return make_error("{}: not valid JSON", source);
  if (!root.is_object()) return make_error("{}: expected a JSON object", source);
  if (Status s = check_keys(root, "", {"name", "sites", "heading", "heading_site", "countdown_s", "calibration_window_s", "glove"}, source); !s) {
    return s.error();
  }
  VestFile vest;
  auto name = string_field(root, "", "name", false, source);
  if (!name) return name.error();
  vest.name = *name;
  if (Status s = parse_sites(root, vest, source); !s) return s.error();
  if (Status s = parse_heading(root, vest, source); !s) return s.error();
  if (Status s = seconds_field(root, "countdown_s", source, vest.countdown_s); !s) return s.error();
  if (Status s = seconds_field(root, "calibration_window_s", source, vest.calibration_window_s); !s) return s.error();
  if (Status s = parse_glove(root, vest, source); !s) return s.error();
  return vest;
}

Result<VestFile> load_vest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error("{}: cannot open vest file", path);
  std::stringstream text;
  text << in.rdbuf();
  return parse_vest(text.str(), path);
}

}  // namespace dx::vest

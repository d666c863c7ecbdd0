// The vest drives the characters: binding sites to device channels, calibration on request,
// and the mapping of the readings onto joints (engine/vest, docs/vest.md).
#include <algorithm>
#include <cstring>
#include <optional>
#include <span>

#include <spdlog/spdlog.h>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/humanoid.hpp"
#include "deixis/core/quat.hpp"
#include "deixis/runtime/systems.hpp"

namespace dx::runtime {
namespace {

constexpr SiteRole kSiteRoles[] = {
    {"spine", "spine"},
    {"chest", "chest"},
    {"head", "head"},
    {"neck", "neck"},
    {"pelvis", "hips"},
    {"right_upper_arm", "rightUpperArm"},
    {"right_forearm", "rightLowerArm"},
    {"right_hand", "rightHand"},
    {"left_upper_arm", "leftUpperArm"},
    {"left_forearm", "leftLowerArm"},
    {"left_hand", "leftHand"},
};

std::vector<std::string> split_words(const std::string& text) {
  std::vector<std::string> words;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t start = text.find_first_not_of(" ,", pos);
    if (start == std::string::npos) break;
    const size_t end = std::min(text.find_first_of(" ,", start), text.size());
    words.push_back(text.substr(start, end - start));
    pos = end;
  }
  return words;
}

std::string channels_key(std::span<const ChannelReading> channels) {
  std::string key;
  for (const ChannelReading& c : channels) key += std::string(c.info.name) + "/" + std::to_string(c.info.type) + ";";
  return key;
}

// Every device's channel list, newest device first: rebinding is needed when it changes.
std::string devices_key(ecs::World& world, const std::map<int, ecs::Entity>& devices) {
  std::string key;
  for (auto it = devices.rbegin(); it != devices.rend(); ++it) {
    if (const DeviceInput* input = world.get<DeviceInput>(it->second)) key += input->name + ":" + channels_key(input->channels) + "|";
  }
  return key;
}

struct Found {
  ecs::Entity device;
  uint32_t channel = 0;
  std::string frame;
};

// The newest device's orientation channel called `site.channel` (of plugin `site.device`
// when the vest names one).
std::optional<Found> find_channel(ecs::World& world, const vest::Site& site, const std::map<int, ecs::Entity>& devices) {
  for (auto it = devices.rbegin(); it != devices.rend(); ++it) {
    const DeviceInput* input = world.get<DeviceInput>(it->second);
    if (!input) continue;
    if (!site.device.empty() && input->name.rfind(site.device + "#", 0) != 0) continue;
    for (uint32_t c = 0; c < input->channels.size(); ++c) {
      const dx_channel_info& info = input->channels[c].info;
      if (info.type == DX_CHANNEL_ORIENTATION && site.channel == info.name) return Found{it->second, c, info.frame};
    }
  }
  return std::nullopt;
}

const vest::VestFile& settings_vest(ecs::World& world) {
  static const vest::VestFile fallback = default_vest();
  const VestSettings* settings = world.resource<VestSettings>();
  return settings ? settings->vest : fallback;
}

// The readings of a drive's sites now (a site whose channel has not spoken yet is invalid).
std::vector<vest::SiteReading> site_readings(ecs::World& world, const DeviceDrive& drive) {
  std::vector<vest::SiteReading> readings(drive.sites.size());
  for (const DeviceDrive::Binding& b : drive.bindings) {
    const DeviceInput* input = world.get<DeviceInput>(b.device);
    if (!input || b.channel >= input->channels.size()) continue;
    const ChannelReading& reading = input->channels[b.channel];
    readings[b.site] = {reading.orientation, reading.valid};
  }
  return readings;
}

// Before any calibration the readings count as absolute in their frame: a sensor reading
// identity means its joint is at rest (what sim_device's y_up channels are made for).
// The glove's values in order when the device does not say (sim_device's 15): thumb, index,
// middle, ring, little, three joints each, of the right hand.
std::vector<std::string> default_glove_roles() {
  std::vector<std::string> roles;
  for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Little"}) {
    const bool thumb = std::strcmp(finger, "Thumb") == 0;
    for (const char* joint : {thumb ? "Metacarpal" : "Proximal", thumb ? "Proximal" : "Intermediate", "Distal"})
      roles.push_back(std::string("right") + finger + joint);
  }
  return roles;
}

// How far a finger joint bends at full flexion (degrees), by its role's last word.
float finger_max_deg(const std::string& role) {
  if (role.ends_with("Metacarpal")) return 40;
  if (role.ends_with("Proximal")) return 80;
  if (role.ends_with("Intermediate")) return 100;
  return 70;  // distal
}

// A finger joint curls its bone towards the palm: in the rest pose (a T-pose: palms down)
// about the axis across the finger, d x (-Y), written in the joint's own frame.
DeviceDrive::Finger make_finger(const Skeleton& skeleton, const std::vector<glm::mat4>& rest, int joint, const std::string& role) {
  int child = -1;
  for (size_t j = size_t(joint) + 1; j < skeleton.size() && child < 0; ++j) {
    if (skeleton.parents[j] == joint) child = int(j);
  }
  const int parent = skeleton.parents[size_t(joint)];
  const glm::vec3 here = glm::vec3(rest[size_t(joint)][3]);
  glm::vec3 along = child >= 0 ? glm::vec3(rest[size_t(child)][3]) - here
                               : here - glm::vec3(rest[size_t(std::max(parent, 0))][3]);
  if (glm::length(along) < 1e-6f) along = glm::vec3(-1, 0, 0);
  glm::vec3 axis = glm::cross(glm::normalize(along), glm::vec3(0, -1, 0));
  if (glm::length(axis) < 1e-4f) axis = glm::vec3(0, 0, 1);
  const glm::quat joint_rotation = glm::normalize(glm::quat_cast(glm::mat3(rest[size_t(joint)])));
  return {joint, glm::normalize(glm::inverse(joint_rotation) * glm::normalize(axis)), finger_max_deg(role)};
}

// Binds the vest's glove channel (the device's "roles" command names its values).
void bind_glove(ecs::World& world, DeviceDrive& drive, const Skeleton& skeleton, const vest::VestFile& vest,
                const std::map<int, ecs::Entity>& devices, DeviceManager* manager) {
  if (!vest.glove) return;
  for (auto it = devices.rbegin(); it != devices.rend(); ++it) {
    const DeviceInput* input = world.get<DeviceInput>(it->second);
    if (!input || (!vest.glove->device.empty() && input->name.rfind(vest.glove->device + "#", 0) != 0)) continue;
    for (uint32_t c = 0; c < input->channels.size(); ++c) {
      const dx_channel_info& info = input->channels[c].info;
      if (info.type != DX_CHANNEL_ANALOG || vest.glove->channel != info.name) continue;
      std::vector<std::string> roles = default_glove_roles();
      if (manager) {
        const CommandReply reply = manager->command(input->device_id, "roles");
        if (reply.ok()) roles = split_words(reply.reply);
      }
      auto mapping = map_humanoid(skeleton);
      if (!mapping) return;
      const std::vector<glm::mat4> rest = model_matrices(skeleton, Pose::rest(skeleton));
      for (const std::string& role : roles) {
        const auto joint = mapping->joint(role);
        drive.fingers.push_back(joint ? make_finger(skeleton, rest, *joint, role) : DeviceDrive::Finger{});
      }
      drive.glove_device = it->second;
      drive.glove_channel = c;
      return;
    }
  }
}

// Flexion 0..1 bends each bound finger joint from its rest rotation.
void drive_glove(ecs::World& world, const DeviceDrive& drive, const Skeleton& skeleton, std::span<glm::quat> local) {
  if (drive.fingers.empty()) return;
  const DeviceInput* input = world.get<DeviceInput>(drive.glove_device);
  if (!input || drive.glove_channel >= input->channels.size() || !input->channels[drive.glove_channel].valid) return;
  const std::vector<float>& values = input->channels[drive.glove_channel].analog;
  for (size_t i = 0; i < drive.fingers.size() && i < values.size(); ++i) {
    const DeviceDrive::Finger& f = drive.fingers[i];
    if (f.joint < 0) continue;
    const float flexion = std::clamp(values[i], 0.0f, 1.0f);
    local[size_t(f.joint)] = skeleton.rest_local[size_t(f.joint)].rotation * glm::angleAxis(glm::radians(f.max_deg * flexion), f.axis);
  }
}

vest::Calibration identity_calibration(size_t sites) {
  vest::Calibration c;
  c.reference.assign(sites, glm::quat(1, 0, 0, 0));
  c.calibrated = true;
  return c;
}

int heading_site_index(const DeviceDrive& drive, const vest::VestFile& vest) {
  for (size_t i = 0; i < drive.sites.size(); ++i) {
    if (drive.sites[i].site == vest.heading_site) return int(i);
  }
  return drive.sites.empty() ? -1 : 0;
}

// A performer holds the T-pose through the countdown. The site that turned most between the
// countdown's start and any reading of the calibration window (its end included), when more
// than this: the calibration was taken in another pose, or while moving (every sensed joint
// then carries that turn), which the message says.
constexpr float kHoldStillDeg = 10.0f;

std::string moved_during_countdown(const DeviceDrive& drive) {
  const std::vector<vest::SiteReading>& start = drive.countdown_readings;
  float worst = 0;
  size_t site = 0;
  for (const std::vector<vest::SiteReading>& held : drive.held_readings) {
    for (size_t i = 0; i < held.size() && i < start.size(); ++i) {
      if (!held[i].valid || !start[i].valid) continue;
      const float turned = rotation_distance_deg(start[i].sensor, held[i].sensor);
      if (turned > worst) worst = turned, site = i;
    }
  }
  if (worst <= kHoldStillDeg) return "";
  return fmt::format("; site '{}' turned {:.0f} deg during the countdown: hold the T-pose until it ends and calibrate "
                     "again", drive.sites[site].site, worst);
}

// The span at the countdown's end whose readings are averaged: the vest's
// calibration_window_s, all of the countdown when that is shorter.
double calibration_window_s(const vest::VestFile& vest) {
  return std::clamp(vest.calibration_window_s, 0.0, vest.countdown_s);
}

// The T-pose is the mean of each site's readings over the window (vest::mean_readings, as
// eval vest's averaged_readings): one reading's sensor noise would stay in every mapped frame.
void finish_calibration(DeviceDrive& drive, const vest::VestFile& vest) {
  const std::vector<vest::SiteReading> held = vest::mean_readings(drive.held_readings);
  vest::Calibration calibration;
  vest::CalibrationJob job{drive.sites, held, vest.heading, heading_site_index(drive, vest), &calibration};
  if (Status s = job.Run(); !s) {
    drive.state = DeviceDrive::State::Failed;
    drive.message = s.message();
    drive.held_readings.clear();
    spdlog::warn("vest calibration failed: {}", drive.message);
    return;
  }
  drive.calibration = std::move(calibration);
  drive.state = DeviceDrive::State::Calibrated;
  const std::string moved = moved_during_countdown(drive);
  const size_t steps = drive.held_readings.size();
  const std::string held_over = steps == 1 ? "on the countdown's last reading"
                                           : fmt::format("on their mean over the countdown's last {:.2f} s ({} steps)",
                                                         calibration_window_s(vest), steps);
  drive.message = fmt::format("calibrated {} sites (heading {}) {}{}", drive.sites.size(), vest::to_string(vest.heading),
                              held_over, moved);
  drive.held_readings.clear();
  if (moved.empty()) spdlog::info("vest: {}", drive.message);
  else spdlog::warn("vest: {}", drive.message);
}

void start_countdown(ecs::World& world, DeviceDrive& drive, const vest::VestFile& vest, double now_s) {
  drive.state = DeviceDrive::State::Countdown;
  drive.countdown_end_s = now_s + vest.countdown_s;
  drive.countdown_readings = site_readings(world, drive);
  drive.held_readings.clear();
  drive.message = fmt::format("hold the T-pose: calibrating in {:.0f} s", vest.countdown_s);
}

}  // namespace

const char* to_string(DeviceDrive::State state) {
  switch (state) {
    case DeviceDrive::State::Uncalibrated: return "uncalibrated";
    case DeviceDrive::State::Countdown: return "countdown";
    case DeviceDrive::State::Calibrated: return "calibrated";
    case DeviceDrive::State::Failed: return "failed";
  }
  return "uncalibrated";
}

std::span<const SiteRole> vest_site_roles() { return kSiteRoles; }

vest::VestFile default_vest() {
  vest::VestFile v;
  v.name = "default";
  for (const SiteRole& s : kSiteRoles) v.sites.push_back({s.site, s.role, s.site, "", ""});
  v.heading = vest::HeadingMode::North;
  v.glove = vest::GloveBinding{"glove", ""};
  return v;
}

DeviceDrive bind_vest_sites(ecs::World& world, const Skeleton& skeleton, const vest::VestFile& vest,
                            const std::map<int, ecs::Entity>& devices) {
  DeviceDrive drive;
  auto mapping = map_humanoid(skeleton);
  if (!mapping) return drive;
  for (const vest::Site& site : vest.sites) {
    const auto found = find_channel(world, site, devices);
    const auto joint = mapping->joint(site.role);
    if (!found || !joint) {
      drive.missing.push_back(site.name + (found ? " (the character has no " + site.role + ")"
                                                 : " (no device has an orientation channel '" + site.channel + "')"));
      continue;
    }
    auto preset = vest::find_frame_preset(!site.frame.empty() ? site.frame : found->frame.empty() ? "y_up" : found->frame);
    if (!preset) {
      spdlog::warn("vest '{}': site '{}': {}", vest.name, site.name, preset.error().message);
      continue;
    }
    drive.bindings.push_back({found->device, found->channel, *joint, drive.sites.size()});
    drive.sites.push_back({site.name, *joint, *preset});
  }
  if (!drive.bindings.empty()) drive.device = drive.bindings.front().device;
  return drive;
}

// After a device change: every character is (re)bound to the vest's channels; a binding that
// did not change keeps its calibration.
void device_lifecycle(ecs::World& world, const ecs::Tick&) {
  Devices* devices = world.resource<Devices>();
  if (!devices || devices->bound_generation == devices->synced_generation) return;
  devices->bound_generation = devices->synced_generation;
  const vest::VestFile& vest = settings_vest(world);
  const std::string key = devices_key(world, devices->entities);
  world.each<Character>([&](ecs::Entity character, Character& c) {
    if (!c.skeleton) return;
    const DeviceDrive* current = world.get<DeviceDrive>(character);
    if (current && current->channel_names_key == key) return;
    DeviceDrive drive = bind_vest_sites(world, *c.skeleton, vest, devices->entities);
    bind_glove(world, drive, *c.skeleton, vest, devices->entities, devices->manager);
    if (drive.bindings.empty() && drive.fingers.empty()) {
      if (current) world.remove<DeviceDrive>(character);
      return;
    }
    drive.channel_names_key = key;
    world.add(character, std::move(drive));
  });
}

// Calibration on request: a countdown of the vest's countdown_s (scenario time), then the
// T-pose calibration of every driven character with the mean of the readings of each step of
// the countdown's last calibration_window_s (the step at its end included).
void vest_calibrate(ecs::World& world, const ecs::Tick& tick) {
  VestSettings* settings = world.resource<VestSettings>();
  if (!settings) return;
  if (settings->calibrate_at_s >= 0 && tick.time >= settings->calibrate_at_s) {
    settings->calibrate_at_s = -1;
    settings->calibrate_requested = true;
  }
  const bool requested = settings->calibrate_requested;
  settings->calibrate_requested = false;
  const vest::VestFile& vest = settings->vest;
  world.each<DeviceDrive>([&](DeviceDrive& drive) {
    if (requested) start_countdown(world, drive, vest, tick.time);
    if (drive.state != DeviceDrive::State::Countdown) return;
    const bool ended = tick.time + 1e-9 >= drive.countdown_end_s;
    if (ended || tick.time + 1e-9 >= drive.countdown_end_s - calibration_window_s(vest)) {
      drive.held_readings.push_back(site_readings(world, drive));
    }
    if (ended) finish_calibration(drive, vest);
  });
}

void device_drive(ecs::World& world, const ecs::Tick&) {
  world.each<Character, CharacterPose, DeviceDrive>([&](Character& c, CharacterPose& pose, DeviceDrive& drive) {
    if (!c.skeleton || pose.local_rotations.size() != c.skeleton->size()) return;
    const Skeleton& skeleton = *c.skeleton;
    drive_glove(world, drive, skeleton, pose.local_rotations);
    const std::vector<vest::SiteReading> readings = site_readings(world, drive);
    if (std::none_of(readings.begin(), readings.end(), [](const vest::SiteReading& r) { return r.valid; })) return;
    if (drive.rest_model.size() != skeleton.size()) {
      // The performer calibrates in a T-pose: an A-pose character's arms are turned to match.
      drive.rest_model = vest::model_rotations(skeleton, vest::tpose_local_rotations(skeleton));
      drive.shares = vest::chain_shares(skeleton);
    }
    const bool calibrated = drive.state == DeviceDrive::State::Calibrated;
    const vest::Calibration absolute = calibrated ? vest::Calibration{} : identity_calibration(drive.sites.size());
    vest::MappingJob job{&skeleton, drive.rest_model, drive.sites, readings, calibrated ? &drive.calibration : &absolute,
                         drive.shares, pose.local_rotations};
    if (job.Run()) pose.source = "device";
  });
}

}  // namespace dx::runtime

#include "deixis/vest/mapping.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/humanoid.hpp"
#include "deixis/anim/motion.hpp"
#include "deixis/core/quat.hpp"

namespace dx::vest {
namespace {

constexpr glm::quat kIdentity{1, 0, 0, 0};

glm::quat about_y(float radians) { return glm::angleAxis(radians, glm::vec3(0, 1, 0)); }

// c_i: the reading in character axes.
glm::quat character_reading(const SiteBinding& site, const SiteReading& reading) {
  return glm::normalize(to_character(site.frame, reading.sensor));
}

bool is_unit(const glm::quat& q) {
  const float n = glm::dot(q, q);
  return std::isfinite(n) && std::abs(n - 1.0f) < 0.02f;
}

Status check_readings(std::span<const SiteBinding> sites, std::span<const SiteReading> readings, bool all_valid) {
  if (readings.size() != sites.size()) {
    return make_error("vest: {} readings for {} sites", readings.size(), sites.size());
  }
  for (size_t i = 0; i < sites.size(); ++i) {
    if (all_valid && !readings[i].valid) {
      return make_error("vest: site '{}' has no reading (its sensor is silent): not calibrated", sites[i].site);
    }
    if (readings[i].valid && !is_unit(readings[i].sensor)) {
      return make_error("vest: site '{}': the reading is not a unit quaternion", sites[i].site);
    }
  }
  return Status::Ok();
}

// Joints whose subtree holds a sensed site, counted (a joint counts itself when sensed).
std::vector<int> sensed_below(const Skeleton& skeleton, std::span<const SiteBinding> sites) {
  std::vector<int> count(skeleton.size(), 0);
  for (const SiteBinding& s : sites) {
    for (int j = s.joint; j >= 0; j = skeleton.parents[size_t(j)]) ++count[size_t(j)];
  }
  return count;
}

// The world rotation a joint has gained over its rest: G * rest_model^-1.
glm::quat world_delta(std::span<const glm::quat> model, std::span<const glm::quat> rest_model, int joint) {
  if (joint < 0) return kIdentity;
  return model[size_t(joint)] * glm::inverse(rest_model[size_t(joint)]);
}

void set_global(const Skeleton& skeleton, std::span<glm::quat> local, std::vector<glm::quat>& model, int joint,
                const glm::quat& global) {
  const int parent = skeleton.parents[size_t(joint)];
  const glm::quat parent_model = parent < 0 ? kIdentity : model[size_t(parent)];
  local[size_t(joint)] = glm::normalize(glm::inverse(parent_model) * global);
  model[size_t(joint)] = glm::normalize(global);
}

}  // namespace

std::vector<float> chain_shares(const Skeleton& skeleton) {
  std::vector<float> shares(skeleton.size(), chain_share(""));
  auto mapping = map_humanoid(skeleton);
  if (!mapping) return shares;
  for (const auto& [role, joint] : mapping->roles) shares[size_t(joint)] = chain_share(role);
  // Joints above the hips (a BVH's joint_Root, a glTF armature node) are no body part: they
  // keep their pose, so the body turns about the pelvis, not about the floor under it.
  if (const auto hips = mapping->joint("hips")) {
    for (int u = skeleton.parents[size_t(*hips)]; u >= 0; u = skeleton.parents[size_t(u)]) shares[size_t(u)] = 0.0f;
  }
  return shares;
}

float chain_share(std::string_view role) {
  // Nothing anchors a body in the world: without a pelvis sensor the pelvis turns with the
  // lowest torso sensor (a rigid lower trunk, as SlimeVR's skeleton without a hip tracker).
  if (role == "hips") return 1.0f;
  // Without a shoulder sensor the clavicle stays with the chest (SlimeVR's default too): the
  // captures' clavicles move 2.6-2.9 deg rms while the upper arm moves 54-60 deg
  // (docs/vest.md), so any share of the arm's rotation moves it more than it moves.
  if (role == "leftShoulder" || role == "rightShoulder") return 0.0f;
  if (role == "neck") return 0.4f;
  return 0.3f;  // chest, upper chest and the rest
}

std::vector<glm::quat> model_rotations(const Skeleton& skeleton, std::span<const glm::quat> local) {
  std::vector<glm::quat> model(local.size());
  for (size_t j = 0; j < local.size(); ++j) {
    const int parent = skeleton.parents[j];
    model[j] = parent < 0 ? local[j] : model[size_t(parent)] * local[j];
  }
  return model;
}

namespace {

// The first joint a role's bone points at (humanoid_bone_end_roles), if the skeleton maps one.
std::optional<int> bone_end(const HumanoidMapping& mapping, std::string_view role) {
  for (const std::string& end : humanoid_bone_end_roles(role))
    if (auto joint = mapping.joint(end)) return joint;
  return std::nullopt;
}

}  // namespace

std::vector<glm::quat> tpose_local_rotations(const Skeleton& skeleton) {
  Pose pose = Pose::rest(skeleton);
  auto mapping = map_humanoid(skeleton);
  if (!mapping) return pose.local_rotations;
  constexpr float kAlignedCos = 0.99999f;  // within 0.26 deg: already pointing sideways
  for (const char* side : {"left", "right"}) {
    const glm::vec3 sideways(std::string_view(side) == "left" ? 1.0f : -1.0f, 0.0f, 0.0f);
    for (const char* bone : {"UpperArm", "LowerArm"}) {  // a hand's rest (fingers, palm) is anatomy: kept
      const std::string role = std::string(side) + bone;
      const auto joint = mapping->joint(role);
      const auto end = bone_end(*mapping, role);
      if (!joint || !end) continue;
      const std::vector<glm::mat4> model = model_matrices(skeleton, pose);
      const glm::vec3 along = glm::vec3(model[size_t(*end)][3]) - glm::vec3(model[size_t(*joint)][3]);
      if (glm::length(along) < 1e-6f || glm::dot(glm::normalize(along), sideways) > kAlignedCos) continue;
      // Turn the bone in model space, then express the turn in its parent's frame.
      const glm::quat turn = rotation_between(glm::normalize(along), sideways);
      const int parent = skeleton.parents[size_t(*joint)];
      const glm::quat parent_model = parent < 0 ? glm::quat(1, 0, 0, 0) : glm::quat_cast(glm::mat3(model[size_t(parent)]));
      glm::quat& local = pose.local_rotations[size_t(*joint)];
      local = glm::normalize(glm::inverse(parent_model) * turn * parent_model * local);
    }
  }
  return pose.local_rotations;
}

glm::quat yaw_of(const glm::quat& q) {
  glm::vec3 forward = q * glm::vec3(0, 0, 1);
  if (forward.x * forward.x + forward.z * forward.z < 1e-6f) {
    const glm::vec3 left = q * glm::vec3(1, 0, 0);  // looking straight up or down: use the left axis
    return about_y(std::atan2(-left.z, left.x));
  }
  return about_y(std::atan2(forward.x, forward.z));
}

Result<std::vector<SiteBinding>> bind_vest(const VestFile& vest, const Skeleton& skeleton,
                                          std::span<const std::string> channel_frames) {
  auto mapping = map_humanoid(skeleton);
  if (!mapping) return mapping.error();
  std::vector<SiteBinding> bindings;
  for (size_t i = 0; i < vest.sites.size(); ++i) {
    const Site& site = vest.sites[i];
    const auto joint = mapping->joint(site.role);
    if (!joint) return make_error("vest '{}': site '{}': the character has no joint for role '{}'", vest.name, site.name, site.role);
    const std::string frame = !site.frame.empty() ? site.frame : i < channel_frames.size() ? channel_frames[i] : "y_up";
    auto preset = find_frame_preset(frame.empty() ? "y_up" : frame);
    if (!preset) return make_error("vest '{}': site '{}': {}", vest.name, site.name, preset.error().message);
    bindings.push_back({site.name, *joint, *preset});
  }
  return bindings;
}

Status CalibrationJob::Validate() const {
  if (output == nullptr) return make_error("vest calibration: no output");
  if (Status s = check_readings(sites, readings, true); !s) return s;
  if (mode != HeadingMode::North && (heading_site < 0 || size_t(heading_site) >= sites.size())) {
    return make_error("vest calibration: heading mode '{}' needs a heading site", to_string(mode));
  }
  return Status::Ok();
}

std::vector<SiteReading> mean_readings(std::span<const std::vector<SiteReading>> samples) {
  size_t sites = 0;
  for (const std::vector<SiteReading>& sample : samples) sites = std::max(sites, sample.size());
  std::vector<SiteReading> mean(sites);
  std::vector<glm::quat> held;
  for (size_t i = 0; i < sites; ++i) {
    held.clear();
    for (const std::vector<SiteReading>& sample : samples) {
      if (i < sample.size() && sample[i].valid) held.push_back(sample[i].sensor);
    }
    if (held.empty()) continue;
    const std::vector<float> weights(held.size(), 1.0f);
    mean[i] = {blend_rotations(held, weights), true};
  }
  return mean;
}

Status CalibrationJob::Run() const {
  if (Status s = Validate(); !s) return s;
  Calibration result;
  result.mode = mode;
  result.heading_site = mode == HeadingMode::North ? -1 : heading_site;
  for (size_t i = 0; i < sites.size(); ++i) result.reference.push_back(character_reading(sites[i], readings[i]));
  // The heading sensor's own forward, on the floor, is the performer's facing.
  if (mode != HeadingMode::North) result.heading = yaw_of(result.reference[size_t(heading_site)]);
  result.calibrated = true;
  *output = std::move(result);
  return Status::Ok();
}

Status MountingCalibrationJob::Validate() const {
  if (calibration == nullptr || !calibration->calibrated) return make_error("vest mounting calibration: calibrate in the T-pose first");
  if (expected.size() != sites.size()) return make_error("vest mounting calibration: {} pose rotations for {} sites", expected.size(), sites.size());
  return check_readings(sites, readings, false);
}

// Each site's observed delta is H * E * H^-1: its rotation axis is E's turned by H. The yaw
// that best turns the expected axes into the observed ones, weighted by how much each site
// rotated about a horizontal axis.
Status MountingCalibrationJob::Run() const {
  if (Status s = Validate(); !s) return s;
  float sine = 0, cosine = 0, weight = 0;
  for (size_t i = 0; i < sites.size(); ++i) {
    if (!readings[i].valid) continue;
    const glm::quat observed = canonical(character_reading(sites[i], readings[i]) * glm::inverse(calibration->reference[i]));
    const glm::quat wanted = canonical(expected[i]);
    const glm::vec2 a(wanted.x, wanted.z), b(observed.x, observed.z);  // horizontal parts of the axes (times sin)
    const float w = glm::length(a) * glm::length(b);
    if (w < 1e-4f) continue;
    sine += a.y * b.x - a.x * b.y;   // (a x b) about +Y for vectors (x, z) on the floor
    cosine += glm::dot(a, b);
    weight += w;
  }
  if (weight < 0.05f) {
    return make_error("vest mounting calibration: the pose rotates no site about a horizontal axis, so it says nothing "
                      "about the heading (from a T-pose use arms_down)");
  }
  calibration->heading = about_y(std::atan2(sine, cosine));
  calibration->mounting = true;
  return Status::Ok();
}

Result<std::vector<glm::quat>> second_pose_rotations(std::string_view pose, std::span<const SiteBinding> sites,
                                                     const Skeleton& skeleton) {
  if (pose != "arms_down") return make_error("unknown calibration pose '{}' (known: arms_down)", pose);
  auto mapping = map_humanoid(skeleton);
  if (!mapping) return mapping.error();
  std::vector<glm::quat> rotations(sites.size(), kIdentity);
  const std::vector<glm::mat4> rest_model = model_matrices(skeleton, Pose::rest(skeleton));
  for (const char* side : {"left", "right"}) {
    const std::string upper = std::string(side) + "UpperArm", hand = std::string(side) + "Hand";
    const auto shoulder = mapping->joint(upper);
    const auto wrist = mapping->joint(hand);
    if (!shoulder || !wrist) continue;
    const glm::vec3 arm = glm::normalize(position_of(rest_model[size_t(*wrist)]) - position_of(rest_model[size_t(*shoulder)]));
    const glm::quat down = rotation_between(arm, glm::vec3(0, -1, 0));
    for (size_t i = 0; i < sites.size(); ++i) {
      int j = sites[i].joint;  // a site on this arm: the upper arm or below it
      bool on_arm = false;
      for (; j >= 0 && !on_arm; j = skeleton.parents[size_t(j)]) on_arm = j == *shoulder;
      if (on_arm) rotations[i] = down;
    }
  }
  return rotations;
}

Status MappingJob::Validate() const {
  if (skeleton == nullptr || calibration == nullptr) return make_error("vest mapping: no skeleton or calibration");
  if (!calibration->calibrated) return make_error("vest mapping: not calibrated");
  if (rest_model.size() != skeleton->size() || local_rotations.size() != skeleton->size()) {
    return make_error("vest mapping: pose has {} joints, skeleton {}", local_rotations.size(), skeleton->size());
  }
  if (calibration->reference.size() != sites.size()) return make_error("vest mapping: calibration is for another vest");
  for (const SiteBinding& s : sites) {
    if (s.joint < 0 || size_t(s.joint) >= skeleton->size()) return make_error("vest mapping: site '{}' has no joint", s.site);
  }
  return check_readings(sites, readings, false);
}

Status MappingJob::Run() const {
  if (Status s = Validate(); !s) return s;
  const Skeleton& skel = *skeleton;
  std::vector<size_t> order(sites.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return sites[a].joint < sites[b].joint; });
  const std::vector<int> sensed = sensed_below(skel, sites);
  std::vector<glm::quat> model = model_rotations(skel, local_rotations);
  glm::quat heading = calibration->heading;
  glm::quat turned = heading;  // heading at calibration, plus the heading site's yaw since (Free)
  if (calibration->mode == HeadingMode::Free && readings[size_t(calibration->heading_site)].valid) {
    const size_t h = size_t(calibration->heading_site);
    turned = yaw_of(character_reading(sites[h], readings[h]) * glm::inverse(calibration->reference[h]) * heading) ;
  }
  for (size_t i : order) {
    if (!readings[i].valid) continue;
    const glm::quat delta = character_reading(sites[i], readings[i]) * glm::inverse(calibration->reference[i]);
    const int joint = sites[i].joint;
    const glm::quat global = glm::inverse(turned) * delta * heading * rest_model[size_t(joint)];
    // The unsensed joints above this site that lead to no other site, top first.
    std::vector<int> chain;
    for (int u = skel.parents[size_t(joint)]; u >= 0 && sensed[size_t(u)] == sensed[size_t(joint)]; u = skel.parents[size_t(u)]) {
      chain.insert(chain.begin(), u);
    }
    const int base = chain.empty() ? skel.parents[size_t(joint)] : skel.parents[size_t(chain.front())];
    const glm::quat base_delta = world_delta(model, rest_model, base);
    const glm::quat rest_relative = glm::inverse(base_delta) * global * glm::inverse(rest_model[size_t(joint)]);
    float share = 0;
    for (int u : chain) {
      share = std::min(1.0f, share + (size_t(u) < chain_shares.size() ? chain_shares[size_t(u)] : 0.3f));
      set_global(skel, local_rotations, model, u, base_delta * glm::slerp(kIdentity, rest_relative, share) * rest_model[size_t(u)]);
    }
    set_global(skel, local_rotations, model, joint, global);
    model = model_rotations(skel, local_rotations);  // the subtree follows
  }
  return Status::Ok();
}

}  // namespace dx::vest

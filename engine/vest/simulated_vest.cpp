#include "deixis/vest/simulated_vest.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "deixis/anim/humanoid.hpp"
#include "deixis/asset/load_model.hpp"
#include "deixis/core/quat.hpp"

namespace dx::vest {
namespace {

constexpr glm::quat kIdentity{1, 0, 0, 0};
constexpr double kPi = 3.14159265358979323846;

// splitmix64 of a key: every random draw is a pure function of (seed, stream, index).
uint64_t mix(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double unit_draw(uint64_t seed, uint64_t stream, uint64_t index) {
  const uint64_t h = mix(mix(mix(seed) ^ (stream * 0xD1B54A32D192ED03ull)) ^ index);
  return (double(h >> 11) + 0.5) * 0x1.0p-53;  // in (0, 1)
}
double normal_draw(uint64_t seed, uint64_t stream, uint64_t index) {  // Box-Muller
  const double u1 = unit_draw(seed, stream, 2 * index), u2 = unit_draw(seed, stream, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}
glm::vec3 random_axis(uint64_t seed, uint64_t stream) {
  const double z = 2.0 * unit_draw(seed, stream, 0) - 1.0, a = 2.0 * kPi * unit_draw(seed, stream, 1);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return glm::vec3(float(r * std::cos(a)), float(r * std::sin(a)), float(z));
}

// Streams of random draws, one family per purpose and site.
enum Stream : uint64_t { kMountAxis = 1, kDriftAxis = 2, kNoise = 3 };
uint64_t stream_of(Stream purpose, size_t site) { return purpose * 1000 + site; }

glm::quat from_rotation_vector(const glm::dvec3& v) {
  const double angle = glm::length(v);
  if (angle < 1e-12) return kIdentity;
  return glm::angleAxis(float(angle), glm::vec3(v / angle));
}

std::vector<int> right_finger_joints(const Skeleton& skeleton) {
  auto mapping = map_humanoid(skeleton);
  if (!mapping) return {};
  static constexpr std::string_view kFingers[] = {"Thumb", "Index", "Middle", "Ring", "Little"};
  std::vector<int> joints;
  bool any = false;
  for (size_t f = 0; f < 5; ++f) {
    const std::string_view segments[3] = {f == 0 ? "Metacarpal" : "Proximal", f == 0 ? "Proximal" : "Intermediate",
                                          "Distal"};
    for (std::string_view segment : segments) {
      const auto joint = mapping->joint("right" + std::string(kFingers[f]) + std::string(segment));
      joints.push_back(joint ? *joint : -1);
      any = any || joint.has_value();
    }
  }
  return any ? joints : std::vector<int>{};
}

// The local pose of a named extra pose: "arms_down" turns each upper arm (and so the arm below
// it) by second_pose_rotations()'s world rotation for that arm.
Result<std::vector<glm::quat>> extra_pose_local(std::string_view pose, const Skeleton& skeleton,
                                                std::span<const glm::quat> rest_model) {
  auto mapping = map_humanoid(skeleton);
  if (!mapping) return mapping.error();
  std::vector<SiteBinding> arms;
  for (const char* role : {"leftUpperArm", "rightUpperArm"}) {
    if (auto joint = mapping->joint(role)) arms.push_back({role, *joint, {}});
  }
  auto rotations = second_pose_rotations(pose, arms, skeleton);
  if (!rotations) return rotations.error();
  std::vector<glm::quat> local = Pose::rest(skeleton).local_rotations;
  for (size_t a = 0; a < arms.size(); ++a) {
    const int joint = arms[a].joint, parent = skeleton.parents[size_t(joint)];
    const glm::quat parent_model = parent < 0 ? kIdentity : rest_model[size_t(parent)];
    local[size_t(joint)] = glm::normalize(glm::inverse(parent_model) * (*rotations)[a] * rest_model[size_t(joint)]);
  }
  return local;
}

Result<double> parse_double(std::string_view key, std::string_view value, double min, double max) {
  double number = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), number);
  if (ec != std::errc() || end != value.data() + value.size() || !std::isfinite(number) || number < min || number > max) {
    return make_error("{}={}: expected a number in {}..{}", key, value, min, max);
  }
  return number;
}

}  // namespace

VestFile default_sim_vest() {
  VestFile vest;
  vest.name = "paper";
  for (const char* name : {"spine", "head", "right_upper_arm", "right_forearm", "right_hand"}) {
    vest.sites.push_back({name, site_role(name), name, "", "y_up"});
  }
  vest.heading = HeadingMode::Sensor;
  vest.heading_site = "spine";
  vest.glove = GloveBinding{"glove", ""};
  return vest;
}

Result<SimulatedVest> SimulatedVest::create(Skeleton skeleton, Motion motion, const VestFile& vest,
                                            const SimulatedVestOptions& options) {
  if (Status s = skeleton.validate(); !s) return make_error("motion '{}': {}", motion.name, s.message());
  if (motion.frame_count() == 0) return make_error("motion '{}' has no frames", motion.name);
  if (Status s = motion.validate(skeleton); !s) return make_error("motion '{}': {}", motion.name, s.message());
  SimulatedVest sim;
  auto sites = bind_vest(vest, skeleton, {});
  if (!sites) return make_error("motion '{}': {}", motion.name, sites.error().message);
  sim.sites_ = std::move(*sites);
  sim.rest_model_ = model_rotations(skeleton, Pose::rest(skeleton).local_rotations);
  for (const std::string& pose : options.extra_poses) {
    auto local = extra_pose_local(pose, skeleton, sim.rest_model_);
    if (!local) return make_error("poses: {}", local.error().message);
    sim.extra_pose_locals_.push_back(std::move(*local));
  }
  for (size_t i = 0; i < sim.sites_.size(); ++i) {
    sim.mounting_.push_back(glm::angleAxis(float(glm::radians(options.mount_deg)), random_axis(options.seed, stream_of(kMountAxis, i))));
    sim.drift_axis_.push_back(random_axis(options.seed, stream_of(kDriftAxis, i)));
  }
  sim.finger_joints_ = right_finger_joints(skeleton);
  sim.skeleton_ = std::move(skeleton);
  sim.motion_ = std::move(motion);
  sim.vest_ = vest;
  sim.options_ = options;
  return sim;
}

Result<SimulatedVest> SimulatedVest::load(const std::string& motion_path, const VestFile& vest,
                                          const SimulatedVestOptions& options) {
  auto model = load_model(motion_path);
  if (!model) return model.error();
  if (model->animations.empty()) return make_error("{}: no animation to play", motion_path);
  Motion motion = std::move(model->animations.front());
  if (motion.name.empty()) motion.name = motion_path;
  return create(std::move(model->skeleton), std::move(motion), vest, options);
}

double SimulatedVest::motion_start_s() const { return poses_end_s() + options_.settle_s; }
double SimulatedVest::poses_end_s() const { return options_.tpose_s + options_.pose_s * double(extra_pose_locals_.size()); }
double SimulatedVest::duration_s() const { return motion_start_s() + motion_.duration(); }
uint64_t SimulatedVest::frame_count() const { return uint64_t(std::floor(duration_s() * options_.rate_hz + 1e-9)) + 1; }

std::vector<glm::quat> SimulatedVest::local_pose(double t, glm::vec3* root_translation) const {
  const Pose rest = Pose::rest(skeleton_);
  if (root_translation != nullptr) *root_translation = motion_.root_translations.front();
  if (t < options_.tpose_s) return rest.local_rotations;
  if (t < poses_end_s()) return extra_pose_locals_[size_t((t - options_.tpose_s) / options_.pose_s)];
  double m = std::max(0.0, t - motion_start_s());  // settling: the motion's first frame
  const double length = motion_.duration();
  if (options_.loop && length > 0) m = std::fmod(m, length);
  const Pose pose = dx::sample(motion_, std::min(m, length));
  if (root_translation != nullptr) *root_translation = pose.root_translation;
  return pose.local_rotations;
}

SimulatedFrame SimulatedVest::sample(double t, uint64_t index) const {
  SimulatedFrame out;
  out.time_s = t;
  out.phase = t < options_.tpose_s ? SimPhase::TPose : t < poses_end_s() ? SimPhase::ExtraPose : SimPhase::Motion;
  if (out.phase == SimPhase::ExtraPose) out.pose_index = int((t - options_.tpose_s) / options_.pose_s);
  const std::vector<glm::quat> truth = model_rotations(skeleton_, local_pose(t));
  const double seen_at = std::max(0.0, t - options_.latency_ms * 1e-3);
  const std::vector<glm::quat> seen = options_.latency_ms > 0 ? model_rotations(skeleton_, local_pose(seen_at)) : truth;
  const glm::quat heading = glm::angleAxis(float(glm::radians(options_.heading_deg)), glm::vec3(0, 1, 0));
  const double noise_sigma = glm::radians(options_.noise_deg) / std::sqrt(3.0);
  for (size_t i = 0; i < sites_.size(); ++i) {
    const size_t joint = size_t(sites_[i].joint);
    out.truth_model.push_back(truth[joint]);
    const glm::quat drift = glm::angleAxis(float(glm::radians(options_.bias_deg_per_s * t)), drift_axis_[i]);
    glm::quat noise = kIdentity;
    if (noise_sigma > 0) {
      const uint64_t s = stream_of(kNoise, i);
      noise = from_rotation_vector(noise_sigma * glm::dvec3(normal_draw(options_.seed, s, 3 * index),
                                                           normal_draw(options_.seed, s, 3 * index + 1),
                                                           normal_draw(options_.seed, s, 3 * index + 2)));
    }
    const glm::quat character = glm::normalize(noise * drift * heading * seen[joint] * mounting_[i]);
    out.readings.push_back(canonical(from_character(sites_[i].frame, character)));
  }
  return out;
}

std::vector<float> SimulatedVest::glove(double t) const {
  std::vector<float> values;
  if (finger_joints_.empty()) return values;
  const std::vector<glm::quat> local = local_pose(t);
  for (int joint : finger_joints_) {
    if (joint < 0) {
      values.push_back(0.0f);
      continue;
    }
    const glm::quat bend = glm::inverse(skeleton_.rest_local[size_t(joint)].rotation) * local[size_t(joint)];
    const float degrees = rotation_distance_deg(kIdentity, bend);
    values.push_back(std::clamp(degrees / 90.0f, 0.0f, 1.0f));  // 90 degrees: a fully bent joint
  }
  return values;
}

Status parse_sim_option(std::string_view key, std::string_view value, SimulatedVestOptions& o) {
  struct NumberKey {
    std::string_view name;
    double min, max;
    double SimulatedVestOptions::*field;
  };
  static const NumberKey kNumbers[] = {
      {"noise_deg", 0, 45, &SimulatedVestOptions::noise_deg},
      {"bias_deg_per_s", 0, 10, &SimulatedVestOptions::bias_deg_per_s},
      {"mount_deg", 0, 180, &SimulatedVestOptions::mount_deg},
      {"heading_deg", -360, 360, &SimulatedVestOptions::heading_deg},
      {"latency_ms", 0, 1000, &SimulatedVestOptions::latency_ms},
      {"rate", 1, 1000, &SimulatedVestOptions::rate_hz},
      {"tpose_s", 0.1, 60, &SimulatedVestOptions::tpose_s},
      {"settle_s", 0, 60, &SimulatedVestOptions::settle_s},
  };
  for (const NumberKey& k : kNumbers) {
    if (key != k.name) continue;
    auto number = parse_double(key, value, k.min, k.max);
    if (!number) return number.error();
    o.*k.field = *number;
    return Status::Ok();
  }
  if (key == "seed") {
    auto number = parse_double(key, value, 0, 4294967295.0);
    if (!number || *number != std::floor(*number)) return make_error("seed={}: expected an integer >= 0", value);
    o.seed = uint64_t(*number);
    return Status::Ok();
  }
  if (key == "loop") {
    if (value != "0" && value != "1") return make_error("loop={}: expected 0 or 1", value);
    o.loop = value == "1";
    return Status::Ok();
  }
  if (key == "poses") {
    // "tpose,arms_down": the T-pose always comes first; the rest are extra poses in order.
    o.extra_poses.clear();
    size_t pos = 0;
    while (pos <= value.size()) {
      const size_t end = std::min(value.find(',', pos), value.size());
      const std::string_view name = value.substr(pos, end - pos);
      if (name == "arms_down") {
        o.extra_poses.emplace_back(name);
      } else if (name != "tpose" || pos != 0) {
        return make_error("poses={}: '{}' is not a pose (tpose first, then arms_down)", value, name);
      }
      pos = end + 1;
    }
    return Status::Ok();
  }
  return make_error("unknown simulated vest key '{}' (known: noise_deg, bias_deg_per_s, mount_deg, heading_deg, "
                    "latency_ms, rate, seed, tpose_s, settle_s, poses, loop)", key);
}

Result<SimulatedVestOptions> parse_sim_options(std::string_view text) {
  SimulatedVestOptions options;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t start = text.find_first_not_of(" \t", pos);
    if (start == std::string_view::npos) break;
    const size_t end = std::min(text.find_first_of(" \t", start), text.size());
    const std::string_view item = text.substr(start, end - start);
    pos = end;
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos) return make_error("'{}' is not key=value", item);
    if (Status s = parse_sim_option(item.substr(0, eq), item.substr(eq + 1), options); !s) return s.error();
  }
  return options;
}

std::vector<SiteReading> averaged_readings(const SimulatedVest& sim, double from_s, double to_s) {
  const double rate = sim.options().rate_hz;
  const uint64_t first = uint64_t(std::ceil(from_s * rate)), last = uint64_t(std::ceil(to_s * rate));
  std::vector<std::vector<SiteReading>> samples;
  for (uint64_t k = first; k < std::max(last, first + 1); ++k) {
    const SimulatedFrame f = sim.frame(k);
    std::vector<SiteReading>& sample = samples.emplace_back();
    for (const glm::quat& q : f.readings) sample.push_back({q, true});
  }
  return mean_readings(samples);
}

}  // namespace dx::vest

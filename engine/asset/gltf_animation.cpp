#include "deixis/asset/gltf_animation.hpp"

#include <algorithm>
#include <cmath>

namespace dx::gltf_detail {
namespace {

enum class Interpolation { kLinear, kStep, kCubic };

// One sampler read from the file: key times and values (3 or 4 floats per value; CUBICSPLINE
// stores in-tangent, value, out-tangent per key).
struct Track {
  std::vector<float> times;
  std::vector<float> values;
  int components = 0;
  Interpolation interpolation = Interpolation::kLinear;
  bool is_rotation = false;

  const float* value(size_t key, int slot = 1) const {
    const size_t stride = interpolation == Interpolation::kCubic ? 3 : 1;
    const size_t offset = interpolation == Interpolation::kCubic ? size_t(slot) : 0;
    return values.data() + (key * stride + offset) * components;
  }
};

glm::vec4 load(const float* p, int components) {
  return components == 4 ? glm::vec4(p[0], p[1], p[2], p[3]) : glm::vec4(p[0], p[1], p[2], 0.0f);
}

glm::quat to_quat(const glm::vec4& v) {  // glTF stores x, y, z, w
  glm::quat q(v.w, v.x, v.y, v.z);
  const float length = glm::length(q);
  return length > 1e-12f ? q / length : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
}

// Value of `track` at time t (clamped to the key range).
glm::vec4 evaluate(const Track& track, double t) {
  const auto& times = track.times;
  const int n = track.components;
  if (t <= times.front()) return load(track.value(0), n);
  if (t >= times.back()) return load(track.value(times.size() - 1), n);
  // First key strictly after t; the key before it is at or before t.
  // Clamped: t is below times.back() as a double but may round up to it as a float.
  const size_t found = std::upper_bound(times.begin(), times.end(), float(t)) - times.begin();
  const size_t next = std::clamp<size_t>(found, 1, times.size() - 1);
  const size_t key = next - 1;
  const glm::vec4 a = load(track.value(key), n);
  if (track.interpolation == Interpolation::kStep) return a;
  const glm::vec4 b = load(track.value(next), n);
  const double dt = double(times[next]) - double(times[key]);
  const float s = dt > 0.0 ? std::clamp(float((t - times[key]) / dt), 0.0f, 1.0f) : 0.0f;
  if (track.interpolation == Interpolation::kLinear) {
    if (!track.is_rotation) return glm::mix(a, b, s);
    glm::quat qa = to_quat(a), qb = to_quat(b);
    if (glm::dot(qa, qb) < 0.0f) qb = -qb;
    const glm::quat q = glm::normalize(glm::slerp(qa, qb, s));
    return {q.x, q.y, q.z, q.w};
  }
  // CUBICSPLINE (glTF 2.0 spec, appendix C): Hermite with tangents scaled by the key interval.
  const glm::vec4 out_tangent = load(track.value(key, 2), n) * float(dt);
  const glm::vec4 in_tangent = load(track.value(next, 0), n) * float(dt);
  const float s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * a + (s3 - 2 * s2 + s) * out_tangent + (-2 * s3 + 3 * s2) * b +
         (s3 - s2) * in_tangent;
}

Result<Track> read_track(const tinygltf::Model& gltf, const tinygltf::AnimationSampler& sampler,
                         bool rotation, const std::string& what, const AccessorLimits& limits) {
  Track track;
  track.is_rotation = rotation;
  track.components = rotation ? 4 : 3;
  if (sampler.interpolation == "STEP") track.interpolation = Interpolation::kStep;
  else if (sampler.interpolation == "CUBICSPLINE") track.interpolation = Interpolation::kCubic;
  else if (sampler.interpolation.empty() || sampler.interpolation == "LINEAR") track.interpolation = Interpolation::kLinear;
  else return make_error("{}: unknown interpolation '{}'", what, sampler.interpolation);

  auto times = read_floats(gltf, sampler.input, 1, what + " input", limits);
  if (!times) return times.error();
  track.times = std::move(*times);
  if (track.times.empty()) return make_error("{}: no keyframes", what);
  for (size_t k = 0; k < track.times.size(); ++k) {
    if (!std::isfinite(track.times[k]))
      return make_error("{}: key time {} is not a finite number", what, k);
    if (k > 0 && track.times[k] < track.times[k - 1])
      return make_error("{}: key times decrease at key {} ({} after {})", what, k, track.times[k],
                        track.times[k - 1]);
  }
  auto values = read_floats(gltf, sampler.output, track.components, what + " output", limits);
  if (!values) return values.error();
  track.values = std::move(*values);
  const size_t per_key = track.interpolation == Interpolation::kCubic ? 3 : 1;
  const size_t expected = track.times.size() * per_key * track.components;
  if (track.values.size() != expected)
    return make_error("{}: {} output values for {} keys, expected {}", what,
                      track.values.size() / track.components, track.times.size(), expected / track.components);
  for (float v : track.values)
    if (!std::isfinite(v)) return make_error("{}: output holds a value that is not finite", what);
  return track;
}

}  // namespace

Result<Motion> AnimationImport::run(int animation_index) {
  const auto& animation = gltf->animations[animation_index];
  const std::string name =
      animation.name.empty() ? fmt::format("animation{}", animation_index) : animation.name;
  const std::string what = fmt::format("animation {} '{}'", animation_index, name);
  const size_t joints = skeleton->size();

  // Rotation tracks per joint, one translation track for the first root joint (joint 0).
  std::vector<Track> tracks;
  std::vector<int> track_joint;  // joint of each track; -1 for the root translation
  for (size_t c = 0; c < animation.channels.size(); ++c) {
    const auto& channel = animation.channels[c];
    const std::string where = fmt::format("{} channel {}", what, c);
    if (channel.target_node < 0) { ++ignored_channels; continue; }
    if (channel.target_node >= static_cast<int>(node_to_joint.size()))
      return make_error("{}: target node {} does not exist", where, channel.target_node);
    if (channel.sampler < 0 || channel.sampler >= static_cast<int>(animation.samplers.size()))
      return make_error("{}: sampler {} does not exist", where, channel.sampler);
    const int joint = node_to_joint[channel.target_node];
    const bool rotation = channel.target_path == "rotation";
    const bool root_translation = channel.target_path == "translation" && joint == 0;
    if (!rotation && !root_translation) { ++ignored_channels; continue; }
    auto track = read_track(*gltf, animation.samplers[channel.sampler], rotation, where, limits);
    if (!track) return track.error();
    tracks.push_back(std::move(*track));
    track_joint.push_back(rotation ? joint : -1);
  }

  double duration = 0.0;
  for (const auto& track : tracks) duration = std::max(duration, double(track.times.back()));
  if (duration > options.max_animation_duration_s)
    return make_error("{}: lasts {} s, more than the limit of {} s", what, duration,
                      options.max_animation_duration_s);
  const double rate = options.frame_rate;
  const uint64_t frames = static_cast<uint64_t>(std::llround(duration * rate)) + 1;
  const uint64_t bytes = frames * (joints * sizeof(glm::quat) + sizeof(glm::vec3));
  const uint64_t budget = std::max<uint64_t>(64ull << 20, options.max_animation_bytes_per_file_byte * file_bytes);
  if (bytes > budget)
    return make_error("{}: {} frames of {} joints need {} bytes, more than the limit of {} bytes", what,
                      frames, joints, bytes, budget);

  Motion motion;
  motion.name = name;
  motion.frame_rate = static_cast<float>(rate);
  motion.resize(frames, joints);
  for (uint64_t f = 0; f < frames; ++f) {
    auto rotations = motion.frame_rotations(f);
    for (size_t j = 0; j < joints; ++j) rotations[j] = skeleton->rest_local[j].rotation;
    motion.root_translations[f] = joints > 0 ? skeleton->rest_local[0].translation : glm::vec3(0.0f);
  }
  for (size_t t = 0; t < tracks.size(); ++t) {
    for (uint64_t f = 0; f < frames; ++f) {
      const double time = std::min(double(f) / rate, duration);
      const glm::vec4 v = evaluate(tracks[t], time);
      if (track_joint[t] < 0) motion.root_translations[f] = glm::vec3(v);
      else motion.frame_rotations(f)[track_joint[t]] = to_quat(v);
    }
  }
  return motion;
}

}  // namespace dx::gltf_detail

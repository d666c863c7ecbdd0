#include "deixis/anim/motion_join.hpp"

#include <algorithm>
#include <cmath>

namespace dx {

namespace {

double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

Status validate_join(const Skeleton& skeleton, std::span<const Motion> clips, const MotionJoinOptions& options) {
  if (clips.empty()) return make_error("join: no motions to join");
  if (!(options.rest_s >= 0.0) || !std::isfinite(options.rest_s))
    return make_error("join: rest {} s is not a duration (>= 0)", options.rest_s);
  if (!(options.transition_s >= 0.0) || !std::isfinite(options.transition_s))
    return make_error("join: transition {} s is not a duration (>= 0)", options.transition_s);
  if (!(options.frame_rate >= 0.0f) || !std::isfinite(options.frame_rate))
    return make_error("join: frame rate {} is not positive", options.frame_rate);
  for (const Motion& clip : clips)
    if (Status status = clip.validate(skeleton); !status) return status;
  return {};
}

// Appends poses to the stream, one frame each.
class StreamWriter {
 public:
  StreamWriter(size_t joints, float frame_rate) {
    motion_.name = "joined";
    motion_.frame_rate = frame_rate;
    motion_.joint_count = joints;
  }
  void append(const Pose& pose) {
    motion_.root_translations.push_back(pose.root_translation);
    motion_.rotations.insert(motion_.rotations.end(), pose.local_rotations.begin(), pose.local_rotations.end());
  }
  void hold(const Pose& pose, int frames) {
    for (int k = 0; k < frames; ++k) append(pose);
  }
  // `frames` poses strictly between `from` and `to` (both ends are held frames already).
  void transition(const Pose& from, const Pose& to, int frames) {
    for (int k = 1; k <= frames; ++k) append(eased_blend(from, to, double(k) / double(frames + 1)));
  }
  double time_of_next_frame() const { return double(motion_.frame_count()) / motion_.frame_rate; }
  Motion take() { return std::move(motion_); }

 private:
  Motion motion_;
};

// The clip at the stream's rate, its root moved by `offset`.
std::vector<Pose> resampled_clip(const Motion& clip, float frame_rate, glm::vec3 offset) {
  const int frames = int(std::floor(clip.duration() * frame_rate + 1e-6)) + 1;
  std::vector<Pose> poses;
  poses.reserve(size_t(frames));
  for (int k = 0; k < frames; ++k) {
    Pose pose = clip.frame_rate == frame_rate ? clip.frame(size_t(k)) : sample(clip, k / double(frame_rate));
    pose.root_translation += offset;
    poses.push_back(std::move(pose));
  }
  return poses;
}

}  // namespace

Pose eased_blend(const Pose& from, const Pose& to, double u) {
  const float w = float(min_jerk(u));
  Pose pose;
  pose.root_translation = glm::mix(from.root_translation, to.root_translation, w);
  pose.local_rotations.resize(from.local_rotations.size());
  for (size_t j = 0; j < from.local_rotations.size(); ++j) {
    const glm::quat a = from.local_rotations[j];
    const glm::quat b = glm::dot(a, to.local_rotations[j]) < 0.0f ? -to.local_rotations[j] : to.local_rotations[j];
    pose.local_rotations[j] = glm::normalize(glm::slerp(a, b, w));
  }
  return pose;
}

Result<JoinedMotion> join_motions(const Skeleton& skeleton, std::span<const Motion> clips,
                                  const MotionJoinOptions& options) {
  if (Status status = validate_join(skeleton, clips, options); !status) return status.error();
  const float rate = options.frame_rate > 0.0f ? options.frame_rate : clips.front().frame_rate;
  const int rest_frames = int(std::lround(options.rest_s * rate));
  const int transition_frames = int(std::lround(options.transition_s * rate));
  StreamWriter stream(skeleton.size(), rate);
  JoinedMotion joined;
  Pose previous_last;
  for (size_t c = 0; c < clips.size(); ++c) {
    glm::vec3 offset(0.0f);
    if (c > 0 && options.continue_root) {
      offset = previous_last.root_translation - clips[c].root_translations.front();
      offset.y = 0.0f;
    }
    const std::vector<Pose> poses = resampled_clip(clips[c], rate, offset);
    if (c > 0) stream.transition(previous_last, poses.front(), transition_frames);
    stream.hold(poses.front(), rest_frames);
    const double start = stream.time_of_next_frame();
    for (const Pose& pose : poses) stream.append(pose);
    joined.clips.push_back({clips[c].name, start, start + double(poses.size() - 1) / rate});
    stream.hold(poses.back(), rest_frames);
    previous_last = poses.back();
  }
  joined.motion = stream.take();
  return joined;
}

}  // namespace dx

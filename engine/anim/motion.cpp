#include "deixis/anim/motion.hpp"

#include <algorithm>
#include <cmath>

namespace dx {

Pose Pose::rest(const Skeleton& skeleton) {
  Pose pose;
  pose.local_rotations.resize(skeleton.size());
  for (size_t i = 0; i < skeleton.size(); ++i) pose.local_rotations[i] = skeleton.rest_local[i].rotation;
  for (size_t i = 0; i < skeleton.size(); ++i)
    if (skeleton.parents[i] == Skeleton::kNoParent) {
      pose.root_translation = skeleton.rest_local[i].translation;
      break;
    }
  return pose;
}

Pose Motion::frame(size_t index) const {
  Pose pose;
  pose.root_translation = root_translations[index];
  const auto r = frame_rotations(index);
  pose.local_rotations.assign(r.begin(), r.end());
  return pose;
}

void Motion::set_frame(size_t index, const Pose& pose) {
  root_translations[index] = pose.root_translation;
  std::copy(pose.local_rotations.begin(), pose.local_rotations.end(), frame_rotations(index).begin());
}

void Motion::resize(size_t frames, size_t joints) {
  joint_count = joints;
  root_translations.resize(frames, glm::vec3(0.0f));
  rotations.resize(frames * joints, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
}

Status Motion::validate(const Skeleton& skeleton) const {
  if (joint_count != skeleton.size())
    return make_error("motion '{}': {} joints, skeleton has {}", name, joint_count, skeleton.size());
  if (rotations.size() != frame_count() * joint_count)
    return make_error("motion '{}': {} rotations for {} frames of {} joints", name, rotations.size(),
                      frame_count(), joint_count);
  if (!(frame_rate > 0.0f) || !std::isfinite(frame_rate))
    return make_error("motion '{}': frame rate {} is not positive", name, frame_rate);
  if (frame_count() == 0) return make_error("motion '{}': no frames", name);
  return {};
}

bool SampleMotionJob::Validate() const {
  return motion && out_root_translation && motion->frame_count() > 0 &&
         out_rotations.size() >= motion->joint_count &&
         motion->rotations.size() == motion->frame_count() * motion->joint_count;
}

bool SampleMotionJob::Run() const {
  if (!Validate()) return false;
  const size_t last = motion->frame_count() - 1;
  const double position = std::clamp(time_s * motion->frame_rate, 0.0, double(last));
  const size_t f0 = std::min(static_cast<size_t>(position), last);
  const size_t f1 = std::min(f0 + 1, last);
  const float alpha = static_cast<float>(position - double(f0));
  *out_root_translation = glm::mix(motion->root_translations[f0], motion->root_translations[f1], alpha);
  const auto a = motion->frame_rotations(f0);
  const auto b = motion->frame_rotations(f1);
  for (size_t j = 0; j < motion->joint_count; ++j) {
    glm::quat target = b[j];
    if (glm::dot(a[j], target) < 0.0f) target = -target;
    out_rotations[j] = alpha == 0.0f ? a[j] : glm::normalize(glm::slerp(a[j], target, alpha));
  }
  return true;
}

Pose sample(const Motion& motion, double time_s) {
  Pose pose;
  pose.local_rotations.resize(motion.joint_count);
  SampleMotionJob job{&motion, time_s, &pose.root_translation, pose.local_rotations};
  job.Run();
  return pose;
}

}  // namespace dx

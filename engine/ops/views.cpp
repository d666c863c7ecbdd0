#include "deixis/ops/views.hpp"

namespace dx::ops {

SkeletonData::SkeletonData(const Skeleton& skeleton) : names_(skeleton.joint_names) {
  for (size_t j = 0; j < skeleton.size(); ++j) {
    parents_.push_back(skeleton.parents[j]);
    translations_.push_back(to_dx(skeleton.rest_local[j].translation));
    rotations_.push_back(to_dx(skeleton.rest_local[j].rotation));
    scales_.push_back(to_dx(skeleton.rest_local[j].scale));
  }
  for (const std::string& name : names_) name_pointers_.push_back(name.c_str());
}

dx_skeleton_view SkeletonData::view() const {
  return {uint32_t(parents_.size()), parents_.data(), translations_.data(), rotations_.data(), scales_.data(),
          name_pointers_.data()};
}

MotionData::MotionData(const Motion& motion)
    : joints_(uint32_t(motion.joint_count)), frame_rate_(motion.frame_rate) {
  for (const glm::vec3& t : motion.root_translations) roots_.push_back(to_dx(t));
  for (const glm::quat& q : motion.rotations) rotations_.push_back(to_dx(q));
}

dx_motion_view MotionData::view() const {
  return {uint32_t(roots_.size()), joints_, frame_rate_, roots_.data(), rotations_.data()};
}

MotionSet::MotionSet(std::span<const Motion> motions) {
  data.reserve(motions.size());
  for (const Motion& m : motions) data.emplace_back(m);
  for (const MotionData& d : data) views.push_back(d.view());
}

MotionBuffer::MotionBuffer(size_t frames, size_t joints) : roots_(frames), rotations_(frames * joints) {
  buffer_.frame_capacity = uint32_t(frames);
  buffer_.joint_count = uint32_t(joints);
  buffer_.root_translations = roots_.data();
  buffer_.rotations = rotations_.data();
}

Motion MotionBuffer::to_motion(const std::string& name) const {
  Motion motion;
  motion.name = name;
  motion.frame_rate = buffer_.frame_rate;
  motion.resize(buffer_.frame_count, buffer_.joint_count);
  for (size_t f = 0; f < buffer_.frame_count; ++f) motion.root_translations[f] = to_glm(roots_[f]);
  for (size_t k = 0; k < motion.rotations.size(); ++k) motion.rotations[k] = to_glm(rotations_[k]);
  return motion;
}

}  // namespace dx::ops

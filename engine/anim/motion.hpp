#pragma once
// Pose and Motion. A pose is a root translation plus one local rotation per joint; joint
// translations and scales stay at the skeleton's rest values (the usual case for mocap and
// gesture data). A motion is a sequence of poses at a fixed frame rate.
#include <span>
#include <string>
#include <vector>

#include "deixis/anim/skeleton.hpp"
#include "deixis/core/math.hpp"

namespace dx {

struct Pose {
  glm::vec3 root_translation{0.0f};    // replaces the rest translation of every root joint
  std::vector<glm::quat> local_rotations;  // one per joint

  static Pose rest(const Skeleton& skeleton);
};

struct Motion {
  std::string name;
  float frame_rate = 30.0f;
  size_t joint_count = 0;
  std::vector<glm::vec3> root_translations;  // one per frame
  std::vector<glm::quat> rotations;          // frame-major: rotations[frame * joint_count + joint]

  size_t frame_count() const { return root_translations.size(); }
  // Time of the last frame; a one-frame motion lasts 0 s.
  double duration() const { return frame_count() > 1 ? (frame_count() - 1) / double(frame_rate) : 0.0; }

  std::span<glm::quat> frame_rotations(size_t frame) {
    return {rotations.data() + frame * joint_count, joint_count};
  }
  std::span<const glm::quat> frame_rotations(size_t frame) const {
    return {rotations.data() + frame * joint_count, joint_count};
  }
  Pose frame(size_t index) const;
  void set_frame(size_t index, const Pose& pose);
  void resize(size_t frames, size_t joints);
  Status validate(const Skeleton& skeleton) const;
};

// Samples `motion` at `time_s` (clamped to [0, duration]): linear interpolation of the root
// translation, shortest-path slerp of each joint rotation. Job-style: inputs, outputs, Run.
struct SampleMotionJob {
  const Motion* motion = nullptr;            // input
  double time_s = 0.0;                       // input
  glm::vec3* out_root_translation = nullptr; // output
  std::span<glm::quat> out_rotations;        // output, motion->joint_count entries

  bool Validate() const;
  bool Run() const;
};

Pose sample(const Motion& motion, double time_s);

}  // namespace dx

#pragma once
// dx::Skeleton / dx::Motion as the ABI's plain-data views (plugin.h). Each *Data keeps the
// arrays its view points into, so the view is valid as long as the object lives.
#include <span>
#include <string>
#include <vector>

#include <deixis/plugin.h>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"

namespace dx::ops {

inline dx_vec3 to_dx(const glm::vec3& v) { return {v.x, v.y, v.z}; }
inline dx_quat to_dx(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }
inline glm::vec3 to_glm(const dx_vec3& v) { return {v.x, v.y, v.z}; }
inline glm::quat to_glm(const dx_quat& q) { return glm::quat(q.w, q.x, q.y, q.z); }

class SkeletonData {
 public:
  explicit SkeletonData(const Skeleton& skeleton);
  dx_skeleton_view view() const;

 private:
  std::vector<int32_t> parents_;
  std::vector<dx_vec3> translations_, scales_;
  std::vector<dx_quat> rotations_;
  std::vector<std::string> names_;
  std::vector<const char*> name_pointers_;
};

class MotionData {
 public:
  explicit MotionData(const Motion& motion);
  dx_motion_view view() const;

 private:
  uint32_t joints_ = 0;
  float frame_rate_ = 30.0f;
  std::vector<dx_vec3> roots_;
  std::vector<dx_quat> rotations_;
};

// Motions and their views, in order.
struct MotionSet {
  std::vector<MotionData> data;
  std::vector<dx_motion_view> views;
  explicit MotionSet(std::span<const Motion> motions);
};

// A caller-owned output motion of `frames` x `joints`.
class MotionBuffer {
 public:
  MotionBuffer(size_t frames, size_t joints);
  dx_motion_buffer& buffer() { return buffer_; }
  // What the operation wrote, as a Motion named `name`.
  Motion to_motion(const std::string& name) const;

 private:
  std::vector<dx_vec3> roots_;
  std::vector<dx_quat> rotations_;
  dx_motion_buffer buffer_{};
};

}  // namespace dx::ops

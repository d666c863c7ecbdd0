// Turning the whole body in place towards targets the examples do not cover.
#include <algorithm>
#include <cmath>

#include "deixis/core/math.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

namespace {

glm::quat yaw_rotation(float yaw_deg) { return glm::angleAxis(radians(yaw_deg), glm::vec3(0.0f, 1.0f, 0.0f)); }

float azimuth_deg(const glm::vec3& v) { return degrees(std::atan2(v.x, v.z)); }

float wrap_deg(float a) {
  a = std::fmod(a + 180.0f, 360.0f);
  if (a < 0.0f) a += 360.0f;
  return a - 180.0f;
}

}  // namespace

glm::vec3 turn_point(const glm::vec3& p, const glm::vec3& pivot, float yaw_deg) {
  const glm::vec3 axis_point(pivot.x, p.y, pivot.z);
  return axis_point + yaw_rotation(yaw_deg) * (p - axis_point);
}

float yaw_towards(const glm::vec3& pivot, const glm::vec3& apex, const glm::vec3& target, float azimuth) {
  // After a yaw the target seen from the turned apex is, in the body's frame, the target
  // turned back by the yaw seen from the unturned apex: solve az(turn(target, -yaw) - apex) = azimuth.
  float yaw = 0.0f;
  for (int it = 0; it < 8; ++it) {
    const glm::vec3 seen = turn_point(target, pivot, -yaw) - apex;
    if (seen.x * seen.x + seen.z * seen.z < 1e-12f) break;  // the target is on the axis: no direction
    const float step = wrap_deg(azimuth_deg(seen) - azimuth);
    yaw = wrap_deg(yaw + step);
    if (std::fabs(step) < 1e-3f) break;
  }
  return yaw;
}

bool TurnJob::Validate() const {
  return skeleton && motion && motion->frame_count() > 0 && motion->joint_count == skeleton->size() &&
         turn_in_end <= turn_out_start && std::isfinite(turn_deg);
}

float TurnJob::weight(size_t frame) const {
  if (frame < turn_in_end) return smootherstep(float(frame) / float(turn_in_end));
  if (frame <= turn_out_start || !turn_back) return 1.0f;
  const size_t last = motion->frame_count() - 1;
  if (last <= turn_out_start) return 1.0f;
  return smootherstep(float(last - frame) / float(last - turn_out_start));
}

bool TurnJob::Run() const {
  if (!Validate()) return false;
  if (turn_deg == 0.0f) return true;
  for (size_t f = 0; f < motion->frame_count(); ++f) {
    const float yaw = turn_deg * weight(f);
    const glm::quat q = yaw_rotation(yaw);
    motion->root_translations[f] = turn_point(motion->root_translations[f], pivot, yaw);
    auto rotations = motion->frame_rotations(f);
    for (size_t j = 0; j < skeleton->size(); ++j)
      if (skeleton->parents[j] < 0) rotations[j] = glm::normalize(q * rotations[j]);
  }
  return true;
}

}  // namespace dx::blend

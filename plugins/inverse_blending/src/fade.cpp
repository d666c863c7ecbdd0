// The final correction, faded in and out around the stroke.
#include <algorithm>

#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

float smootherstep(float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f);
}

bool CorrectionFadeJob::Validate() const {
  if (!motion || joints.size() != corrections.size() || motion->frame_count() == 0) return false;
  if (stroke_frame >= motion->frame_count()) return false;
  for (int j : joints)
    if (j < 0 || static_cast<size_t>(j) >= motion->joint_count) return false;
  return true;
}

float CorrectionFadeJob::weight(size_t frame) const {
  const long f = static_cast<long>(frame);
  const long plateau_start = static_cast<long>(stroke_frame) - static_cast<long>(hold_before);
  const long plateau_end = static_cast<long>(stroke_frame + hold_after);
  if (f >= plateau_start && f <= plateau_end) return 1.0f;
  if (f < plateau_start) {
    if (fade_in == 0) return 0.0f;
    return smootherstep(1.0f - float(plateau_start - f) / float(fade_in));
  }
  if (fade_out == 0) return 0.0f;
  return smootherstep(1.0f - float(f - plateau_end) / float(fade_out));
}

bool CorrectionFadeJob::Run() const {
  if (!Validate()) return false;
  const glm::quat identity(1.0f, 0.0f, 0.0f, 0.0f);
  for (size_t f = 0; f < motion->frame_count(); ++f) {
    const float s = weight(f);
    if (s <= 0.0f) continue;
    auto rotations = motion->frame_rotations(f);
    for (size_t k = 0; k < joints.size(); ++k) {
      // The correction is a local delta (corrected = original * delta). Scaling its angle by
      // s (slerp from identity) keeps the fade smooth in angle, whatever the delta's size.
      glm::quat delta = corrections[k];
      if (delta.w < 0.0f) delta = -delta;
      const glm::quat partial = s >= 1.0f ? delta : glm::slerp(identity, delta, s);
      rotations[joints[k]] = glm::normalize(rotations[joints[k]] * partial);
    }
  }
  return true;
}

}  // namespace dx::blend

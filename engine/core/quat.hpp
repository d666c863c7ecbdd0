#pragma once
// Quaternion utilities shared by blending, IK and evaluation.
#include <span>

#include "deixis/core/math.hpp"

namespace dx {

// The rotation angle, in degrees, of q1^-1 * q2: the geodesic distance between two rotations.
// The seed paper writes arccos(q1 . q2). That is half of this angle, and it is wrong for the
// antipodal pair (q, -q), which is one rotation but gets 180 degrees. This function is sign
// invariant and returns the full angle, in [0, 180].
float rotation_distance_deg(const glm::quat& q1, const glm::quat& q2);

// Weighted average of several rotations. Each input is flipped into the hemisphere of the
// input with the largest weight, then the weighted sum is normalised ("hemisphere-aligned
// nlerp"). This is the exact weighted chordal L2 mean when the inputs lie in one hemisphere.
// Against the geodesic (Karcher) mean its error grows with the spread of the inputs: below
// 0.1 degrees for inputs within 30 degrees of each other, about 1 degree at 60 degrees
// (tests/core/quat_test.cpp measures it). Weights need not be normalised; they must not be
// negative. Returns identity when all weights are zero.
glm::quat blend_rotations(std::span<const glm::quat> rotations, std::span<const float> weights);

// Swing-twist decomposition: q = swing * twist, where twist rotates about `axis` (unit) and
// swing rotates about an axis perpendicular to it.
struct SwingTwist {
  glm::quat swing;
  glm::quat twist;
};
SwingTwist swing_twist(const glm::quat& q, const glm::vec3& axis);

// The shortest rotation taking unit vector `from` to unit vector `to`.
glm::quat rotation_between(const glm::vec3& from, const glm::vec3& to);

// q or -q, whichever has w >= 0: one canonical representative of the rotation.
inline glm::quat canonical(const glm::quat& q) { return q.w < 0.0f ? -q : q; }

}  // namespace dx

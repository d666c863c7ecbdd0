#include <gtest/gtest.h>

#include "deixis/core/quat.hpp"
#include "synthetic.hpp"

namespace dx::blend {
namespace {

TEST(Smootherstep, HasZeroSlopeAndCurvatureAtBothEnds) {
  EXPECT_EQ(smootherstep(0.0f), 0.0f);
  EXPECT_EQ(smootherstep(1.0f), 1.0f);
  EXPECT_NEAR(smootherstep(0.5f), 0.5f, 1e-6f);
  const float h = 1e-2f;
  for (float t : {0.0f, 1.0f}) {
    const float slope = (smootherstep(t + h) - smootherstep(t - h)) / (2 * h);
    const float curvature = (smootherstep(t + h) - 2 * smootherstep(t) + smootherstep(t - h)) / (h * h);
    EXPECT_NEAR(slope, 0.0f, 1e-3f);
    // One side is clamped; the one-sided second difference of 10t^3 is 10h -> small.
    EXPECT_LT(std::fabs(curvature), 1.0f);
  }
}

TEST(CorrectionFade, FullAtTheStrokeNothingAtTheEnds) {
  CorrectionFadeJob fade;
  fade.stroke_frame = 40;
  fade.hold_before = 2;
  fade.hold_after = 3;
  fade.fade_in = 20;
  fade.fade_out = 30;
  EXPECT_EQ(fade.weight(40), 1.0f);
  EXPECT_EQ(fade.weight(38), 1.0f);
  EXPECT_EQ(fade.weight(43), 1.0f);
  EXPECT_EQ(fade.weight(18), 0.0f);
  EXPECT_EQ(fade.weight(10), 0.0f);
  EXPECT_EQ(fade.weight(73), 0.0f);
  EXPECT_GT(fade.weight(30), 0.0f);
  EXPECT_LT(fade.weight(30), 1.0f);
  for (size_t f = 19; f < 38; ++f) EXPECT_LE(fade.weight(f), fade.weight(f + 1));  // monotonic rise
}

// Angular velocity vector of one joint per frame (degrees per frame, in the joint's parent
// frame): the log of the rotation from one frame to the next. Its finite difference is the
// angular acceleration; a velocity jump shows as one large difference.
std::vector<glm::vec3> angular_velocity(const Motion& m, int joint) {
  std::vector<glm::vec3> velocity;
  for (size_t f = 0; f + 1 < m.frame_count(); ++f) {
    glm::quat d = m.frame_rotations(f + 1)[joint] * glm::inverse(m.frame_rotations(f)[joint]);
    if (d.w < 0.0f) d = -d;
    const glm::vec3 v(d.x, d.y, d.z);
    const float s = glm::length(v);
    velocity.push_back(s < 1e-9f ? glm::vec3(0.0f) : v * (degrees(2.0f * std::atan2(s, d.w)) / s));
  }
  return velocity;
}

float max_speed_jump(const std::vector<glm::vec3>& velocity) {
  float jump = 0.0f;
  for (size_t f = 0; f + 1 < velocity.size(); ++f) jump = std::max(jump, glm::length(velocity[f + 1] - velocity[f]));
  return jump;
}

// The continuity test: a 30-degree correction at the stroke adds no spike to the joint's
// angular velocity. A linear (tent) fade, which has a velocity jump at the stroke, is the
// control: the same measure must flag it.
TEST(CorrectionFade, LargeCorrectionLeavesAngularVelocityContinuous) {
  const auto c = test::make_cluster(1);
  const Motion& original = c.motions[0];
  const int joint = test::kUpperArm;
  const glm::quat delta = glm::angleAxis(radians(30.0f), glm::normalize(glm::vec3(0.2f, 1.0f, 0.4f)));
  const int joints[] = {joint};
  const glm::quat corrections[] = {delta};

  Motion smooth = original;
  CorrectionFadeJob fade;
  fade.joints = joints;
  fade.corrections = corrections;
  fade.stroke_frame = c.stroke_frame;
  fade.fade_in = c.stroke_frame;
  fade.fade_out = original.frame_count() - 1 - c.stroke_frame;
  fade.motion = &smooth;
  ASSERT_TRUE(fade.Run());
  EXPECT_LT(rotation_distance_deg(smooth.frame_rotations(c.stroke_frame)[joint],
                                  original.frame_rotations(c.stroke_frame)[joint] * delta), 1e-3f);
  EXPECT_LT(rotation_distance_deg(smooth.frame_rotations(0)[joint], original.frame_rotations(0)[joint]), 1e-4f);

  Motion tent = original;
  for (size_t f = 0; f < tent.frame_count(); ++f) {
    const float s = f <= c.stroke_frame ? float(f) / float(c.stroke_frame)
                                        : 1.0f - float(f - c.stroke_frame) / float(tent.frame_count() - 1 - c.stroke_frame);
    auto r = tent.frame_rotations(f);
    r[joint] = glm::normalize(r[joint] * glm::slerp(glm::quat(1, 0, 0, 0), delta, s));
  }

  const float base_jump = max_speed_jump(angular_velocity(original, joint));
  const float smooth_jump = max_speed_jump(angular_velocity(smooth, joint));
  const float tent_jump = max_speed_jump(angular_velocity(tent, joint));
  // The faded correction's own acceleration: 30 deg * max|s''| / n^2 with max|s''| = 5.77 for
  // the quintic over n = 44 frames, about 0.09 deg/frame^2.
  const float allowed = base_jump + 30.0f * 5.78f / float(44 * 44) + 0.02f;
  EXPECT_LT(smooth_jump, allowed);
  EXPECT_GT(tent_jump, allowed) << "the measure must detect the tent fade's velocity jump";
}

}  // namespace
}  // namespace dx::blend

#include <gtest/gtest.h>

#include "deixis/core/quat.hpp"
#include "synthetic.hpp"

namespace dx::blend {
namespace {

Motion constant_motion(size_t joints, glm::quat q, glm::vec3 root, size_t frames = 3) {
  Motion m;
  m.resize(frames, joints);
  for (size_t f = 0; f < frames; ++f) {
    m.root_translations[f] = root;
    for (auto& r : m.frame_rotations(f)) r = q;
  }
  return m;
}

TEST(Blending, OneHotWeightReturnsThatExample) {
  const auto c = test::make_cluster(5);
  const auto motions = c.pointers();
  std::vector<float> w(5, 0.0f);
  w[3] = 1.0f;
  Motion out;
  BlendMotionJob job{motions, w, &out};
  ASSERT_TRUE(job.Run());
  ASSERT_EQ(out.frame_count(), c.motions[3].frame_count());
  for (size_t k = 0; k < out.rotations.size(); ++k)
    EXPECT_LT(rotation_distance_deg(out.rotations[k], c.motions[3].rotations[k]), 1e-3f);
  EXPECT_EQ(out.root_translations[10], c.motions[3].root_translations[10]);
}

TEST(Blending, EqualWeightsOfTwoRotationsAboutOneAxisGiveTheMidAngle) {
  const glm::vec3 axis = glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f));
  const Motion a = constant_motion(2, glm::angleAxis(0.2f, axis), glm::vec3(0, 1, 0));
  // -q: the same rotation, other hemisphere; hemisphere alignment must handle it.
  const Motion b = constant_motion(2, -glm::angleAxis(1.0f, axis), glm::vec3(2, 1, 0));
  const Motion* motions[] = {&a, &b};
  const float weights[] = {0.5f, 0.5f};
  glm::vec3 root;
  std::vector<glm::quat> out(2);
  BlendPoseJob job{motions, weights, 1, &root, out};
  ASSERT_TRUE(job.Run());
  EXPECT_LT(rotation_distance_deg(out[0], glm::angleAxis(0.6f, axis)), 1e-3f);
  EXPECT_NEAR(root.x, 1.0f, 1e-6f);
}

TEST(Blending, UnnormalisedWeightsGiveTheSameBlend) {
  const auto c = test::make_cluster(4);
  const auto motions = c.pointers();
  const float w1[] = {0.1f, 0.2f, 0.3f, 0.4f};
  const float w3[] = {0.3f, 0.6f, 0.9f, 1.2f};
  glm::vec3 r1, r3;
  std::vector<glm::quat> o1(c.skeleton.size()), o3(c.skeleton.size());
  ASSERT_TRUE((BlendPoseJob{motions, w1, 45, &r1, o1}.Run()));
  ASSERT_TRUE((BlendPoseJob{motions, w3, 45, &r3, o3}.Run()));
  for (size_t j = 0; j < o1.size(); ++j) EXPECT_LT(rotation_distance_deg(o1[j], o3[j]), 1e-3f);
  EXPECT_LT(glm::length(r1 - r3), 1e-6f);
}

TEST(Blending, BlendOfNearbyRotationsLiesBetweenThem) {
  // Weighted blend of three rotations about one axis: the result's angle is the weighted mean
  // (nlerp is exact in direction for coaxial inputs up to a small angle distortion).
  const glm::vec3 axis(0, 0, 1);
  const Motion a = constant_motion(1, glm::angleAxis(0.0f, axis), glm::vec3(0));
  const Motion b = constant_motion(1, glm::angleAxis(0.2f, axis), glm::vec3(0));
  const Motion c = constant_motion(1, glm::angleAxis(0.4f, axis), glm::vec3(0));
  const Motion* motions[] = {&a, &b, &c};
  const float weights[] = {0.2f, 0.3f, 0.5f};
  glm::vec3 root;
  std::vector<glm::quat> out(1);
  ASSERT_TRUE((BlendPoseJob{motions, weights, 0, &root, out}.Run()));
  const float angle = 2.0f * std::atan2(out[0].z, out[0].w);
  EXPECT_NEAR(angle, 0.2f * 0.0f + 0.3f * 0.2f + 0.5f * 0.4f, 2e-3f);
}

TEST(Blending, RejectsNegativeWeightsAndMismatchedMotions) {
  const auto c = test::make_cluster(2);
  const auto motions = c.pointers();
  const float negative[] = {1.5f, -0.5f};
  glm::vec3 root;
  std::vector<glm::quat> out(c.skeleton.size());
  EXPECT_FALSE((BlendPoseJob{motions, negative, 0, &root, out}.Run()));
  const float too_few[] = {1.0f};
  EXPECT_FALSE((BlendPoseJob{motions, too_few, 0, &root, out}.Run()));
  Motion other = constant_motion(3, glm::quat(1, 0, 0, 0), glm::vec3(0));
  const Motion* mixed[] = {&c.motions[0], &other};
  const float w[] = {0.5f, 0.5f};
  EXPECT_FALSE((BlendPoseJob{mixed, w, 0, &root, out}.Run()));
}

TEST(Blending, SimplexProjectionKeepsWeightsValid) {
  std::vector<float> v = {0.7f, -0.2f, 0.9f, 0.3f};
  const char support[] = {1, 1, 1, 0};
  project_to_simplex(v, support);
  float sum = 0.0f;
  for (float x : v) {
    EXPECT_GE(x, 0.0f);
    sum += x;
  }
  EXPECT_NEAR(sum, 1.0f, 1e-6f);
  EXPECT_EQ(v[3], 0.0f);
  // The projection of a point already on the simplex is itself.
  std::vector<float> p = {0.25f, 0.25f, 0.5f, 0.0f};
  const auto copy = p;
  project_to_simplex(p, support);
  for (size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], copy[i], 1e-6f);
  // Above the simplex along (1,1,1): shifted down equally.
  std::vector<float> q = {0.5f, 0.5f, 0.5f, 0.0f};
  project_to_simplex(q, support);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(q[i], 1.0f / 3.0f, 1e-6f);
}

}  // namespace
}  // namespace dx::blend

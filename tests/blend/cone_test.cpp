#include <gtest/gtest.h>

#include "synthetic.hpp"

namespace dx::blend {
namespace {

TEST(ConeWeights, FallWithDistanceFromTheAxisAndVanishOutside) {
  const glm::vec3 apex(0, 1.5f, 0);
  const glm::vec3 target(0, 1.5f, 2.0f);  // axis +Z
  // On the axis, a little off, more off, outside (30 deg off with a 25 deg cone), behind.
  const std::vector<glm::vec3> p = {apex + glm::vec3(0, 0, 0.5f), apex + glm::vec3(0.05f, 0, 0.5f),
                                    apex + glm::vec3(0, 0.15f, 0.5f), apex + test::direction(30, 0) * 0.5f,
                                    apex + glm::vec3(0, 0, -0.5f)};
  std::vector<float> w(p.size());
  float half = 0.0f;
  bool widened = true;
  int inside = 0;
  ConeWeightsJob job{apex, target, 25.0f, 5.0f, 60.0f, p, w, &half, &widened, &inside};
  ASSERT_TRUE(job.Run());
  EXPECT_FALSE(widened);
  EXPECT_EQ(half, 25.0f);
  EXPECT_EQ(inside, 3);
  EXPECT_GT(w[0], w[1]);
  EXPECT_GT(w[1], w[2]);
  EXPECT_GT(w[2], 0.0f);
  EXPECT_EQ(w[3], 0.0f);
  EXPECT_EQ(w[4], 0.0f);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0f, 1e-6f);
}

TEST(ConeWeights, WidenStepByStepWhenNoExampleIsInside) {
  const glm::vec3 apex(0);
  const std::vector<glm::vec3> p = {test::direction(40, 0), test::direction(-70, 0)};
  std::vector<float> w(2);
  float half = 0.0f;
  bool widened = false;
  int inside = 0;
  ConeWeightsJob job{apex, glm::vec3(0, 0, 1), 25.0f, 5.0f, 60.0f, p, w, &half, &widened, &inside};
  ASSERT_TRUE(job.Run());
  EXPECT_TRUE(widened);
  // The first cone that holds the 40-degree example strictly inside: 45 degrees.
  EXPECT_EQ(half, 45.0f);
  EXPECT_EQ(inside, 1);
  EXPECT_NEAR(w[0], 1.0f, 1e-6f);
  EXPECT_EQ(w[1], 0.0f);
}

TEST(ConeWeights, FailWhenEvenTheWidestConeIsEmpty) {
  const std::vector<glm::vec3> p = {test::direction(-120, 0)};
  std::vector<float> w(1);
  bool widened = false;
  ConeWeightsJob job{glm::vec3(0), glm::vec3(0, 0, 1), 25.0f, 5.0f, 60.0f, p, w, nullptr, &widened, nullptr};
  EXPECT_FALSE(job.Run());
  EXPECT_TRUE(widened);
}

TEST(DirectionLabel, NamesTheSideAndHeightInTheCharactersFrame) {
  EXPECT_EQ(direction_label(test::direction(60, 40)), "left-high");
  EXPECT_EQ(direction_label(test::direction(-60, -40)), "right-low");
  EXPECT_EQ(direction_label(test::direction(0, 0)), "centre-middle");
  EXPECT_EQ(direction_label(test::direction(170, 0)).rfind("behind-", 0), 0u);
}

TEST(PointerRay, FingerRayRunsFromBaseThroughTip) {
  const auto skeleton = test::make_skeleton(true);
  const auto arm = test::make_arm(true);
  const auto model = model_matrices(skeleton, Pose::rest(skeleton));
  const Ray ray = pointer_ray(skeleton, arm, model, 0.0f);
  const glm::vec3 tip = position_of(model[test::kIndexTip]);
  EXPECT_LT(glm::length(ray.origin - tip), 1e-6f);
  EXPECT_NEAR(ray.direction.x, -1.0f, 1e-5f);  // the rest finger points along -X (right side)
}

TEST(PointerRay, WithoutFingersUsesTheHandAxisAndOffset) {
  const auto skeleton = test::make_skeleton(false, 100.0f);  // centimetres
  const auto arm = test::make_arm(false);
  Pose pose = Pose::rest(skeleton);
  pose.local_rotations[test::kHand] = glm::angleAxis(radians(90.0f), glm::vec3(0, 1, 0));  // wrist bent forward
  const auto model = model_matrices(skeleton, pose);
  const Ray ray = pointer_ray(skeleton, arm, model, -1.0f);
  // Rotating -X by +90 deg about Y gives +Z: the hand now points forward.
  EXPECT_NEAR(ray.direction.z, 1.0f, 1e-5f);
  const float forearm = 25.0f;  // cm
  EXPECT_NEAR(glm::length(ray.origin - position_of(model[test::kHand])), 0.75f * forearm, 1e-3f);
  const Ray fixed = pointer_ray(skeleton, arm, model, 10.0f);
  EXPECT_NEAR(glm::length(fixed.origin - position_of(model[test::kHand])), 10.0f, 1e-3f);
}

TEST(PointingError, DistanceToTheHalfLineAndAngle) {
  const Ray ray{glm::vec3(0), glm::vec3(0, 0, 1)};
  const PointingError on = pointing_error(ray, glm::vec3(0, 0, 3));
  EXPECT_NEAR(on.distance, 0.0f, 1e-7f);
  EXPECT_NEAR(on.angle_deg, 0.0f, 1e-4f);
  const PointingError off = pointing_error(ray, glm::vec3(1, 0, 1));
  EXPECT_NEAR(off.distance, 1.0f, 1e-6f);
  EXPECT_NEAR(off.angle_deg, 45.0f, 1e-3f);
  const PointingError behind = pointing_error(ray, glm::vec3(0, 0, -2));
  EXPECT_NEAR(behind.distance, 2.0f, 1e-6f);
  EXPECT_NEAR(behind.angle_deg, 180.0f, 1e-3f);
}

}  // namespace
}  // namespace dx::blend

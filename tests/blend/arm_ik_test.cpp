#include <gtest/gtest.h>

#include <random>

#include "deixis/core/quat.hpp"
#include "synthetic.hpp"

namespace dx::blend {
namespace {

glm::quat random_rotation(std::mt19937& rng, float max_angle) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  glm::vec3 axis(u(rng), u(rng), u(rng));
  if (glm::length(axis) < 1e-3f) axis = glm::vec3(0, 1, 0);
  return glm::angleAxis(max_angle * 0.5f * (u(rng) + 1.0f), glm::normalize(axis));
}

TEST(ArmIk, ReachesRandomGoalsKeepingTheSwivel) {
  const auto skeleton = test::make_skeleton(true);
  const auto arm = test::make_arm(true);
  std::mt19937 rng(3);
  int reached = 0;
  for (int trial = 0; trial < 500; ++trial) {
    // The goal comes from a random posture, so it is reachable by construction.
    Pose goal_pose = Pose::rest(skeleton);
    goal_pose.local_rotations[test::kUpperArm] = random_rotation(rng, 2.5f);
    goal_pose.local_rotations[test::kForearm] = glm::angleAxis(0.1f + 2.0f * float(trial % 10) / 10.0f, glm::vec3(0, 1, 0));
    goal_pose.local_rotations[test::kHand] = random_rotation(rng, 1.0f);
    const auto goal_model = model_matrices(skeleton, goal_pose);
    Pose start = Pose::rest(skeleton);
    start.local_rotations[test::kUpperArm] = random_rotation(rng, 2.5f);
    start.local_rotations[test::kForearm] = glm::angleAxis(0.3f, glm::vec3(0, 1, 0));
    const auto start_model = model_matrices(skeleton, start);
    const float swivel_before = swivel_angle(position_of(start_model[test::kUpperArm]),
                                             position_of(start_model[test::kForearm]),
                                             position_of(start_model[test::kHand]));
    ArmIkRequest request{&skeleton, arm, start.root_translation, start.local_rotations,
                         position_of(goal_model[test::kHand]), rotation_of(goal_model[test::kHand])};
    const ArmIkOutcome outcome = solve_arm_keep_swivel(request);
    const auto solved = model_matrices(skeleton, start);
    const float position_error = glm::length(position_of(solved[test::kHand]) - position_of(goal_model[test::kHand]));
    EXPECT_LT(position_error, 1e-5f) << "trial " << trial;
    EXPECT_LT(rotation_distance_deg(rotation_of(solved[test::kHand]), rotation_of(goal_model[test::kHand])), 0.01f);
    const float swivel_after = swivel_angle(position_of(solved[test::kUpperArm]), position_of(solved[test::kForearm]),
                                            position_of(solved[test::kHand]));
    const float swivel_diff = std::remainder(swivel_after - swivel_before, 2.0f * kPi);
    EXPECT_LT(std::fabs(swivel_diff), 1e-3f) << "trial " << trial;
    reached += outcome.reached;
  }
  EXPECT_EQ(reached, 500);
}

TEST(ArmIk, UnreachableGoalGivesTheClosestStretchedArm) {
  const auto skeleton = test::make_skeleton(true);
  const auto arm = test::make_arm(true);
  Pose pose = Pose::rest(skeleton);
  pose.local_rotations[test::kForearm] = glm::angleAxis(0.5f, glm::vec3(0, 1, 0));
  const auto model = model_matrices(skeleton, pose);
  const glm::vec3 shoulder = position_of(model[test::kUpperArm]);
  const glm::vec3 far = shoulder + glm::vec3(0, 0, 2.0f);  // arm is 0.53 m
  ArmIkRequest request{&skeleton, arm, pose.root_translation, pose.local_rotations, far, glm::quat(1, 0, 0, 0)};
  const ArmIkOutcome outcome = solve_arm_keep_swivel(request);
  EXPECT_FALSE(outcome.reached);
  const auto solved = model_matrices(skeleton, pose);
  const glm::vec3 wrist = position_of(solved[test::kHand]);
  EXPECT_NEAR(glm::length(wrist - shoulder), 0.53f, 1e-3f);
  EXPECT_GT(glm::normalize(wrist - shoulder).z, 0.999f);  // stretched towards the goal
  EXPECT_NEAR(outcome.position_error, 2.0f - 0.53f, 2e-3f);
}

}  // namespace
}  // namespace dx::blend

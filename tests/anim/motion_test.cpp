#include <gtest/gtest.h>

#include "deixis/anim/fk.hpp"
#include "deixis/core/quat.hpp"

namespace dx {
namespace {

// A three-joint chain along +X, 1 m bones.
Skeleton make_chain() {
  Skeleton s;
  s.joint_names = {"root", "a", "b"};
  s.parents = {Skeleton::kNoParent, 0, 1};
  s.rest_local.resize(3);
  s.rest_local[1].translation = {1, 0, 0};
  s.rest_local[2].translation = {1, 0, 0};
  return s;
}

TEST(Skeleton, ValidateRejectsBadParentsAndDuplicates) {
  Skeleton s = make_chain();
  EXPECT_TRUE(s.validate().ok());
  s.parents[1] = 2;
  EXPECT_FALSE(s.validate().ok());
  s = make_chain();
  s.joint_names[2] = "a";
  const Status status = s.validate();
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("'a'"), std::string::npos);
}

TEST(Skeleton, FindAndChildren) {
  const Skeleton s = make_chain();
  EXPECT_EQ(s.find("b").value_or(-1), 2);
  EXPECT_FALSE(s.find("missing").has_value());
  EXPECT_EQ(s.children(0), std::vector<int>{1});
}

TEST(ForwardKinematics, RotatesChildrenAboutParents) {
  const Skeleton s = make_chain();
  Pose pose = Pose::rest(s);
  pose.local_rotations[1] = glm::angleAxis(radians(90.0f), glm::vec3(0, 0, 1));
  const auto model = model_matrices(s, pose);
  EXPECT_NEAR(glm::length(position_of(model[1]) - glm::vec3(1, 0, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(position_of(model[2]) - glm::vec3(1, 1, 0)), 0.0f, 1e-6f);
  EXPECT_LT(rotation_distance_deg(rotation_of(model[2]), pose.local_rotations[1]), 1e-3f);
}

TEST(ForwardKinematics, RootTranslationAndPlacement) {
  const Skeleton s = make_chain();
  Pose pose = Pose::rest(s);
  pose.root_translation = {0, 2, 0};
  const glm::mat4 placement = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 5));
  std::vector<glm::mat4> model(3);
  LocalToModelJob job{&s, pose.local_rotations, pose.root_translation, &placement, model};
  ASSERT_TRUE(job.Run());
  EXPECT_NEAR(glm::length(position_of(model[2]) - glm::vec3(2, 2, 5)), 0.0f, 1e-6f);
}

TEST(ForwardKinematics, ValidateRejectsShortBuffers) {
  const Skeleton s = make_chain();
  std::vector<glm::quat> rotations(2);
  std::vector<glm::mat4> model(3);
  LocalToModelJob job{&s, rotations, {}, nullptr, model};
  EXPECT_FALSE(job.Validate());
  EXPECT_FALSE(job.Run());
}

Motion two_frame_motion() {
  Motion m;
  m.frame_rate = 10.0f;
  m.resize(2, 3);
  m.root_translations[1] = {1, 0, 0};
  m.frame_rotations(1)[1] = glm::angleAxis(radians(90.0f), glm::vec3(0, 1, 0));
  return m;
}

TEST(SampleMotion, InterpolatesBetweenFrames) {
  const Motion m = two_frame_motion();
  EXPECT_NEAR(m.duration(), 0.1, 1e-9);
  const Pose mid = sample(m, 0.05);
  EXPECT_NEAR(mid.root_translation.x, 0.5f, 1e-5f);
  EXPECT_LT(rotation_distance_deg(mid.local_rotations[1], glm::angleAxis(radians(45.0f), glm::vec3(0, 1, 0))), 1e-2f);
}

TEST(SampleMotion, ClampsOutsideTheClip) {
  const Motion m = two_frame_motion();
  EXPECT_NEAR(sample(m, -3.0).root_translation.x, 0.0f, 1e-6f);
  EXPECT_NEAR(sample(m, 3.0).root_translation.x, 1.0f, 1e-6f);
}

TEST(SampleMotion, TakesTheShortPathForAntipodalKeys) {
  Motion m = two_frame_motion();
  // -q is the same rotation; sampling halfway must stay at it, not swing through 180 degrees.
  m.frame_rotations(0)[1] = glm::angleAxis(radians(90.0f), glm::vec3(0, 1, 0));
  m.frame_rotations(1)[1] = -m.frame_rotations(0)[1];
  const Pose mid = sample(m, 0.05);
  EXPECT_LT(rotation_distance_deg(mid.local_rotations[1], m.frame_rotations(0)[1]), 1e-2f);
}

TEST(Motion, ValidateNamesTheProblem) {
  Motion m = two_frame_motion();
  m.name = "wave";
  const Skeleton s = make_chain();
  EXPECT_TRUE(m.validate(s).ok());
  m.frame_rate = 0.0f;
  const Status status = m.validate(s);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("wave"), std::string::npos);
}

}  // namespace
}  // namespace dx

// Arm IK on real characters from ../shared/data (skipped with a reason when absent): the
// Bandai motion capture skeleton (centimetres, rest frames along the bones) and RobotExpressive
// (no wrist bone: the palm hangs off the forearm; armature scale 100). Goals are the wrist
// poses of the captured frames; the reference is the same frame with the arm of frame 0.
#include <gtest/gtest.h>

#include <filesystem>

#include "arm_ik.hpp"
#include "deixis/anim/fk.hpp"
#include "deixis/asset/bvh_import.hpp"
#include "deixis/asset/gltf_import.hpp"
#include "deixis/core/quat.hpp"

namespace dx {
namespace {

const std::string kData = DEIXIS_SHARED_DATA_DIR;

// Solves every `stride`-th frame's wrist goal and checks by FK; returns how many were reached.
void check_motion_goals(const Skeleton& s, const Motion& motion, const ArmJoints& joints, float unit, size_t stride) {
  Result<ArmChain> chain = ArmChain::build(s, joints);
  ASSERT_TRUE(chain.ok()) << chain.error().message;
  const Pose first = motion.frame(0);
  size_t solved = 0, reached = 0;
  float worst_position = 0, worst_orientation = 0, worst_swivel = 0;
  for (size_t f = 0; f < motion.frame_count(); f += stride) {
    const Pose target = motion.frame(f);
    const std::vector<glm::mat4> model = model_matrices(s, target);
    Pose reference = target;
    for (int j : {joints.shoulder, joints.elbow, joints.wrist}) reference.local_rotations[j] = first.local_rotations[j];
    ArmIkOutput out;
    ArmIkJob job;
    job.chain = &*chain;
    job.limits = ArmLimits::unlimited();  // captured postures, measured against an odd rest pose
    job.local_rotations = reference.local_rotations;
    job.root_translation = reference.root_translation;
    job.goal_position = position_of(model[joints.wrist]);
    job.goal_rotation = rotation_of(model[joints.wrist]);
    job.swivel = extract_swivel(*chain, target.local_rotations, target.root_translation);
    job.output = &out;
    ASSERT_TRUE(job.Run());
    ++solved;
    if (out.status != ArmIkStatus::kReached) continue;  // frame 0's forearm twist may shorten the reach
    ++reached;
    Pose result = reference;
    apply_arm_ik(*chain, out, result.local_rotations);
    const std::vector<glm::mat4> achieved = model_matrices(s, result);
    worst_position = std::max(worst_position, glm::length(position_of(achieved[joints.wrist]) - job.goal_position));
    worst_orientation = std::max(worst_orientation, rotation_distance_deg(rotation_of(achieved[joints.wrist]), job.goal_rotation));
    worst_swivel = std::max(worst_swivel, std::fabs(std::remainder(
                                              extract_swivel(*chain, result.local_rotations, result.root_translation) - job.swivel,
                                              2.0f * kPi)));
  }
  std::printf("  %zu of %zu frames reached: worst position %.3g, orientation %.3g deg, swivel %.3g rad\n", reached,
              solved, worst_position, worst_orientation, worst_swivel);
  EXPECT_GE(reached, solved * 9 / 10);
  EXPECT_LT(worst_position, 1e-5f * unit);
  EXPECT_LT(worst_orientation, 0.01f);
  EXPECT_LT(worst_swivel, 1e-3f);
}

TEST(ArmIkRealData, BandaiRightArmInCentimetres) {
  const std::string path = kData + "/bvh/bandai/dataset-2_raise-up-right-hand_normal_001.bvh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no Bandai BVH at " << path;
  BvhImportOptions options;
  options.scale = 1.0f;  // centimetres
  Result<BvhData> bvh = load_bvh(path, options);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message;
  const Skeleton& s = bvh->skeleton;
  check_motion_goals(s, bvh->motion, {*s.find("UpperArm_R"), *s.find("LowerArm_R"), *s.find("Hand_R")}, 100.0f, 1);
}

TEST(ArmIkRealData, RobotExpressiveWaveWithThePalmAsWrist) {
  const std::string path = kData + "/characters/RobotExpressive.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no RobotExpressive at " << path;
  GltfImportOptions options;
  options.decode_images = false;
  Result<Model> model = load_gltf(path, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const Skeleton& s = model->skeleton;
  for (const Motion& m : model->animations)
    if (m.name == "Wave") {
      // Model units: the armature's scale 100 makes the arm about 1.3 units long.
      check_motion_goals(s, m, {*s.find("UpperArmR"), *s.find("LowerArmR"), *s.find("Palm2R")}, 1.0f, 2);
      return;
    }
  FAIL() << "no Wave animation";
}

}  // namespace
}  // namespace dx

namespace dx {
namespace {

// The default trainer (content/characters/trainer.glb), arms found by humanoid role: goals on a
// grid in front of the right shoulder, within reach, with the default limits.
TEST(ArmIkRealData, DefaultTrainerReachesPointingGoalsWithinLimits) {
  const std::string path = std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no trainer at " << path;
  GltfImportOptions options;
  options.decode_images = false;
  Result<Model> model = load_gltf(path, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const Skeleton& s = model->skeleton;
  const ArmJoints joints{*s.find("RightUpperArm"), *s.find("RightLowerArm"), *s.find("RightHand")};
  Result<ArmChain> chain = ArmChain::build(s, joints);
  ASSERT_TRUE(chain.ok()) << chain.error().message;
  const Pose rest = Pose::rest(s);
  const std::vector<glm::mat4> model_rest = model_matrices(s, rest);
  const glm::vec3 shoulder = position_of(model_rest[joints.shoulder]);
  const float reach = float(chain->upper_length + chain->lower_length);
  int reached = 0, total = 0;
  for (float x : {-0.6f, -0.3f, 0.0f, 0.3f})
    for (float y : {-0.4f, 0.0f, 0.4f}) {
      const glm::vec3 direction = glm::normalize(glm::vec3(x, y, 1.0f));
      const glm::vec3 goal = shoulder + direction * (0.85f * reach);
      ArmIkOutput out;
      ArmIkJob job;
      job.chain = &*chain;
      job.local_rotations = rest.local_rotations;
      job.root_translation = rest.root_translation;
      job.goal_position = goal;
      job.use_goal_rotation = false;  // keep the hand's rest rotation relative to the forearm
      job.swivel = -0.5f;             // elbow a little outwards and down
      job.output = &out;
      ASSERT_TRUE(job.Run());
      ++total;
      if (out.status != ArmIkStatus::kReached) continue;
      ++reached;
      Pose result = rest;
      apply_arm_ik(*chain, out, result.local_rotations);
      EXPECT_LT(glm::length(position_of(model_matrices(s, result)[joints.wrist]) - goal), 1e-5f);
      EXPECT_LT(measure_arm_limits(*chain, job.limits, result.local_rotations).violation_deg, 1e-3f);
    }
  EXPECT_EQ(reached, total) << "frontal goals at 85% of the reach";
}

}  // namespace
}  // namespace dx

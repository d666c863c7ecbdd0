// Arm chains by humanoid roles and name patterns; the pointing ray with and without fingers.
#include <gtest/gtest.h>

#include "deixis/anim/fk.hpp"
#include "deixis/asset/gltf_import.hpp"
#include "deixis/gesture/cluster.hpp"
#include "gesture/gesture_test_util.hpp"

namespace dx {
namespace {

Skeleton chain_skeleton(const std::vector<std::string>& names) {
  Skeleton s;
  for (size_t i = 0; i < names.size(); ++i) {
    s.joint_names.push_back(names[i]);
    s.parents.push_back(int(i) - 1);
    Transform t;
    t.translation = i == 0 ? glm::vec3(0, 1, 0) : glm::vec3(-0.2f, 0, 0);
    s.rest_local.push_back(t);
  }
  return s;
}

TEST(GestureArmJoints, VrmStyleNames) {
  const Skeleton s = test::make_arm_skeleton();
  auto chain = find_arm_chain(s, Arm::kRight);
  ASSERT_TRUE(chain) << chain.error().message;
  EXPECT_EQ(chain->shoulder, *s.find("RightShoulder"));
  EXPECT_EQ(chain->upper_arm, *s.find("RightUpperArm"));
  EXPECT_EQ(chain->lower_arm, *s.find("RightLowerArm"));
  EXPECT_EQ(chain->hand, *s.find("RightHand"));
  EXPECT_EQ(chain->index_proximal, *s.find("RightIndexProximal"));
  EXPECT_EQ(chain->index_distal, *s.find("RightIndexDistal"));
  auto left = find_arm_chain(s, Arm::kLeft);
  ASSERT_TRUE(left) << left.error().message;
  EXPECT_EQ(left->hand, *s.find("LeftHand"));
  EXPECT_FALSE(left->has_index_finger());
}

TEST(GestureArmJoints, MocapAndMixamoNames) {
  auto bandai = find_arm_chain(chain_skeleton({"Hips", "Chest", "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R"}), Arm::kRight);
  ASSERT_TRUE(bandai) << bandai.error().message;
  EXPECT_EQ(bandai->shoulder, 2);
  EXPECT_EQ(bandai->upper_arm, 3);
  EXPECT_EQ(bandai->lower_arm, 4);
  EXPECT_EQ(bandai->hand, 5);
  auto mixamo = find_arm_chain(chain_skeleton({"mixamorig:Hips", "mixamorig:Spine", "mixamorig:RightShoulder", "mixamorig:RightArm",
                                               "mixamorig:RightForeArm", "mixamorig:RightHand", "mixamorig:RightHandIndex1",
                                               "mixamorig:RightHandIndex2", "mixamorig:RightHandIndex3", "mixamorig:RightHandIndex4"}),
                               Arm::kRight);
  ASSERT_TRUE(mixamo) << mixamo.error().message;
  EXPECT_EQ(mixamo->upper_arm, 3);
  EXPECT_EQ(mixamo->hand, 5);
  EXPECT_EQ(mixamo->index_proximal, 6);
  EXPECT_EQ(mixamo->index_distal, 8);
  EXPECT_EQ(mixamo->index_tip, 9);
}

TEST(GestureArmJoints, MissingArmIsNamed) {
  auto none = find_arm_chain(chain_skeleton({"Hips", "Spine", "Head"}), Arm::kLeft);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("left"), std::string::npos) << none.error().message;
}

TEST(PointerRig, FingerRayFollowsTheIndexFinger) {
  const Skeleton s = test::make_arm_skeleton();
  auto rig = make_pointer_rig(s, Arm::kRight);
  ASSERT_TRUE(rig) << rig.error().message;
  ASSERT_TRUE(rig->uses_finger);
  EXPECT_NEAR(rig->arm_length, 0.53f, 1e-5f);
  // T-pose: the finger points along -X; its tip is one distal length beyond the distal joint.
  const auto rest = model_matrices(s, Pose::rest(s));
  const auto frame = rig->evaluate(rest);
  EXPECT_LT(glm::length(frame.direction - glm::vec3(-1, 0, 0)), 1e-5f);
  const glm::vec3 distal = position_of(rest[*s.find("RightIndexDistal")]);
  EXPECT_LT(glm::length(frame.fingertip - (distal + glm::vec3(-0.025f, 0, 0))), 1e-5f);
  // Rotate the hand 90 degrees about Y: the finger now points along +Z.
  Pose pose = Pose::rest(s);
  pose.local_rotations[*s.find("RightHand")] = glm::angleAxis(radians(90.0f), glm::vec3(0, 1, 0));
  const auto turned = rig->evaluate(model_matrices(s, pose));
  EXPECT_LT(glm::length(turned.direction - glm::vec3(0, 0, 1)), 1e-5f) << turned.direction.x << " " << turned.direction.z;
  EXPECT_LT(glm::length(turned.wrist_position - frame.wrist_position), 1e-6f);
}

TEST(PointerRig, HandAxisWithoutFingers) {
  const Skeleton s = test::make_arm_skeleton(/*fingers=*/false);
  auto rig = make_pointer_rig(s, Arm::kRight);
  ASSERT_TRUE(rig) << rig.error().message;
  EXPECT_FALSE(rig->uses_finger);
  EXPECT_NEAR(rig->hand_tip_offset, 0.45f * 0.25f, 1e-6f);
  Pose pose = Pose::rest(s);
  pose.local_rotations[*s.find("RightHand")] = glm::angleAxis(radians(90.0f), glm::vec3(0, 0, 1));  // hand bends down
  const auto frame = rig->evaluate(model_matrices(s, pose));
  EXPECT_LT(glm::length(frame.direction - glm::vec3(0, -1, 0)), 1e-5f);
  EXPECT_LT(glm::length(frame.fingertip - (frame.wrist_position + glm::vec3(0, -0.45f * 0.25f, 0))), 1e-5f);
  // Configured axis and offset override the defaults.
  PointingOptions options;
  options.hand_axis = {0, 0, 1};
  options.hand_tip_offset = 0.2f;
  auto custom = make_pointer_rig(s, Arm::kRight, options);
  ASSERT_TRUE(custom);
  const auto rest = custom->evaluate(model_matrices(s, Pose::rest(s)));
  EXPECT_LT(glm::length(rest.direction - glm::vec3(0, 0, 1)), 1e-5f);
  EXPECT_LT(glm::length(rest.fingertip - rest.wrist_position - glm::vec3(0, 0, 0.2f)), 1e-5f);
}

TEST(PointerRig, RobotExpressiveHasAFingerRay) {
  const std::string path = std::string(DEIXIS_SHARED_DATA_DIR) + "/characters/RobotExpressive.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  GltfImportOptions options;
  options.decode_images = false;
  options.load_animations = false;
  auto model = load_gltf(path, options);
  ASSERT_TRUE(model) << model.error().message;
  auto rig = make_pointer_rig(model->skeleton, Arm::kRight, {}, humanoid_options_from_extras(model->extras));
  ASSERT_TRUE(rig) << rig.error().message;
  EXPECT_GT(rig->arm_length, 0.0f);
  const auto frame = rig->evaluate(model_matrices(model->skeleton, Pose::rest(model->skeleton)));
  EXPECT_NEAR(glm::length(frame.direction), 1.0f, 1e-4f);
}

}  // namespace
}  // namespace dx

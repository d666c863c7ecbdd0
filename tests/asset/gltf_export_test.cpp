// glTF export: export, import again, compare.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "asset_test_util.hpp"
#include "deixis/asset/bvh_import.hpp"
#include "deixis/asset/gltf_export.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

// Angle of a^-1 b from its vector part: precise for small angles, unlike acos of the dot product.
float angle_deg(const glm::quat& a, const glm::quat& b) {
  const glm::quat d = glm::conjugate(glm::normalize(a)) * glm::normalize(b);
  return degrees(2.0f * std::asin(std::min(1.0f, glm::length(glm::vec3(d.x, d.y, d.z)))));
}

// Same joints in the same order, same rest pose, same frames within tolerance.
void expect_same_motion(const Skeleton& a_skeleton, const Motion& a, const Skeleton& b_skeleton, const Motion& b) {
  ASSERT_EQ(b_skeleton.joint_names, a_skeleton.joint_names);
  ASSERT_EQ(b_skeleton.parents, a_skeleton.parents);
  for (size_t j = 0; j < a_skeleton.size(); ++j)
    EXPECT_LT(glm::distance(a_skeleton.rest_local[j].translation, b_skeleton.rest_local[j].translation), 1e-6f);
  ASSERT_EQ(b.frame_count(), a.frame_count());
  EXPECT_NEAR(b.frame_rate, a.frame_rate, 1e-3f);
  float worst_angle = 0.0f, worst_distance = 0.0f;
  for (size_t f = 0; f < a.frame_count(); ++f) {
    worst_distance = std::max(worst_distance, glm::distance(a.root_translations[f], b.root_translations[f]));
    for (size_t j = 0; j < a.joint_count; ++j)
      worst_angle = std::max(worst_angle, angle_deg(a.frame_rotations(f)[j], b.frame_rotations(f)[j]));
  }
  EXPECT_LT(worst_angle, 0.01f);
  EXPECT_LT(worst_distance, 1e-5f);
}

// A small synthetic skeleton and motion, so the round trip runs without any data files.
void synthetic(Skeleton& skeleton, Motion& motion) {
  skeleton.joint_names = {"hips", "spine", "arm", "leg"};
  skeleton.parents = {-1, 0, 1, 0};
  skeleton.rest_local.resize(4);
  skeleton.rest_local[1].translation = {0, 0.2f, 0};
  skeleton.rest_local[2].translation = {0.3f, 0.1f, 0};
  skeleton.rest_local[2].rotation = glm::angleAxis(0.3f, glm::vec3(0, 0, 1));
  skeleton.rest_local[3].translation = {0.1f, -0.1f, 0};
  motion.name = "swing";
  motion.frame_rate = 24.0f;
  motion.resize(25, 4);
  for (size_t f = 0; f < 25; ++f) {
    motion.root_translations[f] = {0.01f * f, 1.0f, 0.0f};
    auto r = motion.frame_rotations(f);
    r[0] = glm::angleAxis(0.05f * f, glm::vec3(0, 1, 0));
    r[1] = glm::angleAxis(0.1f * std::sin(0.3f * f), glm::vec3(1, 0, 0));
    r[2] = glm::angleAxis(0.3f + 0.04f * f, glm::vec3(0, 0, 1));
    r[3] = skeleton.rest_local[3].rotation;  // never moves: written without a channel
  }
}

TEST(GltfExport, SyntheticMotionRoundTripsThroughGlbAndGltf) {
  Skeleton skeleton;
  Motion motion;
  synthetic(skeleton, motion);
  const auto dir = test::scratch_dir("export_synthetic");
  for (const char* name : {"swing.glb", "swing.gltf"}) {
    const std::string path = (dir / name).string();
    ASSERT_TRUE(save_gltf_animation(path, skeleton, {motion}).ok());
    GltfImportOptions options;
    options.frame_rate = motion.frame_rate;
    auto back = load_gltf(path, options);
    ASSERT_TRUE(back.ok()) << back.error().message;
    ASSERT_EQ(back->animations.size(), 1u);
    EXPECT_EQ(back->animations[0].name, "swing");
    expect_same_motion(skeleton, motion, back->skeleton, back->animations[0]);
  }
  // The .gltf is plain JSON a viewer can read: one rotation channel per moving joint, LINEAR.
  std::ifstream in(dir / "swing.gltf");
  const auto doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc["asset"]["version"], "2.0");
  const auto& channels = doc["animations"][0]["channels"];
  int rotations = 0;
  for (const auto& c : channels) rotations += c["target"]["path"] == "rotation";
  EXPECT_EQ(rotations, 3);
  for (const auto& s : doc["animations"][0]["samplers"]) EXPECT_EQ(s["interpolation"], "LINEAR");
}

TEST(GltfExport, BadInputIsRefused) {
  Skeleton skeleton;
  Motion motion;
  synthetic(skeleton, motion);
  const auto dir = test::scratch_dir("export_bad");
  auto status = save_gltf_animation((dir / "x.fbx").string(), skeleton, {motion});
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find(".glb or .gltf"), std::string::npos);
  Motion wrong = motion;
  wrong.resize(25, 3);
  status = save_gltf_animation((dir / "x.glb").string(), skeleton, {wrong});
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("joints"), std::string::npos);
  status = save_gltf_animation("/nonexistent-dir/x.glb", skeleton, {motion});
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("cannot open"), std::string::npos);
}

TEST(GltfExport, BandaiBvhRoundTrips) {
  const fs::path path = test::shared_data("bvh/bandai/dataset-2_raise-up-right-hand_normal_001.bvh");
  if (!fs::exists(path)) GTEST_SKIP() << "absent: " << path;
  auto bvh = load_bvh(path.string());
  ASSERT_TRUE(bvh.ok()) << bvh.error().message;
  const auto out = test::scratch_dir("export_bvh") / "raise.glb";
  ASSERT_TRUE(save_gltf_animation(out.string(), bvh->skeleton, {bvh->motion}).ok());
  GltfImportOptions options;
  options.frame_rate = bvh->motion.frame_rate;
  auto back = load_gltf(out.string(), options);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->animations.size(), 1u);
  expect_same_motion(bvh->skeleton, bvh->motion, back->skeleton, back->animations[0]);
}

// The first `n` joints of a skeleton and of its motion: an export adds a root node after the
// original joints for each skinned mesh that cannot stay on its node (docs/assets.md).
void keep_first_joints(Skeleton& skeleton, Motion& motion, size_t n) {
  Motion kept = motion;
  kept.resize(motion.frame_count(), n);
  for (size_t f = 0; f < motion.frame_count(); ++f)
    std::copy_n(motion.frame_rotations(f).begin(), n, kept.frame_rotations(f).begin());
  motion = std::move(kept);
  skeleton.joint_names.resize(n);
  skeleton.parents.resize(n);
  skeleton.rest_local.resize(n);
}

TEST(GltfExport, RobotExpressiveWithMeshesRoundTrips) {
  const std::string path = test::shared_data("characters/RobotExpressive.glb");
  if (!fs::exists(path)) GTEST_SKIP() << "absent: " << path;
  auto model = load_gltf(path);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const auto out = test::scratch_dir("export_robot") / "robot.glb";
  ASSERT_TRUE(save_gltf(out.string(), *model).ok());
  auto back = load_gltf(out.string());
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->meshes.size(), model->meshes.size());
  ASSERT_EQ(back->skins.size(), model->skins.size());
  for (size_t s = 0; s < model->skins.size(); ++s) {
    EXPECT_EQ(back->skins[s].joints, model->skins[s].joints);
    EXPECT_EQ(back->skins[s].inverse_bind, model->skins[s].inverse_bind);
  }
  EXPECT_EQ(back->instances.size(), model->instances.size());
  // Its 4 skinned meshes hang below animated nodes: each moves to a new root node.
  EXPECT_EQ(back->skeleton.size(), model->skeleton.size() + 4);
  ASSERT_EQ(back->animations.size(), model->animations.size());
  for (size_t a = 0; a < model->animations.size(); ++a) {
    Skeleton skeleton = back->skeleton;
    Motion motion = back->animations[a];
    keep_first_joints(skeleton, motion, model->skeleton.size());
    expect_same_motion(model->skeleton, model->animations[a], skeleton, motion);
  }
  for (size_t m = 0; m < model->meshes.size(); ++m)
    for (size_t p = 0; p < model->meshes[m].primitives.size(); ++p) {
      EXPECT_EQ(back->meshes[m].primitives[p].positions, model->meshes[m].primitives[p].positions);
      EXPECT_EQ(back->meshes[m].primitives[p].indices, model->meshes[m].primitives[p].indices);
    }
}

}  // namespace
}  // namespace dx

// describe_model (what `deixis info` prints) and load_model (format by extension).
#include <gtest/gtest.h>

#include "asset_test_util.hpp"
#include "deixis/anim/humanoid.hpp"
#include "deixis/asset/asset_info.hpp"
#include "deixis/asset/load_model.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

TEST(AssetInfo, FormatsByExtension) {
  EXPECT_EQ(asset_format("a/b.GLB"), AssetFormat::kGltf);
  EXPECT_EQ(asset_format("x.vrm"), AssetFormat::kGltf);
  EXPECT_EQ(asset_format("x.gltf"), AssetFormat::kGltf);
  EXPECT_EQ(asset_format("walk.bvh"), AssetFormat::kBvh);
  EXPECT_EQ(asset_format("walk.fbx"), AssetFormat::kUnknown);
  auto model = load_model("walk.fbx");
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find("walk.fbx: unknown asset format"), std::string::npos);
}

TEST(AssetInfo, RobotExpressiveJson) {
  const std::string path = test::shared_data("characters/RobotExpressive.glb");
  if (!fs::exists(path)) GTEST_SKIP() << "absent: " << path;
  auto model = load_model(path);
  ASSERT_TRUE(model.ok()) << model.error().message;
  auto mapping = map_humanoid(model->skeleton, humanoid_options_from_extras(model->extras));
  ASSERT_TRUE(mapping.ok()) << mapping.error().message;
  const auto info = describe_model(*model, &*mapping);
  for (const char* key : {"joints", "parents", "roles", "missing_roles", "meshes", "skins", "animations"})
    EXPECT_TRUE(info.contains(key)) << key;
  EXPECT_EQ(info["joints"].size(), 84u);
  EXPECT_EQ(info["parents"].size(), 84u);
  EXPECT_EQ(info["meshes"].size(), 19u);
  ASSERT_EQ(info["skins"].size(), 4u);
  EXPECT_EQ(info["skins"][0]["joints"].size(), 43u);
  ASSERT_EQ(info["animations"].size(), 14u);
  for (const auto& a : info["animations"]) {
    EXPECT_GT(a["duration_s"].get<double>(), 0.0);
    // frames and duration agree at the resampling rate
    EXPECT_NEAR(a["duration_s"].get<double>(), (a["frames"].get<double>() - 1) / 30.0, 1e-6);
  }
  // Roles name joints of the skeleton; whatever the mapper found for the arm is a real joint.
  for (const auto& [role, joint] : info["roles"].items())
    EXPECT_TRUE(model->skeleton.find(joint.get<std::string>()).has_value()) << role;
  EXPECT_TRUE(info["roles"].contains("rightUpperArm"));
  EXPECT_EQ(info["roles"]["rightUpperArm"], "UpperArmR");
  const std::string text = describe_model_text(info);
  EXPECT_NE(text.find("animations: 14"), std::string::npos);
}

TEST(AssetInfo, BandaiBvhJson) {
  const std::string path = test::shared_data("bvh/bandai/dataset-2_wave-right-hand_normal_001.bvh");
  if (!fs::exists(path)) GTEST_SKIP() << "absent: " << path;
  auto model = load_model(path);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const auto info = describe_model(*model, nullptr);
  EXPECT_EQ(info["joints"].size(), 22u);
  EXPECT_TRUE(info["roles"].empty());
  ASSERT_EQ(info["animations"].size(), 1u);
  EXPECT_EQ(info["animations"][0]["name"], "dataset-2_wave-right-hand_normal_001");
  EXPECT_EQ(info["meshes"].size(), 0u);
}

}  // namespace
}  // namespace dx

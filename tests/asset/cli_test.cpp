// `deixis info` and `deixis convert` as a user runs them (skipped when the binary is not built).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "asset_test_util.hpp"
#include "support/command.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

using test::CommandResult;

// Runs `deixis <arguments>`, stdout captured, stderr discarded.
CommandResult run(const std::string& arguments) {
  return test::run_shell(std::string(DEIXIS_BIN_DIR) + "/deixis " + arguments + " 2>/dev/null");
}

bool have_binary() { return fs::exists(fs::path(DEIXIS_BIN_DIR) / "deixis"); }

TEST(AssetCli, InfoJsonAndExitCodes) {
  if (!have_binary()) GTEST_SKIP() << "deixis is not built in " << DEIXIS_BIN_DIR;
  const std::string bvh = test::shared_data("bvh/bandai/dataset-2_wave-right-hand_normal_001.bvh");
  if (!fs::exists(bvh)) GTEST_SKIP() << "absent: " << bvh;
  const CommandResult info = run("info --json '" + bvh + "'");
  ASSERT_EQ(info.exit_code, 0);
  const auto doc = nlohmann::json::parse(info.output);
  EXPECT_EQ(doc["joints"].size(), 22u);
  EXPECT_TRUE(doc["roles"].is_object());
  EXPECT_TRUE(doc["missing_roles"].is_array());
  ASSERT_EQ(doc["animations"].size(), 1u);
  EXPECT_TRUE(doc["animations"][0].contains("duration_s"));
  EXPECT_EQ(run("info /nonexistent/x.glb").exit_code, 1);
  EXPECT_EQ(run("info").exit_code, 2);
  const fs::path broken = fs::path(test::kAssimpModels) / "glTF2/RecursiveNodes/RecursiveNodes.gltf";
  if (fs::exists(broken)) {
    EXPECT_EQ(run("info '" + broken.string() + "'").exit_code, 1);
  }
}

TEST(AssetCli, ConvertBvhToGlb) {
  if (!have_binary()) GTEST_SKIP() << "deixis is not built in " << DEIXIS_BIN_DIR;
  const std::string bvh = test::shared_data("bvh/bandai/dataset-2_wave-right-hand_normal_001.bvh");
  if (!fs::exists(bvh)) GTEST_SKIP() << "absent: " << bvh;
  const fs::path out = test::scratch_dir("cli_convert") / "wave.glb";
  ASSERT_EQ(run("convert '" + bvh + "' '" + out.string() + "'").exit_code, 0);
  const CommandResult info = run("info --json '" + out.string() + "'");
  ASSERT_EQ(info.exit_code, 0);
  const auto doc = nlohmann::json::parse(info.output);
  EXPECT_EQ(doc["joints"].size(), 22u);
  ASSERT_EQ(doc["animations"].size(), 1u);
  EXPECT_EQ(doc["animations"][0]["frames"], 187);
  EXPECT_EQ(run("convert '" + bvh + "' out.fbx").exit_code, 2);
}

}  // namespace
}  // namespace dx

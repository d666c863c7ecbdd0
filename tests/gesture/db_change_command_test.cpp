// `deixis db refine|replace|undo|settings` through the built binary.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "deixis/gesture/bvh_export.hpp"
#include "gesture/gesture_test_util.hpp"
#include "support/command.hpp"

namespace dx {
namespace {

class DbChangeCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(std::string(DEIXIS_BIN_DIR) + "/deixis"))
      GTEST_SKIP() << "deixis is not built in " << DEIXIS_BIN_DIR;
    dir = test::temp_dir(std::string("change_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    const Skeleton skeleton = test::make_arm_skeleton();
    for (double stroke : {0.9, 1.4}) {
      test::GestureSpec spec;
      spec.stroke = stroke;
      spec.forward_deg = float(stroke * 40.0);
      spec.name = "demo_" + std::to_string(int(stroke * 10));
      const std::string path = (dir / (spec.name + ".bvh")).string();
      ASSERT_TRUE(save_bvh(path, skeleton, test::make_gesture_motion(skeleton, spec)));
      files.push_back(path);
    }
    test::GestureSpec still;
    still.raise_deg = still.forward_deg = 0.0f;
    still_file = (dir / "still.bvh").string();
    Motion held = test::make_gesture_motion(skeleton, still);
    for (size_t f = 1; f < held.frame_count(); ++f)
      std::copy(held.frame_rotations(0).begin(), held.frame_rotations(0).end(), held.frame_rotations(f).begin());
    ASSERT_TRUE(save_bvh(still_file, skeleton, held));
    db = (dir / "g.db").string();
    ASSERT_EQ(deixis("db import --db " + db + " --cluster c " + files[0] + " " + files[1]), 0) << err;
  }

  // Runs deixis; stdout in `out`, stderr in `err`; the exit code.
  int deixis(const std::string& args) {
    const std::string err_file = (dir / "stderr.txt").string();
    const auto result = test::run_shell("env -u DEIXIS_PLUGIN_PATH " + std::string(DEIXIS_BIN_DIR) + "/deixis " + args + " 2>" + err_file);
    out = result.output;
    std::ifstream in(err_file);
    std::stringstream ss;
    ss << in.rdbuf();
    err = ss.str();
    return result.exit_code;
  }
  nlohmann::json json_out() const { return nlohmann::json::parse(out, nullptr, false); }
  nlohmann::json example(size_t i) {
    EXPECT_EQ(deixis("db list --db " + db + " --json"), 0) << err;
    return json_out()["clusters"][0]["examples"][i];
  }

  std::filesystem::path dir;
  std::vector<std::string> files;
  std::string still_file, db, out, err;
};

TEST_F(DbChangeCommand, RefineReplaceUndo) {
  ASSERT_EQ(deixis("db refine --db " + db + " --cluster c --example demo_9 --json " + files[1]), 0) << err;
  auto refined = json_out();
  ASSERT_FALSE(refined.is_discarded()) << out;
  EXPECT_EQ(refined["example"], "demo_9");
  EXPECT_EQ(refined["demonstrations"], 2);
  EXPECT_EQ(example(0)["demonstrations"], 2);
  const auto direction_before = example(0)["stroke_direction"];

  ASSERT_EQ(deixis("db replace --db " + db + " --cluster c --example demo_9 --name fresh --stroke 1.4 --json " + files[1]), 0) << err;
  auto replaced = json_out();
  EXPECT_EQ(replaced["example"], "fresh");
  EXPECT_EQ(replaced["demonstrations"], 1);
  EXPECT_DOUBLE_EQ(replaced["stroke_time_s"].get<double>(), 1.4);
  EXPECT_EQ(example(0)["name"], "fresh");

  ASSERT_EQ(deixis("db undo --db " + db + " --json"), 0) << err;
  EXPECT_EQ(json_out()["undone"], "undid replace of 'demo_9' (now 'fresh') in cluster 'c'");
  EXPECT_EQ(example(0)["name"], "demo_9");
  EXPECT_EQ(example(0)["stroke_direction"], direction_before);
  ASSERT_EQ(deixis("db undo --db " + db), 0) << err;
  EXPECT_EQ(out, "undid refine of 'demo_9' in cluster 'c'\n");
  EXPECT_EQ(example(0)["demonstrations"], 1);
  // The two imports, then nothing.
  ASSERT_EQ(deixis("db undo --db " + db), 0) << err;
  ASSERT_EQ(deixis("db undo --db " + db), 0) << err;
  EXPECT_EQ(out, "undid add of 'demo_9' in cluster 'c'\n");
  EXPECT_EQ(deixis("db undo --db " + db), 1);
  EXPECT_NE(err.find("nothing to undo"), std::string::npos) << err;
  EXPECT_NE(err.find(db), std::string::npos) << err;
}

TEST_F(DbChangeCommand, Settings) {
  ASSERT_EQ(deixis("db settings --db " + db + " --cluster c"), 0) << err;
  EXPECT_EQ(out, "{}\n");
  ASSERT_EQ(deixis("db settings --db " + db + " --cluster c --set '{\"window\": 7}'"), 0) << err;
  EXPECT_EQ(out, "{\"window\":7}\n");
  ASSERT_EQ(deixis("db settings --db " + db + " --cluster c"), 0) << err;
  EXPECT_EQ(out, "{\"window\":7}\n");
  EXPECT_EQ(deixis("db settings --db " + db + " --cluster c --set '[1]'"), 1);
  EXPECT_NE(err.find("JSON object"), std::string::npos) << err;
  EXPECT_EQ(deixis("db settings --db " + db + " --cluster nope"), 1);
  EXPECT_NE(err.find("'nope'"), std::string::npos) << err;
  ASSERT_EQ(deixis("db undo --db " + db), 0) << err;
  EXPECT_EQ(out, "undid settings of cluster 'c'\n");
}

TEST_F(DbChangeCommand, BadInputs) {
  EXPECT_EQ(deixis("db refine --db " + db + " --cluster c --example nope " + files[1]), 1);
  EXPECT_NE(err.find("no example 'nope'"), std::string::npos) << err;
  EXPECT_EQ(deixis("db refine --db " + db + " --cluster c --example demo_9 " + still_file), 1);
  EXPECT_NE(err.find("no movement"), std::string::npos) << err;
  EXPECT_EQ(deixis("db refine --db " + db + " --cluster c --example demo_9 --stroke 99 " + files[1]), 1);
  EXPECT_NE(err.find("not strictly inside"), std::string::npos) << err;
  EXPECT_EQ(deixis("db replace --db " + db + " --cluster c --example demo_9 --name demo_14 " + files[1]), 1);
  EXPECT_NE(err.find("already has an example 'demo_14'"), std::string::npos) << err;
  EXPECT_EQ(deixis("db refine --db " + db + " --cluster c --example demo_9"), 2) << "no motion file";
  EXPECT_EQ(deixis("db undo"), 2) << "no --db";
  EXPECT_EQ(example(0)["demonstrations"], 1) << "nothing changed";
}

}  // namespace
}  // namespace dx

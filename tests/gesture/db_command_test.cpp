// `deixis db import|list|export|remove` through the built binary, with JSON checks.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "deixis/anim/fk.hpp"
#include "deixis/gesture/bvh_export.hpp"
#include "deixis/gesture/cluster.hpp"
#include "gesture/gesture_test_util.hpp"
#include "support/command.hpp"

namespace dx {
namespace {

struct CommandRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs deixis with `args`, capturing stdout and stderr.
CommandRun deixis(const std::string& args, const std::filesystem::path& dir) {
  const std::string err_file = (dir / "stderr.txt").string();
  const std::string command = std::string(DEIXIS_BIN_DIR) + "/deixis " + args + " 2>" + err_file;
  const test::CommandResult result = test::run_shell(command);
  CommandRun run;
  run.exit_code = result.exit_code;
  run.out = result.output;
  std::ifstream err(err_file);
  std::stringstream ss;
  ss << err.rdbuf();
  run.err = ss.str();
  return run;
}

bool have_deixis() { return std::filesystem::exists(std::string(DEIXIS_BIN_DIR) + "/deixis"); }

class DbCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_deixis()) GTEST_SKIP() << "deixis is not built in " << DEIXIS_BIN_DIR;
    dir = test::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    // Two demonstrations with known strokes and one that does not move.
    for (double stroke : {0.9, 1.4}) {
      test::GestureSpec spec;
      spec.stroke = stroke;
      spec.name = "demo_" + std::to_string(int(stroke * 10));
      const Motion m = test::make_gesture_motion(skeleton, spec);
      const std::string path = (dir / (spec.name + ".bvh")).string();
      ASSERT_TRUE(save_bvh(path, skeleton, m));
      files.push_back(path);
      strokes.push_back(stroke);
      motions.push_back(m);
    }
    test::GestureSpec still;
    still.raise_deg = still.forward_deg = 0.0f;
    Motion m = test::make_gesture_motion(skeleton, still);
    for (size_t f = 0; f < m.frame_count(); ++f)
      std::copy(m.frame_rotations(0).begin(), m.frame_rotations(0).end(), m.frame_rotations(f).begin());
    still_file = (dir / "still.bvh").string();
    ASSERT_TRUE(save_bvh(still_file, skeleton, m));
    db = (dir / "g.db").string();
  }

  Skeleton skeleton = test::make_arm_skeleton();
  std::filesystem::path dir;
  std::vector<std::string> files;
  std::vector<double> strokes;
  std::vector<Motion> motions;
  std::string still_file;
  std::string db;
};

TEST_F(DbCommand, ImportRefusesNoStrokeAndListShowsTheRest) {
  const CommandRun import = deixis("db import --db " + db + " --cluster wave --arm right --json " + files[0] + " " + still_file + " " + files[1], dir);
  EXPECT_EQ(import.exit_code, 1) << "one motion is refused: exit 1";
  const auto report = nlohmann::json::parse(import.out, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << import.out;
  ASSERT_EQ(report["imported"].size(), 2u);
  ASSERT_EQ(report["refused"].size(), 1u);
  EXPECT_EQ(report["refused"][0]["file"], still_file);
  EXPECT_NE(report["refused"][0]["reason"].get<std::string>().find("no movement"), std::string::npos);
  EXPECT_NE(import.err.find("still.bvh"), std::string::npos) << import.err;

  const CommandRun list = deixis("db list --db " + db + " --json", dir);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  const auto j = nlohmann::json::parse(list.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << list.out;
  ASSERT_EQ(j["clusters"].size(), 1u);
  const auto& c = j["clusters"][0];
  EXPECT_EQ(c["name"], "wave");
  EXPECT_EQ(c["gesture"], "point");
  EXPECT_EQ(c["arm"], "right");
  EXPECT_EQ(c["skeleton"], "demo_9");  // the first file's stem
  EXPECT_EQ(c["example_count"], 2);
  ASSERT_EQ(c["examples"].size(), 2u);
  auto rig = make_pointer_rig(skeleton, Arm::kRight);
  ASSERT_TRUE(rig);
  for (size_t i = 0; i < 2; ++i) {
    const auto& e = c["examples"][i];
    EXPECT_EQ(e["name"], i == 0 ? "demo_9" : "demo_14");
    const double t = e["stroke_time_s"].get<double>();
    EXPECT_NEAR(t, strokes[i], 1.0 / 30.0);
    // The stroke wrist is the FK wrist at that time (BVH is in centimetres, imported in metres).
    const glm::vec3 expected = pointing_at(skeleton, *rig, motions[i], t).wrist_position;
    ASSERT_EQ(e["stroke_wrist"].size(), 3u);
    const glm::vec3 got(e["stroke_wrist"][0].get<float>(), e["stroke_wrist"][1].get<float>(), e["stroke_wrist"][2].get<float>());
    EXPECT_LT(glm::length(got - expected), 1e-3f);
  }
  EXPECT_NEAR(c["stroke_time_s"].get<double>(), std::lround((c["examples"][0]["stroke_time_s"].get<double>() +
                                                             c["examples"][1]["stroke_time_s"].get<double>()) / 2 * 30) / 30.0, 1e-6);

  const CommandRun text = deixis("db list --db " + db, dir);
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("cluster wave"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("demo_14"), std::string::npos) << text.out;
}

TEST_F(DbCommand, ExportThenReimportKeepsTheStrokes) {
  ASSERT_EQ(deixis("db import --db " + db + " --cluster c " + files[0] + " " + files[1], dir).exit_code, 0);
  const std::string out = (dir / "exported").string();
  const CommandRun exported = deixis("db export --db " + db + " --cluster c --format bvh --out " + out, dir);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  ASSERT_TRUE(std::filesystem::exists(out + "/demo_9.bvh"));
  const std::string db2 = (dir / "g2.db").string();
  const CommandRun again = deixis("db import --db " + db2 + " --cluster c --json " + out + "/demo_9.bvh " + out + "/demo_14.bvh", dir);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto a = nlohmann::json::parse(deixis("db list --db " + db + " --json", dir).out);
  const auto b = nlohmann::json::parse(deixis("db list --db " + db2 + " --json", dir).out);
  for (size_t i = 0; i < 2; ++i)
    EXPECT_NEAR(a["clusters"][0]["examples"][i]["stroke_time_s"].get<double>(),
                b["clusters"][0]["examples"][i]["stroke_time_s"].get<double>(), 1e-3);
  const CommandRun glb = deixis("db export --db " + db + " --cluster c --aligned --out " + out, dir);
  EXPECT_EQ(glb.exit_code, 0) << glb.err;
  EXPECT_TRUE(std::filesystem::exists(out + "/demo_14.glb"));
}

TEST_F(DbCommand, BadInputsGiveOneLineAndExitOne) {
  const std::string garbage = (dir / "garbage.db").string();
  { std::ofstream(garbage) << std::string(5000, 'x'); }
  const CommandRun list = deixis("db list --db " + garbage, dir);
  EXPECT_EQ(list.exit_code, 1);
  EXPECT_NE(list.err.find(garbage), std::string::npos) << list.err;
  EXPECT_NE(list.err.find("not a gesture database"), std::string::npos) << list.err;
  EXPECT_EQ(std::count(list.err.begin(), list.err.end(), '\n'), 1) << list.err;

  const CommandRun missing = deixis("db list --db " + (dir / "nope.db").string(), dir);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.db"), std::string::npos);

  const CommandRun not_motion = deixis("db import --db " + db + " --cluster c " + garbage, dir);
  EXPECT_EQ(not_motion.exit_code, 1);
  EXPECT_NE(not_motion.err.find("garbage.db"), std::string::npos) << not_motion.err;

  const CommandRun unknown_cluster = deixis("db export --db " + db + " --cluster nope --out " + (dir / "x").string(), dir);
  EXPECT_EQ(unknown_cluster.exit_code, 1);
  EXPECT_NE(unknown_cluster.err.find("nope"), std::string::npos) << unknown_cluster.err;

  EXPECT_EQ(deixis("db import --db " + db + " --cluster c --arm middle " + files[0], dir).exit_code, 2);
  EXPECT_EQ(deixis("db import --db " + db, dir).exit_code, 2);
}

TEST_F(DbCommand, RemoveExample) {
  ASSERT_EQ(deixis("db import --db " + db + " --cluster c " + files[0] + " " + files[1], dir).exit_code, 0);
  ASSERT_EQ(deixis("db remove --db " + db + " --cluster c --example demo_9", dir).exit_code, 0);
  const auto j = nlohmann::json::parse(deixis("db list --db " + db + " --json", dir).out);
  ASSERT_EQ(j["clusters"][0]["examples"].size(), 1u);
  EXPECT_EQ(j["clusters"][0]["examples"][0]["name"], "demo_14");
  EXPECT_EQ(deixis("db remove --db " + db + " --cluster c --example demo_9", dir).exit_code, 1);
}

}  // namespace
}  // namespace dx

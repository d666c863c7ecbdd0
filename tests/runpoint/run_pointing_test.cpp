// `deixis run` with pointing (engine/app/pointing_session), run as a user would: the deixis
// binary, offscreen (no DISPLAY) or under Xvfb, reading back the --report JSON and screenshots.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "deixis/render/image.hpp"
#include "support/command.hpp"
#include "support/plugins.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

using test::run_command;

// Per test: ctest runs the tests at once, and each one plays into the frames folder.
fs::path temp_path(const std::string& name) { return test::test_temp_path("deixis_runpoint_test_", name); }

// Offscreen: 10 frames per second of scenario time, so 40 frames cover 4 s of the gesture.
std::string offscreen_run(const std::string& args) {
  return "env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(DEIXIS_BIN_DIR) + "/deixis run --size 320x240 --frames-dir " +
         temp_path("frames").string() + " " + args;
}

nlohmann::json read_report(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

glm::vec3 vec(const nlohmann::json& j) { return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>()}; }

TEST(RunPointing, TheDrawnTrainerPointsAtTheSelectedObject) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const fs::path report = temp_path("valve.json");
  fs::remove(report);
  auto result = run_command(offscreen_run("--select valve_wheel --frames 40 --hold-stroke --validation --report " +
                                          report.string()));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = read_report(report);
  ASSERT_FALSE(json.is_discarded()) << "report is JSON: " << report;
  ASSERT_EQ(json.value("status", ""), "ok") << json.dump(2);
  EXPECT_EQ(json.value("target", ""), "valve_wheel");
  EXPECT_TRUE(json["arm"] == "right" || json["arm"] == "left") << json.dump(2);
  EXPECT_LT(json["final_error_mm"].get<double>(), 1.0);
  EXPECT_GT(json["weights"].size(), 0u);
  EXPECT_EQ(json["history_error_mm"].size(), size_t(json["iterations"].get<int>()) ) << "one error per iteration";
  // Held at the stroke: the pose drawn in the last frame is the stroke posture.
  EXPECT_NEAR(json["played_s"].get<double>(), json["stroke_s"].get<double>(), 1e-9);
  // The finger ray of the drawn pose (world space) passes through the object's anchor.
  ASSERT_TRUE(json.contains("finger_ray_world")) << json.dump(2);
  const glm::vec3 origin = vec(json["finger_ray_world"]["origin"]);
  const glm::vec3 direction = glm::normalize(vec(json["finger_ray_world"]["direction"]));
  const glm::vec3 to_target = vec(json["target_world"]) - origin;
  const float along = glm::dot(to_target, direction);
  EXPECT_GT(along, 0.01f) << "the target is in front of the fingertip (it stops a few cm short)";
  EXPECT_LT(glm::length(to_target - along * direction), 0.002f) << "distance from the anchor to the drawn finger ray (m)";
}

// Distance (m) from `point` to the ray's half-line; also checks the point lies ahead of its origin.
float ray_miss_m(const glm::vec3& origin, const glm::vec3& direction, const glm::vec3& point) {
  const glm::vec3 to_point = point - origin;
  const float along = glm::dot(to_point, glm::normalize(direction));
  EXPECT_GT(along, 0.01f) << "the target is in front of the fingertip";
  return glm::length(to_point - along * glm::normalize(direction));
}

TEST(RunPointing, TheTrainerTurnsToPointAtTheExitDoorBehindIt) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const fs::path report = temp_path("exit_door.json");
  fs::remove(report);
  auto result = run_command(offscreen_run("--select exit_door --frames 40 --hold-stroke --report " + report.string()));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = read_report(report);
  ASSERT_FALSE(json.is_discarded()) << "report is JSON: " << report;
  ASSERT_EQ(json.value("status", ""), "ok") << json.dump(2);
  const float turn = json["turn_deg"].get<float>();
  EXPECT_GT(std::fabs(turn), 45.0f) << "the door is behind the trainer";
  // The drawn pose is turned (held at the stroke): the root's yaw animates, within the examples' own hip sway.
  EXPECT_NEAR(json["posed_yaw_deg"].get<float>(), turn, 10.0f) << json.dump(2);
  ASSERT_TRUE(json.contains("finger_ray_world")) << json.dump(2);
  EXPECT_LT(ray_miss_m(vec(json["finger_ray_world"]["origin"]), vec(json["finger_ray_world"]["direction"]),
                       vec(json["target_world"])),
            0.002f);
}

// `deixis point` at every selectable object of the default scenario, as a user would.
TEST(PointCommand, EveryObjectOfTheDefaultScenarioIsOk) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  std::ifstream in(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
  const nlohmann::json scenario = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(scenario.is_discarded());
  int objects = 0, turned = 0;
  for (const nlohmann::json& object : scenario["objects"]) {
    if (!object.value("selectable", true)) continue;
    const std::string name = object.value("name", "");
    auto result = test::run_deixis("point --target " + name + " --json");
    const nlohmann::json json = nlohmann::json::parse(result.output, nullptr, false);
    ASSERT_FALSE(json.is_discarded()) << name << ": " << result.output;
    EXPECT_EQ(result.exit_code, 0) << name << ": " << result.output;
    EXPECT_EQ(json.value("status", ""), "ok") << name << ": " << json.dump(2);
    EXPECT_LT(json.value("final_error_mm", 1e9), 0.5) << name;
    ++objects;
    turned += json.value("turn_deg", 0.0) != 0.0;
    if (name == "valve_wheel") {
      EXPECT_EQ(json.value("turn_deg", -1.0), 0.0) << "in front: no turn";
    }
    if (name == "exit_door" || name == "fire_extinguisher") {
      EXPECT_GT(std::fabs(json.value("turn_deg", 0.0)), 30.0) << name;
    }
  }
  EXPECT_GE(objects, 10);
  EXPECT_GE(turned, 2);
}

TEST(PointCommand, NoGestureToWriteSaysWhyAndWithTurningItIsWritten) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const fs::path glb = temp_path("exit_door.glb");
  fs::remove(glb);
  auto refused = test::run_deixis("point --target exit_door --no-turn --out " + glb.string(), true);
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("no gesture to write: insufficient_examples"), std::string::npos) << refused.output;
  EXPECT_EQ(refused.output.find("no frames"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(glb));
  auto written = test::run_deixis("point --target exit_door --out " + glb.string(), true);
  EXPECT_EQ(written.exit_code, 0) << written.output;
  EXPECT_NE(written.output.find("turned"), std::string::npos) << written.output;
  EXPECT_GT(fs::exists(glb) ? fs::file_size(glb) : 0u, 1000u);
}

TEST(RunPointing, TargetsOnBothSidesUseTheArmOnTheirSide) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  // The valve (+X) and the control panel (-X) stand on opposite sides of the trainer in the default scenario;
  // whichever arm each gets, the two must differ and both gestures must reach their targets.
  std::string arms[2];
  const char* objects[2] = {"valve_wheel", "control_panel"};
  for (int i = 0; i < 2; ++i) {
    const fs::path report = temp_path(std::string(objects[i]) + "_side.json");
    fs::remove(report);
    auto result = run_command(offscreen_run(std::string("--select ") + objects[i] + " --frames 2 --report " + report.string()));
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const nlohmann::json json = read_report(report);
    ASSERT_FALSE(json.is_discarded());
    ASSERT_EQ(json.value("status", ""), "ok") << json.dump(2);
    arms[i] = json.value("arm", "");
  }
  EXPECT_NE(arms[0], arms[1]);
}

TEST(RunPointing, PointingChangesThePicture) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const fs::path with = temp_path("with.png"), without = temp_path("without.png");
  fs::remove(with);
  fs::remove(without);
  ASSERT_EQ(run_command(offscreen_run("--select valve_wheel --frames 40 --hold-stroke --screenshot " + with.string())).exit_code, 0);
  ASSERT_EQ(run_command(offscreen_run("--select valve_wheel --frames 40 --no-pointing --screenshot " + without.string())).exit_code, 0);
  auto a = render::read_png(with.string());
  auto b = render::read_png(without.string());
  ASSERT_TRUE(a && b);
  auto diff = render::compare_images(*a, *b, 16);
  ASSERT_TRUE(diff) << diff.error().message;
  EXPECT_GT(diff->fraction(), 0.002) << "the raised arm, cone and finger ray change the frame";
}

TEST(RunPointing, NoSelectionLeavesTheTrainerAlone) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const fs::path report = temp_path("none.json");
  fs::remove(report);
  auto result = run_command(offscreen_run("--frames 2 --report " + report.string()));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = read_report(report);
  EXPECT_EQ(json.value("status", ""), "none") << json.dump(2);
  EXPECT_FALSE(json.contains("arm"));
}

TEST(RunPointing, AMissingDatabaseIsReportedAndTheViewerStillRuns) {
  const fs::path report = temp_path("nodb.json");
  fs::remove(report);
  auto result = run_command(offscreen_run("--db /nonexistent/gestures.db --select valve_wheel --frames 2 --report " +
                                          report.string()));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("pointing unavailable"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("/nonexistent/gestures.db"), std::string::npos) << result.output;
  const nlohmann::json json = read_report(report);
  EXPECT_EQ(json.value("status", ""), "unavailable") << json.dump(2);
  EXPECT_NE(json.value("reason", "").find("/nonexistent/gestures.db"), std::string::npos) << json.dump(2);
}

TEST(RunPointing, AnUnknownClusterIsReported) {
  const fs::path report = temp_path("nocluster.json");
  fs::remove(report);
  auto result = run_command(offscreen_run("--cluster no_such_cluster --select crate --frames 2 --report " + report.string()));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = read_report(report);
  EXPECT_EQ(json.value("status", ""), "unavailable") << json.dump(2);
  EXPECT_NE(json.value("reason", "").find("no_such_cluster"), std::string::npos) << json.dump(2);
}

TEST(RunPointing, WindowUnderXvfbWithThePanel) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  if (run_command("command -v xvfb-run").exit_code != 0) GTEST_SKIP() << "xvfb-run not installed";
  const fs::path report = temp_path("window.json"), shot = temp_path("window.png");
  fs::remove(report);
  fs::remove(shot);
  // 30 frames at 1/30 s: the panel is drawn every frame while the gesture plays.
  auto result = run_command("xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(DEIXIS_BIN_DIR) +
                            "/deixis run --size 640x480 --frames 30 --no-vsync --validation --select control_panel"
                            " --screenshot " + shot.string() + " --report " + report.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = read_report(report);
  EXPECT_EQ(json.value("status", ""), "ok") << json.dump(2);
  EXPECT_NEAR(json["played_s"].get<double>(), 29.0 / 30.0, 0.05) << "the motion started with the selection";
  EXPECT_TRUE(fs::exists(shot));
}

}  // namespace
}  // namespace dx

// A character's arm limits: the format (deixis/asset/arm_limits.hpp), a scenario character's
// `ik_limits`, `deixis point|run|render sequence --ik-limits FILE` reaching blend.inverse (ops::to_ik_limits,
// BlendRequest::ik_limits), and `run --demonstrate --character` accepted.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "arm_ik.hpp"
#include "deixis/asset/arm_limits.hpp"
#include "deixis/asset/scenario.hpp"
#include "deixis/ops/arm_limits.hpp"
#include "support/command.hpp"
#include "support/plugins.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

// Per test: ctest runs the tests that share helpers (run_status, render_sequence) at once.
fs::path scratch(const std::string& name) { return test::test_temp_path("deixis_arm_limits_test_", name); }

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path path = scratch(name);
  std::ofstream(path) << text;
  return path.string();
}

Result<CharacterArmLimits> parse(const std::string& text, const std::string& path = "/character/ik_limits") {
  return parse_character_arm_limits(nlohmann::json::parse(text), "a.json", path);
}

// The default scenario with the trainer named by an absolute path (the copy lives elsewhere),
// `ik_limits` on its character (null: none) and, when given, these sequences instead of its own.
std::string scenario_with_limits(const std::string& name, const nlohmann::json& ik_limits,
                                 const nlohmann::json& sequences = nullptr) {
  std::ifstream in(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
  nlohmann::json scenario = nlohmann::json::parse(in);
  scenario["character"]["model"] = std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb";
  if (!ik_limits.is_null()) scenario["character"]["ik_limits"] = ik_limits;
  if (!sequences.is_null()) scenario["sequences"] = sequences;
  return write_file(name, scenario.dump(2));
}

nlohmann::json point_json(const std::string& args) {
  auto result = test::run_deixis("point --target valve_wheel --json " + args);
  nlohmann::json json = nlohmann::json::parse(result.output, nullptr, false);
  EXPECT_FALSE(json.is_discarded()) << result.output;
  return json;
}

TEST(ArmLimitsFormat, DefaultsAreTheIkPluginsHumanoidTable) {
  const dx_ik_limits ours = ops::to_ik_limits(CharacterArmLimits{});
  const ArmLimits table = ArmLimits::humanoid();
  EXPECT_EQ(ours.struct_size, sizeof(dx_ik_limits));
  EXPECT_EQ(ours.enabled, 1u);
  const float expected[] = {table.shoulder_swing_max_deg, table.shoulder_swing_forward_deg, table.shoulder_swing_up_deg,
                            table.shoulder_twist_min_deg, table.shoulder_twist_max_deg,     table.elbow_flexion_min_deg,
                            table.elbow_flexion_max_deg,  table.wrist_swing_max_deg,        table.wrist_twist_min_deg,
                            table.wrist_twist_max_deg};
  const float got[] = {ours.shoulder_swing_max_deg, ours.shoulder_swing_forward_deg, ours.shoulder_swing_up_deg,
                       ours.shoulder_twist_min_deg, ours.shoulder_twist_max_deg,     ours.elbow_flexion_min_deg,
                       ours.elbow_flexion_max_deg,  ours.wrist_swing_max_deg,        ours.wrist_twist_min_deg,
                       ours.wrist_twist_max_deg};
  for (size_t i = 0; i < std::size(got); ++i) EXPECT_EQ(got[i], expected[i]) << "field " << i;
  EXPECT_FALSE(ops::to_ik_limits(std::optional<CharacterArmLimits>()).has_value());  // none: blend.inverse's table
}

TEST(ArmLimitsFormat, OverridesKeepTheRestOfTheTableAndRoundTrip) {
  auto limits = parse(R"({"wrist_twist_min_deg": -45.5, "elbow_flexion_max_deg": 20, "enabled": false})");
  ASSERT_TRUE(limits.ok()) << limits.error().message;
  EXPECT_FALSE(limits->enabled);
  EXPECT_EQ(limits->elbow_flexion_max_deg, 20.0f);
  EXPECT_EQ(limits->wrist_twist_min_deg, -45.5f);
  EXPECT_EQ(limits->shoulder_swing_max_deg, CharacterArmLimits{}.shoulder_swing_max_deg);
  EXPECT_EQ(ops::to_ik_limits(*limits).enabled, 0u);
  // Saving writes exactly the given fields (table order), and reading them back is the same value.
  const nlohmann::ordered_json saved = character_arm_limits_json(*limits);
  EXPECT_EQ(saved.dump(), R"({"enabled":false,"elbow_flexion_max_deg":20.0,"wrist_twist_min_deg":-45.5})");
  auto again = parse(saved.dump());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, *limits);
  EXPECT_EQ(character_arm_limits_json(*parse("{}")).dump(), "{}");
}

TEST(ArmLimitsFormat, BadValuesNameTheJsonPath) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"elbow_max": 20})", "a.json: /character/ik_limits/elbow_max: unknown key"},
      {R"({"elbow_flexion_max_deg": "20"})", "a.json: /character/ik_limits/elbow_flexion_max_deg: expected a number"},
      {R"({"elbow_flexion_max_deg": 200})", "/character/ik_limits/elbow_flexion_max_deg: expected a number of degrees in [0, 180]"},
      {R"({"shoulder_swing_up_deg": -91})", "/character/ik_limits/shoulder_swing_up_deg: expected a number of degrees in [-90, 90]"},
      {R"({"enabled": 1})", "/character/ik_limits/enabled: expected true or false"},
      // Merged with the table: a minimum above the table's maximum empties the range.
      {R"({"wrist_twist_min_deg": 120})", "/character/ik_limits/wrist_twist_min_deg: the range is empty"},
      {R"({"elbow_flexion_min_deg": 30, "elbow_flexion_max_deg": 10})", "/character/ik_limits/elbow_flexion_max_deg: the range is empty"},
      {"[1, 2]", "a.json: /character/ik_limits: expected an object"},
  };
  for (const auto& [text, expected] : cases) {
    auto limits = parse(text);
    ASSERT_FALSE(limits.ok()) << text;
    EXPECT_NE(limits.error().message.find(expected), std::string::npos) << text << " -> " << limits.error().message;
  }
}

TEST(ScenarioIkLimits, LoadSaveRoundTripAndStrictErrors) {
  const std::string path = scenario_with_limits("round_trip.json", {{"elbow_flexion_max_deg", 12.5}});
  auto scenario = load_scenario(path);
  ASSERT_TRUE(scenario.ok()) << scenario.error().message;
  ASSERT_TRUE(scenario->character.ik_limits.has_value());
  EXPECT_EQ(scenario->character.ik_limits->elbow_flexion_max_deg, 12.5f);
  auto reloaded = parse_scenario(scenario_to_json(*scenario), path);
  ASSERT_TRUE(reloaded.ok()) << reloaded.error().message;
  EXPECT_EQ(*reloaded, *scenario);
  const nlohmann::json saved = nlohmann::json::parse(scenario_to_json(*scenario));
  EXPECT_EQ(saved["character"]["ik_limits"], nlohmann::json::parse(R"({"elbow_flexion_max_deg": 12.5})")) << saved.dump(2);
  // Without the key: none, and none is written back.
  auto plain = load_scenario(scenario_with_limits("plain.json", nullptr));
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->character.ik_limits.has_value());
  EXPECT_EQ(scenario_to_json(*plain).find("ik_limits"), std::string::npos);
  // `deixis scenario validate` names the file and the field.
  const std::string bad = scenario_with_limits("bad.json", {{"elbow_flexion_max_deg", -3}});
  auto validate = test::run_deixis("scenario validate " + bad, true);
  EXPECT_EQ(validate.exit_code, 1) << validate.output;
  EXPECT_NE(validate.output.find(bad + ": /character/ik_limits/elbow_flexion_max_deg: expected a number of degrees"),
            std::string::npos)
      << validate.output;
}

// The default scenario's valve_wheel is ok with the humanoid table; an elbow that cannot bend
// past 5 degrees cannot reach it, the reason names that limit (so the author knows what to
// change; ik.arm widens it to the blend's own bend, and says so), and the JSON says which limits
// the character had.
TEST(PointIkLimits, AStiffElbowMakesTheTargetUnreachable) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  DEIXIS_REQUIRE_PLUGIN("ik");
  const nlohmann::json table = point_json("");
  ASSERT_EQ(table["status"], "ok") << table.dump(2);
  EXPECT_TRUE(table["character"]["ik_limits"].is_null());
  const std::string stiff = write_file("stiff_elbow.json", R"({"elbow_flexion_max_deg": 5})");
  const nlohmann::json flag = point_json("--ik-limits " + stiff);
  EXPECT_EQ(flag["status"], "unreachable") << flag.dump(2);
  EXPECT_GT(flag["final_error_mm"].get<double>(), 1.0);
  const std::string reason = flag.value("reason", "");
  EXPECT_NE(reason.find("; elbow flexion limited to "), std::string::npos) << reason;
  EXPECT_NE(reason.find(" deg (elbow_flexion_max_deg 5, widened to the blend's own), the goal needs "), std::string::npos)
      << reason;
  EXPECT_EQ(flag["character"]["ik_limits"], nlohmann::json::parse(R"({"elbow_flexion_max_deg": 5.0})"));

  // The same limits on the scenario's character; --character (another character) leaves them behind.
  const std::string scenario = scenario_with_limits("stiff_scenario.json", {{"elbow_flexion_max_deg", 5}});
  const nlohmann::json from_scenario = point_json("--scenario " + scenario);
  EXPECT_EQ(from_scenario["status"], "unreachable") << from_scenario.dump(2);
  EXPECT_EQ(from_scenario["final_error_mm"], flag["final_error_mm"]);
  EXPECT_EQ(from_scenario["reason"], flag["reason"]);
  const nlohmann::json other = point_json("--scenario " + scenario + " --character content/characters/trainer.glb");
  EXPECT_EQ(other["status"], "ok") << other.dump(2);
  EXPECT_TRUE(other["character"]["ik_limits"].is_null());
}

// A limit the blend's own bend lies inside is named with its own value; the bend the goal needs
// is more than the limit (the unlimited solve's), and no limit is blamed where none stops the arm.
TEST(PointIkLimits, TheUnreachableReasonNamesTheElbowLimitAndWhatTheGoalNeeds) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  DEIXIS_REQUIRE_PLUGIN("ik");
  const std::string limit = write_file("elbow_30.json", R"({"elbow_flexion_max_deg": 30})");
  const nlohmann::json limited = point_json("--ik-limits " + limit);
  ASSERT_EQ(limited["status"], "unreachable") << limited.dump(2);
  const std::string reason = limited.value("reason", "");
  const std::string named = "; elbow flexion limited to 30 deg (elbow_flexion_max_deg), the goal needs ";
  const size_t at = reason.find(named);
  ASSERT_NE(at, std::string::npos) << reason;
  EXPECT_GT(std::stod(reason.substr(at + named.size())), 30.0) << reason;
  const nlohmann::json table = point_json("--ik-limits " + write_file("elbow_table.json", "{}"));
  EXPECT_EQ(table["status"], "ok") << table.dump(2);
  EXPECT_EQ(table.value("reason", "").find("limited to"), std::string::npos) << table.dump(2);
}

TEST(PointIkLimits, ABadFileIsAnErrorNamingTheFileAndField) {
  const std::string bad = write_file("bad_limits.json", R"({"elbow_flexion_max_deg": "stiff"})");
  auto result = test::run_deixis("point --target valve_wheel --ik-limits " + bad, true);
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("--ik-limits " + bad + ": /elbow_flexion_max_deg: expected a number"), std::string::npos)
      << result.output;
  const std::string missing = scratch("no_such_limits.json").string();
  result = test::run_deixis("point --target valve_wheel --ik-limits " + missing, true);
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find(missing + ": no such file"), std::string::npos) << result.output;
}

// The run report's status, and the limits it says the character pointed with.
std::pair<std::string, nlohmann::json> run_status(const std::string& args) {
  const fs::path report = scratch("run_report.json");
  fs::remove(report);
  auto run = test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(DEIXIS_BIN_DIR) +
                               "/deixis run --size 160x120 --frames 2 --frames-dir - --select valve_wheel --report " +
                               report.string() + " " + args);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(report);
  const nlohmann::json json = nlohmann::json::parse(in, nullptr, false);
  if (json.is_discarded()) return {"no report", nullptr};
  return {json.value("status", "no status"), json.contains("character") ? json["character"]["ik_limits"] : "no character"};
}

// `deixis run` points with the scenario character's limits, and --ik-limits replaces them.
TEST(RunIkLimits, TheCharactersLimitsReachPointing) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  DEIXIS_REQUIRE_PLUGIN("ik");
  const std::string scenario = scenario_with_limits("run_stiff.json", {{"elbow_flexion_max_deg", 5}});
  const auto stiff = run_status("--scenario " + scenario);
  EXPECT_EQ(stiff.first, "unreachable");
  EXPECT_EQ(stiff.second, nlohmann::json::parse(R"({"elbow_flexion_max_deg": 5.0})"));
  const std::string table = write_file("table.json", "{}");
  const auto replaced = run_status("--scenario " + scenario + " --ik-limits " + table);
  EXPECT_EQ(replaced.first, "ok");
  EXPECT_EQ(replaced.second, nlohmann::json::object());
}

// Limits for a trainer that never points would be read by nothing: refused, not ignored.
TEST(RunIkLimits, WithoutPointingIsAUsageError) {
  const std::string table = write_file("unused.json", "{}");
  auto run = test::run_deixis("run --offscreen --frames 1 --no-pointing --ik-limits " + table, true);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--ik-limits excludes --no-pointing"), std::string::npos) << run.output;
}

// `render sequence` of one step pointing at valve_wheel, in a scenario whose trainer has a stiff
// elbow: the step's solve is unreachable, so the render fails naming the step; --ik-limits
// replaces the scenario's limits, --character leaves them behind; a bad file is an error naming it.
struct RenderedSequence {
  test::CommandResult run;
  nlohmann::json summary;  // summary.json, null when none was written
};

RenderedSequence render_sequence(const std::string& scenario, const std::string& args) {
  const fs::path out = scratch("sequence_out");
  fs::remove_all(out);
  RenderedSequence r;
  r.run = test::run_deixis("render sequence --size 64x48 --fps 2 --sequence one --scenario " + scenario + " --out " +
                               out.string() + " " + args, true);
  std::ifstream in(out / "summary.json");
  if (in) r.summary = nlohmann::json::parse(in, nullptr, false);
  return r;
}

std::string stiff_sequence_scenario() {
  return scenario_with_limits("sequence_stiff.json", {{"elbow_flexion_max_deg", 5}},
                              nlohmann::json::parse(R"([{"name": "one", "steps": [{"type": "point", "object": "valve_wheel"}]}])"));
}

TEST(RenderSequenceIkLimits, TheScenarioCharactersLimitsAndTheFlag) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  DEIXIS_REQUIRE_PLUGIN("ik");
  const std::string scenario = stiff_sequence_scenario();
  const RenderedSequence stiff = render_sequence(scenario, "");
  EXPECT_EQ(stiff.run.exit_code, 1) << stiff.run.output;
  EXPECT_NE(stiff.run.output.find("step 0 (point valve_wheel): unreachable"), std::string::npos) << stiff.run.output;
  EXPECT_NE(stiff.run.output.find("elbow flexion limited to"), std::string::npos) << "names the limit: " << stiff.run.output;

  const std::string table = write_file("sequence_table.json", "{}");
  const RenderedSequence replaced = render_sequence(scenario, "--ik-limits " + table);
  ASSERT_EQ(replaced.run.exit_code, 0) << replaced.run.output;
  ASSERT_TRUE(replaced.summary.is_object()) << replaced.run.output;
  EXPECT_EQ(replaced.summary["steps"][0]["status"], "ok") << replaced.summary.dump(2);
  EXPECT_EQ(replaced.summary["character"]["ik_limits"], nlohmann::json::object()) << replaced.summary.dump(2);

  const RenderedSequence other = render_sequence(scenario, "--character content/characters/trainer.glb");
  ASSERT_EQ(other.run.exit_code, 0) << other.run.output;
  ASSERT_TRUE(other.summary.is_object()) << other.run.output;
  EXPECT_TRUE(other.summary["character"]["ik_limits"].is_null()) << other.summary.dump(2);
}

TEST(RenderSequenceIkLimits, ABadFileIsAnErrorNamingTheFileAndField) {
  const std::string bad = write_file("sequence_bad_limits.json", R"({"wrist_twist_min_deg": 120})");
  const RenderedSequence r = render_sequence(stiff_sequence_scenario(), "--ik-limits " + bad);
  EXPECT_EQ(r.run.exit_code, 1) << r.run.output;
  EXPECT_NE(r.run.output.find("--ik-limits " + bad + ": /wrist_twist_min_deg: the range is empty"), std::string::npos)
      << r.run.output;
  EXPECT_TRUE(r.summary.is_null()) << "nothing is rendered with bad limits";
}

// --demonstrate takes --character (a take on another character is retargeted back to the
// trainer's skeleton: tests/retarget); the trainer named explicitly is the trainer.
TEST(RunDemonstrate, CharacterIsAccepted) {
  auto run = test::run_deixis("run --offscreen --frames 1 --frames-dir - --demonstrate --db " +
                              (fs::path(DEIXIS_TEST_BINARY_DIR) / "arm_limits_demonstrate.db").string() +
                              " --character content/characters/trainer.glb", true);
  EXPECT_EQ(run.exit_code, 0) << run.output;
}

}  // namespace
}  // namespace dx

// `deixis run` as a script runs it: offscreen, devices on the command line, the --report JSON.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "runtime_test_util.hpp"
#include "support/command.hpp"

namespace {

namespace fs = std::filesystem;

using dx::test::run_command;

fs::path temp_path(const std::string& name) { return dx::test::temp_path("deixis_run_cli_test_", name); }

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Offscreen, virtual time, no frames written, a small view.
std::string run(const std::string& args) {
  return std::string(DEIXIS_BIN_DIR) + "/deixis run --offscreen --size 96x72 --no-msaa --frames-dir - --no-pointing " + args;
}

TEST(RunCli, VirtualRunsGiveByteIdenticalReports) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const fs::path a = temp_path("a.json"), b = temp_path("b.json");
  const std::string args = "--frames 6 --clock virtual --device 'sim_device clock=virtual seed=4' --report ";
  auto first = run_command(run(args + a.string()));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  auto second = run_command(run(args + b.string()));
  ASSERT_EQ(second.exit_code, 0) << second.output;
  const std::string text = read_file(a);
  EXPECT_EQ(text, read_file(b));
  const auto json = nlohmann::json::parse(text);
  ASSERT_EQ(json["devices"].size(), 1u) << text;
  const auto& device = json["devices"][0];
  for (const char* key : {"name", "status", "reason", "samples", "dropped"}) EXPECT_TRUE(device.contains(key)) << key;
  EXPECT_EQ(device["status"], "streaming");
  EXPECT_GT(device["samples"].get<int>(), 100);
  ASSERT_FALSE(json["systems"].empty());
  for (const auto& system : json["systems"]) {
    for (const char* key : {"phase", "name", "ms_median"}) EXPECT_TRUE(system.contains(key)) << key;
    EXPECT_TRUE(system["ms_median"].is_null()) << "virtual-time reports leave measured timings out";
  }
}

TEST(RunCli, TimingsAreMeasuredWhenAskedFor) {
  const fs::path report = temp_path("timings.json");
  auto result = run_command(run("--frames 3 --clock virtual --timings --report " + report.string()));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto json = nlohmann::json::parse(read_file(report));
  bool found_draw = false;
  for (const auto& system : json["systems"]) {
    ASSERT_TRUE(system["ms_median"].is_number()) << system.dump();
    if (system["name"] == "draw") {
      found_draw = true;
      EXPECT_EQ(system["phase"], "present");
      EXPECT_GT(system["ms_median"].get<double>(), 0.0);
    }
  }
  EXPECT_TRUE(found_draw) << json.dump(2);
}

TEST(RunCli, MissingDevicePluginIsReportedAndTheRunGoesOn) {
  const fs::path report = temp_path("missing.json");
  auto result = run_command(run("--frames 3 --device 'no_such_device port=/dev/null' --report " + report.string()));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("no_such_device"), std::string::npos) << result.output;
  const auto json = nlohmann::json::parse(read_file(report));
  EXPECT_EQ(json["frames"], 3);
  ASSERT_EQ(json["devices"].size(), 1u);
  EXPECT_EQ(json["devices"][0]["status"], "failed");
  EXPECT_NE(json["devices"][0]["reason"].get<std::string>().find("not found"), std::string::npos) << json.dump(2);
}

TEST(RunCli, ReplaceDeviceMidRun) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const fs::path report = temp_path("replace.json");
  auto result = run_command(run("--frames 6 --clock virtual --device 'sim_device clock=virtual' "
                                "--replace-device '3 sim_device clock=virtual seed=2' --report " + report.string()));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto json = nlohmann::json::parse(read_file(report));
  ASSERT_EQ(json["devices"].size(), 1u);
  EXPECT_EQ(json["devices"][0]["spec"], "sim_device clock=virtual seed=2");
  EXPECT_EQ(json["devices"][0]["status"], "streaming");
}

TEST(RunCli, BadDeviceOptionsAreUsageErrors) {
  auto empty = run_command(run("--frames 1 --device ''"));
  EXPECT_EQ(empty.exit_code, 2) << empty.output;
  EXPECT_NE(empty.output.find("--device"), std::string::npos) << empty.output;
  auto frame = run_command(run("--frames 1 --replace-device 'soon sim_device'"));
  EXPECT_EQ(frame.exit_code, 2) << frame.output;
  EXPECT_NE(frame.output.find("FRAME"), std::string::npos) << frame.output;
  auto clock = run_command(run("--frames 1 --clock sundial"));
  EXPECT_EQ(clock.exit_code, 2) << clock.output;
}

}  // namespace

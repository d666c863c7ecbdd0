// `deixis devices` and `deixis devices probe` through the built binary: JSON keys, statuses,
// reasons and exit codes, with sim_device and the broken fixtures.
#include <map>
#include <string>

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/command.hpp"
#include "support/plugins.hpp"

namespace {

using dx::test::CommandResult;
using dx::test::run_deixis;

const std::string kFixtures = std::string("--plugin-path ") + DEIXIS_PLUGIN_FIXTURE_DIR + " ";

nlohmann::json parse(const CommandResult& run) {
  nlohmann::json document = nlohmann::json::parse(run.output, nullptr, false);
  EXPECT_FALSE(document.is_discarded()) << "not JSON: " << run.output;
  return document;
}

TEST(DevicesCommand, ListsDevicePluginsWithTheirConfigKeys) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const CommandResult run = run_deixis(kFixtures + "devices --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json document = parse(run);
  nlohmann::json sim, v1;
  for (const auto& plugin : document.at("plugins")) {
    for (const char* key : {"name", "version", "abi", "path", "config_keys"}) EXPECT_TRUE(plugin.contains(key)) << key;
    EXPECT_NE(plugin["name"], "fixture_good_animation") << "device plugins only";
    if (plugin["name"] == "sim_device") sim = plugin;
    if (plugin["name"] == "fixture_v1_device") v1 = plugin;
  }
  ASSERT_FALSE(sim.is_null()) << run.output;
  EXPECT_EQ(sim["abi"], 2);
  std::map<std::string, nlohmann::json> keys;
  for (const auto& key : sim["config_keys"]) keys[key.at("name")] = key;
  for (const char* name : {"rate", "seed", "clock", "frames", "fail_after", "imu", "nunchuk_after", "present_file"}) {
    ASSERT_TRUE(keys.count(name)) << name;
    EXPECT_FALSE(keys[name].at("description").get<std::string>().empty()) << name;
  }
  EXPECT_EQ(keys["rate"]["type"], "float");
  EXPECT_EQ(keys["rate"]["default"], "120");
  EXPECT_EQ(keys["clock"]["type"], "monotonic|virtual");
  ASSERT_FALSE(v1.is_null());
  EXPECT_EQ(v1["abi"], 1);
  EXPECT_TRUE(v1["config_keys"].empty());
}

TEST(DevicesCommand, ProbeStreamsSimDevice) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const CommandResult run = run_deixis("devices probe \"sim_device rate=200\" --seconds 1.2 --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json probe = parse(run);
  for (const char* key : {"device", "status", "reason", "channels", "samples", "rate_hz", "dropped", "errors"}) {
    EXPECT_TRUE(probe.contains(key)) << key << " in " << run.output;
  }
  EXPECT_EQ(probe["device"], "sim_device");
  EXPECT_EQ(probe["status"], "streaming");
  ASSERT_EQ(probe["channels"].size(), 7u);
  EXPECT_EQ(probe["channels"][0]["name"], "spine");
  EXPECT_EQ(probe["channels"][0]["type"], "orientation");
  EXPECT_EQ(probe["channels"][0]["rate_hz"], 200.0);
  EXPECT_GT(probe["samples"].get<int>(), 200 * 6 / 2);
  EXPECT_NEAR(probe["rate_hz"].get<double>(), 200.0, 40.0);
  EXPECT_EQ(probe["errors"], 0);
}

TEST(DevicesCommand, ProbeOfAMissingPluginExitsOneNamingIt) {
  const CommandResult run = run_deixis("devices probe \"wiimote_nope led=1\" --seconds 0.1 --json");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  const nlohmann::json probe = parse(run);
  EXPECT_EQ(probe["status"], "failed");
  EXPECT_NE(probe["reason"].get<std::string>().find("device plugin 'wiimote_nope' not found (searched: "),
            std::string::npos)
      << probe["reason"];
}

TEST(DevicesCommand, ProbeOfAThrowingOpenExitsOneAndSaysSo) {
  const CommandResult run = run_deixis(kFixtures + "devices probe fixture_throws_in_open --seconds 0.6 --json");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  const nlohmann::json probe = parse(run);
  EXPECT_EQ(probe["status"], "reopening");
  EXPECT_NE(probe["reason"].get<std::string>().find("open threw an exception"), std::string::npos) << probe["reason"];
  EXPECT_GE(probe["errors"].get<int>(), 2) << "retried with back-off";
}

TEST(DevicesCommand, ProbeOfGarbageReadsExitsOneWithTheReason) {
  const CommandResult run = run_deixis(kFixtures + "devices probe fixture_garbage_read --seconds 0.3 --json");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  const nlohmann::json probe = parse(run);
  EXPECT_EQ(probe["status"], "connecting");
  EXPECT_EQ(probe["samples"], 0);
  EXPECT_GT(probe["errors"].get<int>(), 0);
  EXPECT_NE(probe["reason"].get<std::string>().find("channel 42 out of range"), std::string::npos) << probe["reason"];
}

TEST(DevicesCommand, ProbeOfAnUnpluggedDeviceReportsTheLoss) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const CommandResult run = run_deixis("devices probe \"sim_device rate=100 fail_after=20\" --seconds 0.5 --json");
  EXPECT_EQ(run.exit_code, 0) << "it did stream before the unplug: " << run.output;
  const nlohmann::json probe = parse(run);
  EXPECT_GE(probe["errors"].get<int>(), 1);
  EXPECT_NE(probe["last_error"].get<std::string>().find("simulated unplug after 20 frames"), std::string::npos)
      << run.output;
}

TEST(DevicesCommand, BadUsageExitsTwo) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  EXPECT_EQ(run_deixis("devices probe").exit_code, 2);
  EXPECT_EQ(run_deixis("devices probe \"sim_device\" --seconds -1").exit_code, 2);
  EXPECT_EQ(run_deixis("devices probe \"rate=1\"").exit_code, 2);
  EXPECT_EQ(run_deixis("devices --bogus").exit_code, 2);
}

}  // namespace

// Runs the built `deixis plugins` against the fixture folder and checks its JSON and exit codes.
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

std::map<std::string, nlohmann::json> by_name(const nlohmann::json& document) {
  std::map<std::string, nlohmann::json> plugins;
  for (const auto& plugin : document.at("plugins")) plugins[plugin.at("name").get<std::string>()] = plugin;
  return plugins;
}

TEST(PluginsCommand, JsonListsGoodAndBrokenPluginsWithReasons) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const CommandResult run = run_deixis(std::string("--plugin-path ") + DEIXIS_PLUGIN_FIXTURE_DIR + " plugins --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json document = nlohmann::json::parse(run.output, nullptr, false);
  ASSERT_FALSE(document.is_discarded()) << "not JSON: " << run.output;
  ASSERT_TRUE(document.contains("plugins"));
  for (const auto& plugin : document["plugins"]) {
    for (const char* key : {"name", "kind", "version", "abi", "path", "status", "reason"}) {
      EXPECT_TRUE(plugin.contains(key)) << key << " missing in " << plugin.dump();
    }
    const std::string status = plugin["status"];
    EXPECT_TRUE(status == "ok" || status == "failed") << status;
    EXPECT_EQ(status == "ok", plugin["reason"].get<std::string>().empty()) << plugin.dump();
  }
  const auto plugins = by_name(document);

  // The built-in default folder next to the binary holds sim_device.
  ASSERT_TRUE(plugins.count("sim_device")) << run.output;
  EXPECT_EQ(plugins.at("sim_device")["kind"], "device");
  EXPECT_EQ(plugins.at("sim_device")["status"], "ok");
  EXPECT_EQ(plugins.at("sim_device")["abi"], 2);

  ASSERT_TRUE(plugins.count("fixture_good_animation"));
  EXPECT_EQ(plugins.at("fixture_good_animation")["kind"], "animation");
  EXPECT_EQ(plugins.at("fixture_good_animation")["version"], "0.3.1");
  EXPECT_EQ(plugins.at("fixture_good_animation")["status"], "ok");
  ASSERT_TRUE(plugins.count("fixture_good_device"));
  EXPECT_EQ(plugins.at("fixture_good_device")["kind"], "device");
  ASSERT_TRUE(plugins.count("fixture_host_checks"));
  EXPECT_EQ(plugins.at("fixture_host_checks")["status"], "ok") << plugins.at("fixture_host_checks")["reason"];
  ASSERT_TRUE(plugins.count("fixture_dup_a"));
  EXPECT_EQ(plugins.at("fixture_dup_a")["status"], "ok");

  const std::map<std::string, std::string> failures = {
      {"fixture_no_entry", "no entry point dx_plugin_negotiate"},
      {"fixture_abi_mismatch", "ABI version mismatch"},
      {"fixture_abi_liar", "ABI version mismatch"},
      {"fixture_init_fails", "calibration table missing"},
      {"fixture_dup_b", "operation 'fixture.shared' is already registered by plugin 'fixture_dup_a'"},
      {"fixture_small_struct", "struct_size 8"},
      {"fixture_unresolved", "dx_fixture_symbol_nobody_defines"},
      {"fixture_not_elf", "cannot load"},
  };
  for (const auto& [name, reason] : failures) {
    ASSERT_TRUE(plugins.count(name)) << name << " not listed";
    EXPECT_EQ(plugins.at(name)["status"], "failed") << name;
    EXPECT_NE(plugins.at(name)["reason"].get<std::string>().find(reason), std::string::npos)
        << name << ": " << plugins.at(name)["reason"];
    EXPECT_NE(plugins.at(name)["path"].get<std::string>().find(DEIXIS_PLUGIN_FIXTURE_DIR), std::string::npos);
  }
}

TEST(PluginsCommand, TableNamesFailedPluginAndReason) {
  const CommandResult run = run_deixis(std::string("--plugin-path ") + DEIXIS_PLUGIN_FIXTURE_DIR + " plugins");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("fixture_init_fails"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("init failed: calibration table missing"), std::string::npos) << run.output;
}

TEST(PluginsCommand, UnreadablePluginPathExitsOneNamingTheFolder) {
  const CommandResult run = run_deixis("--plugin-path /nonexistent/deixis-plugins plugins --json", true);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("/nonexistent/deixis-plugins"), std::string::npos) << run.output;
}

TEST(PluginsCommand, BadUsageExitsTwo) {
  EXPECT_EQ(run_deixis("plugins --no-such-flag").exit_code, 2);
}

}  // namespace

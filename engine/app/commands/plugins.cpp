// `deixis plugins [--json]`: every plugin found on the plugin path, with its kind, version,
// ABI version, status and the reason when it failed. Exit 0 even when some plugin failed
// (it is listed as failed), 1 when the plugin path cannot be read, 2 for bad usage.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "deixis/app/command.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::app {
namespace {

struct PluginsOptions {
  bool json = false;
};

nlohmann::ordered_json to_json(const std::vector<PluginRecord>& records) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& record : records) {
    list.push_back({{"name", record.name},
                    {"kind", record.kind},
                    {"version", record.version},
                    {"abi", record.abi},
                    {"path", record.path},
                    {"status", to_string(record.status)},
                    {"reason", record.reason}});
  }
  return nlohmann::ordered_json{{"plugins", list}};
}

void print_table(const std::vector<PluginRecord>& records) {
  if (records.empty()) {
    std::printf("no plugins found\n");
    return;
  }
  std::printf("%-24s %-10s %-10s %-4s %-7s %s\n", "NAME", "KIND", "VERSION", "ABI", "STATUS", "PATH / REASON");
  for (const auto& record : records) {
    std::printf("%-24s %-10s %-10s %-4u %-7s %s\n", record.name.c_str(),
                record.kind.empty() ? "-" : record.kind.c_str(),
                record.version.empty() ? "-" : record.version.c_str(), record.abi,
                to_string(record.status), record.path.c_str());
    if (record.status != PluginStatus::Ok) std::printf("%-24s reason: %s\n", "", record.reason.c_str());
  }
}

int run_plugins(const PluginsOptions& options, const AppContext& context) {
  PluginHostOptions host_options = PluginHostOptions::from(context.executable_dir, context.options.plugin_paths);
  // The listing shows every failure with its reason, so the warnings would only repeat it.
  host_options.on_error = [](const std::string&) {};
  PluginHost host(std::move(host_options));
  if (Status status = host.load_all(); !status) {
    print_error(status.message());
    return kExitFailed;
  }
  const std::vector<PluginRecord> records = host.plugins();
  if (options.json) {
    std::printf("%s\n", to_json(records).dump(2).c_str());
  } else {
    print_table(records);
  }
  return kExitOk;
}

void setup_plugins(CLI::App& root, AppContext& context) {
  auto options = std::make_shared<PluginsOptions>();
  CLI::App* command = root.add_subcommand("plugins", "List the plugins found on the plugin path, with their status");
  command->add_flag("--json", options->json, "Print JSON: {\"plugins\": [{name, kind, version, abi, path, status, reason}]}");
  command->callback([options, &context] { context.exit_code = run_plugins(*options, context); });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(plugins, dx::app::setup_plugins);

// `deixis devices [--json]`: the device plugins found, with the config keys each describes.
// `deixis devices probe "NAME config" [--seconds S] [--json]`: opens the device through the
// DeviceManager (watchdog and reopen included), streams for S seconds and reports what came.
// Exit codes: 0 ok, 1 failed (plugin path unreadable; probe never reached streaming), 2 usage.
// JSON keys: docs/devices.md.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "deixis/app/command.hpp"
#include "deixis/device/device_manager.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::app {
namespace {

using Json = nlohmann::ordered_json;

struct DevicesOptions {
  bool json = false;
  std::string spec;
  double seconds = 2.0;
  bool probe_json = false;
};

PluginHost make_host(const AppContext& context) {
  PluginHostOptions options = PluginHostOptions::from(context.executable_dir, context.options.plugin_paths);
  options.on_error = [](const std::string& line) { spdlog::debug("{}", line); };  // `deixis plugins` lists them
  return PluginHost(std::move(options));
}

Json config_keys_json(const PluginRecord& record) {
  Json keys = Json::array();
  for (const auto& key : record.config_keys) {
    keys.push_back({{"name", key.name}, {"type", key.type}, {"default", key.default_value}, {"description", key.description}});
  }
  return keys;
}

void print_plugins_table(const std::vector<const PluginRecord*>& plugins) {
  if (plugins.empty()) std::printf("no device plugins found\n");
  for (const PluginRecord* record : plugins) {
    std::printf("%s %s (ABI %u) %s\n", record->name.c_str(), record->version.c_str(), record->abi, record->path.c_str());
    if (record->config_keys.empty()) std::printf("  (describes no config keys)\n");
    for (const auto& key : record->config_keys) {
      std::printf("  %-16s %-18s default %-10s %s\n", key.name.c_str(), key.type.c_str(),
                  key.default_value.empty() ? "-" : key.default_value.c_str(), key.description.c_str());
    }
  }
}

int run_list(const DevicesOptions& options, const AppContext& context) {
  PluginHost host = make_host(context);
  if (Status status = host.load_all(); !status) {
    print_error(status.message());
    return kExitFailed;
  }
  std::vector<PluginRecord> records = host.plugins();
  std::vector<const PluginRecord*> devices;
  for (const auto& record : records) {
    if (record.status == PluginStatus::Ok && record.kind == "device") devices.push_back(&record);
  }
  if (!options.json) {
    print_plugins_table(devices);
    return kExitOk;
  }
  Json list = Json::array();
  for (const PluginRecord* record : devices) {
    list.push_back({{"name", record->name},
                    {"version", record->version},
                    {"abi", record->abi},
                    {"path", record->path},
                    {"config_keys", config_keys_json(*record)}});
  }
  std::printf("%s\n", Json{{"plugins", list}}.dump(2).c_str());
  return kExitOk;
}

uint64_t monotonic_now_ns() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::steady_clock::now().time_since_epoch())
                                   .count());
}

Json probe_json(const DeviceSnapshot& s) {
  Json channels = Json::array();
  for (const auto& c : s.channels) channels.push_back({{"name", c.name}, {"type", to_string(c.type)}, {"rate_hz", c.rate_hz}});
  return {{"device", s.name},
          {"status", to_string(s.status)},
          {"reason", s.reason},
          {"channels", channels},
          {"samples", s.samples},
          {"rate_hz", s.rate_hz},
          {"dropped", s.dropped + s.driver_dropped},
          {"errors", s.errors + s.driver_errors},
          {"driver_errors", s.driver_errors},
          {"driver_dropped", s.driver_dropped},
          {"reopens", s.reopens},
          {"last_error", s.last_error},
          {"reader_priority", s.driver_priority},
          {"opening", s.opening}};
}

void print_probe_text(const DeviceSnapshot& s) {
  std::printf("device %s: %s%s%s\n", s.name.c_str(), to_string(s.status), s.reason.empty() ? "" : ": ", s.reason.c_str());
  for (const auto& c : s.channels) std::printf("  channel %-20s %-14s %g Hz\n", c.name, to_string(c.type), c.rate_hz);
  std::printf("samples %llu, %.1f frames/s, dropped %llu, errors %llu (malformed input %llu), reopens %llu\n",
              static_cast<unsigned long long>(s.samples), s.rate_hz,
              static_cast<unsigned long long>(s.dropped + s.driver_dropped),
              static_cast<unsigned long long>(s.errors + s.driver_errors),
              static_cast<unsigned long long>(s.driver_errors), static_cast<unsigned long long>(s.reopens));
  if (!s.last_error.empty()) std::printf("last error: %s\n", s.last_error.c_str());
  if (!s.driver_priority.empty()) std::printf("reader thread: %s\n", s.driver_priority.c_str());
}

// Polls at about 200 Hz on the monotonic clock; progress on stderr only for a person watching.
int run_probe(const DevicesOptions& options, const AppContext& context) {
  Result<DeviceSpec> spec = DeviceSpec::parse(options.spec);
  if (!spec) {
    print_error(spec.error().message);
    return kExitUsage;
  }
  // Plugins log through spdlog, which writes to stdout by default: keep stdout for the report.
  const auto level = spdlog::get_level();
  spdlog::set_default_logger(spdlog::stderr_color_mt("devices"));
  spdlog::set_level(level);
  PluginHost host = make_host(context);
  (void)host.load_all();  // a missing plugin is reported by the slot, naming the searched paths
  const bool progress = isatty(STDERR_FILENO) != 0;
  DeviceManager devices(host, WatchdogOptions{}, [progress](dx_log_level level, const std::string& line) {
    if (progress || level >= DX_LOG_WARN) std::fprintf(stderr, "%s\n", line.c_str());
  });
  const uint64_t start = monotonic_now_ns();
  const uint64_t end = start + static_cast<uint64_t>(options.seconds * 1e9);
  const int id = devices.open(*spec, start);
  std::vector<DeviceSample> samples;
  for (uint64_t now = start; now < end; now = monotonic_now_ns()) {
    samples.clear();
    devices.poll(now, samples);
    if (progress) {
      const DeviceSnapshot s = devices.snapshot(now).front();
      std::fprintf(stderr, "\r%5.1f s  %-10s %8llu samples", (now - start) * 1e-9, to_string(s.status),
                   static_cast<unsigned long long>(s.samples));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (progress) std::fprintf(stderr, "\n");
  devices.refresh_driver_stats(monotonic_now_ns());
  const DeviceSnapshot snapshot = devices.snapshot(monotonic_now_ns()).front();
  (void)id;
  if (options.probe_json) {
    std::printf("%s\n", probe_json(snapshot).dump(2).c_str());
  } else {
    print_probe_text(snapshot);
  }
  return snapshot.ever_streamed ? kExitOk : kExitFailed;
}

void setup_devices(CLI::App& root, AppContext& context) {
  auto options = std::make_shared<DevicesOptions>();
  CLI::App* command = root.add_subcommand("devices", "List device plugins and their config keys; probe a device");
  command->add_flag("--json", options->json,
                    "Print JSON: {\"plugins\": [{name, version, abi, path, config_keys: [{name, type, default, description}]}]}");
  CLI::App* probe = command->add_subcommand("probe", "Open a device, stream for a while and report what arrived");
  probe->add_option("spec", options->spec, "\"NAME key=value ...\": the device plugin and its config")->required();
  probe->add_option("--seconds", options->seconds, "How long to stream")->capture_default_str()->check(CLI::Range(0.0, 3600.0));
  probe->add_flag("--json", options->probe_json,
                  "Print JSON: {device, status, reason, channels: [{name, type, rate_hz}], samples, rate_hz, dropped, errors, "
                  "driver_errors, driver_dropped, reopens, last_error, reader_priority, opening}");
  probe->callback([options, &context] { context.exit_code = run_probe(*options, context); });
  command->callback([options, &context, probe] {
    if (!probe->parsed()) context.exit_code = run_list(*options, context);
  });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(devices, dx::app::setup_devices);

#pragma once
// Host side of the plugin ABI (plugins/include/deixis/plugin.h).
//
//   dx::PluginHost host(dx::PluginHostOptions::from(context.executable_dir,
//                                                   context.options.plugin_paths));
//   host.load_all();                                   // bad plugins are listed as failed
//   if (const dx_operation_desc* op = host.find_operation("ik.arm")) { ... }
//   dx::Status s = host.invoke("ik.arm", &args, &results);
//   dx::Result<dx::Device> dev = host.open_device("sim_device", "rate=120 seed=1");
//   dx::ReadReport r = dev->read_batch(span);        // validated samples, or why not
//
// Devices of ABI 1 plugins are read into dx_sample_v1 buffers and converted; every plugin
// call is guarded, so a plugin that throws is reported ("open threw an exception"), never
// fatal. See docs/devices.md for the engine/device layer (watchdog, reopen) above this.
//
// Search path, in order: the extra folders (--plugin-path), then DEIXIS_PLUGIN_PATH
// (colon-separated, absolute folders only), then the built-in <executable dir>/plugins; never
// the current folder. An entry may also name one
// .so file. Every *.so in a folder is loaded in file-name order with RTLD_NOW | RTLD_LOCAL.
// A bad plugin gives one warning line "plugin <file>: <reason>" and is kept in plugins() with
// status Failed; the host goes on without it.
//
// Not thread-safe: load, unload and look up from one thread (the app's main thread). An
// operation's invoke is the plugin's business; devices are read from the thread that runs
// the ECS Input phase.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <deixis/plugin.h>

#include "deixis/core/error.hpp"

namespace dx {

struct PluginHostOptions {
  std::vector<std::string> extra_paths;  // --plugin-path folders (or .so files), searched first
  std::string executable_dir;            // <executable_dir>/plugins is the built-in default
  bool use_environment = true;           // read DEIXIS_PLUGIN_PATH
  bool use_default_dir = true;           // search <executable_dir>/plugins
  // Receives each "plugin <file>: <reason>" line; when empty the line goes to spdlog::warn.
  std::function<void(const std::string&)> on_error;

  // The usual set-up of a deixis command: its executable dir and --plugin-path values.
  static PluginHostOptions from(std::string executable_dir, std::vector<std::string> extra_paths);
};

enum class PluginStatus { Ok, Failed };

// What plugins() reports for each file found (also the failed ones).
struct PluginRecord {
  std::string name;     // from the plugin; the file stem when negotiation never got that far
  std::string kind;     // "device", "animation", or "" when unknown
  std::string version;  // the plugin's own version string
  uint32_t abi = 0;     // the ABI version agreed (0 when negotiation failed)
  std::string path;     // the file
  PluginStatus status = PluginStatus::Failed;
  std::string reason;   // "" when ok
  std::vector<std::string> operations;  // names this plugin registered (animation plugins)
  struct ConfigKey {
    std::string name, type, default_value, description;
  };
  std::vector<ConfigKey> config_keys;  // device plugins of ABI 2 that describe their keys
};

// What Device::read_batch did. Ok: `count` valid samples were written. Rejected: the plugin
// handed back garbage (a count beyond the buffer, a sample on an unknown channel or of the
// wrong type or size): nothing is kept, `reason` says which sample and why; the device may
// still be fine. Failed: the read itself failed (`code`, e.g. DX_DEVICE_LOST, or the plugin
// threw); `reason` includes the plugin's status reason.
struct ReadReport {
  enum Outcome { Ok, Rejected, Failed } outcome = Ok;
  uint32_t count = 0;
  dx_result code = DX_OK;
  bool channels_changed = false;  // the channel list was re-read before validating
  std::string reason;
};

// The answer to Device::command: `result` DX_OK, DX_NOT_SUPPORTED (unknown command, or a
// plugin without commands) or another error; `reply` the plugin's one line.
struct CommandReply {
  dx_result result = DX_OK;
  std::string reply;
  bool ok() const { return result == DX_OK; }
};

const char* to_string(PluginStatus status);
const char* to_string(dx_device_status status);
const char* to_string(dx_channel_type type);  // "orientation", "analog", "button", "accelerometer", ...
const char* result_name(dx_result result);     // "DX_OK", "DX_NOT_SUPPORTED", ...

struct LoadedPlugin;  // a dlopen()ed, initialised plugin (internal)

// An open device of a device plugin. Closes itself when destroyed; keeps its plugin's
// library loaded until then, even when the host unloads the plugin meanwhile.
class Device {
 public:
  Device() = default;
  Device(Device&& other) noexcept;
  Device& operator=(Device&& other) noexcept;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  ~Device();

  bool is_open() const { return handle_ != nullptr; }
  const std::string& plugin_name() const { return plugin_name_; }
  // The device's state; `reason` (optional) receives the plugin's explanation.
  dx_device_status status(std::string* reason = nullptr) const;
  uint32_t abi() const { return abi_; }  // the plugin's agreed ABI version
  uint32_t channel_count() const;
  Result<dx_channel_info> channel_info(uint32_t index) const;
  // The channel list as last read (at open, and again whenever read reports
  // DX_CHANNELS_CHANGED); samples are validated against it.
  const std::vector<dx_channel_info>& channels() const { return channels_; }
  // Reads the channel list from the plugin again; bumps channel_generation() when it differs.
  void refresh_channels();
  // Starts at 0 and grows by one each time the channel list changes.
  uint32_t channel_generation() const { return channel_generation_; }
  // Drains pending samples into `out` (at most out.size()) and validates them; an ABI 1
  // plugin's samples are converted (sequence from equal timestamps, device_time_ns 0,
  // flags 0, quality DX_QUALITY_UNKNOWN). Never throws.
  ReadReport read_batch(std::span<dx_sample> out, uint32_t timeout_ms = 0);
  // read_batch as a Result: the count, or an error naming the device and the reason.
  Result<uint32_t> read(std::span<dx_sample> out, uint32_t timeout_ms = 0);
  // A host -> device command ("tare", "set_rate" "200", ...). DX_NOT_SUPPORTED with a reason
  // for unknown commands and for plugins without commands (ABI 1).
  CommandReply command(std::string_view name, std::string_view args = {});
  void close();

 private:
  friend class PluginHost;
  bool validate(std::span<const dx_sample> samples, std::string& reason) const;
  dx_result read_v1(std::span<dx_sample> out, uint32_t capacity, uint32_t& count, uint32_t timeout_ms);
  std::shared_ptr<LoadedPlugin> plugin_;
  const dx_device_api* api_ = nullptr;
  dx_device handle_ = nullptr;
  std::string plugin_name_;
  uint32_t abi_ = 0;
  std::vector<dx_channel_info> channels_;
  uint32_t channel_generation_ = 0;
  std::vector<dx_sample_v1> v1_buffer_;   // ABI 1 plugins write this layout
  uint64_t v1_sequence_ = 0;              // derived frame numbers for ABI 1 samples
  uint64_t v1_last_timestamp_ = UINT64_MAX;
};

class PluginHost {
 public:
  explicit PluginHost(PluginHostOptions options = {});
  ~PluginHost();  // unloads every plugin (shutdown + dlclose)
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  // The folders/files searched, in order (after expanding the environment variable). Only
  // absolute DEIXIS_PLUGIN_PATH entries count (a relative one would depend on the current
  // folder); the built-in folder only when the executable's folder is known.
  std::vector<std::string> search_paths() const;
  // The DEIXIS_PLUGIN_PATH entries left out because they are relative (load_all warns of each).
  std::vector<std::string> ignored_environment_entries() const;

  // Loads every plugin on the search path. Fails (naming the folder) when an explicitly given
  // folder cannot be read, or when no folder at all could be read; plugins found elsewhere are
  // still loaded. A bad plugin does not make this fail: it is listed with status Failed.
  Status load_all();
  // Loads one file, by its absolute path. A file that anyone could have replaced (world-
  // writable, or in a world-writable folder without the sticky bit) is refused with a warning.
  // Returns its record (status Ok or Failed with the reason); the reference stays valid until
  // the next load or unload.
  const PluginRecord& load(const std::string& path);
  // shutdown + dlclose of the plugin named `name`; its operations disappear.
  Status unload(std::string_view name);
  // Unloads and loads the same file again (e.g. a rebuilt .so). Refused, with the reason,
  // while a Device of that plugin is open: its code would be swapped under the device.
  Status reload(std::string_view name);
  // How many Devices of the plugin `name` are open (0 when not loaded).
  int open_device_count(std::string_view name) const;
  void unload_all();

  // Every plugin file met so far, ok and failed, in load order.
  std::vector<PluginRecord> plugins() const;
  // The record of the plugin of that name (loaded or failed), or nullptr; valid until the next
  // load or unload.
  const PluginRecord* find_plugin(std::string_view name) const;

  // The registered operation of that name, or nullptr. The pointer stays valid until the
  // owning plugin is unloaded.
  const dx_operation_desc* find_operation(std::string_view name) const;
  std::vector<std::string> operation_names() const;
  // Invokes an operation; the error names the operation and the plugin's reason.
  Status invoke(std::string_view name, const void* args, void* results) const;

  // Opens a device of the device plugin named `plugin` with a config string. The error names
  // the plugin, the config and the reason ("open threw an exception" when it threw).
  // `config_error` (optional) is set when the plugin said the config itself is wrong
  // (DX_INVALID_ARGUMENT), so retrying cannot help.
  Result<Device> open_device(std::string_view plugin, const std::string& config, bool* config_error = nullptr);
  // The device plugin's cheap presence check for a config: 1 present, 0 absent, -1 cannot
  // tell (no such plugin, no present() function, or it threw).
  int device_present(std::string_view plugin, const std::string& config) const;

  // For host functions (internal): called by the C trampolines.
  struct Context;

 private:
  void report(const PluginRecord& record) const;
  void warn(const std::string& line) const;
  bool has_default_dir() const;
  PluginRecord& fail(PluginRecord& record, std::string reason);
  void drop_operations_of(const Context* owner);
  Status scan_folder(const std::string& folder);
  static std::vector<PluginRecord::ConfigKey> read_config_keys(const LoadedPlugin& plugin);

  PluginHostOptions options_;
  std::vector<PluginRecord> records_;
  std::map<std::string, std::shared_ptr<LoadedPlugin>, std::less<>> loaded_;  // by plugin name
  struct Operation {
    dx_operation_desc desc;
    const Context* owner;
    std::string plugin;
  };
  std::map<std::string, Operation, std::less<>> operations_;

  friend struct HostFunctions;
};

}  // namespace dx

#pragma once
// Host side of the plugin ABI (plugins/include/deixis/plugin.h).
//
//   dx::PluginHost host(dx::PluginHostOptions::from(context.executable_dir,
//                                                   context.options.plugin_paths));
//   host.load_all();                                   // bad plugins are listed as failed
//   if (const dx_operation_desc* op = host.find_operation("ik.arm")) { ... }
//   dx::Status s = host.invoke("ik.arm", &args, &results);
//   dx::Result<dx::Device> dev = host.open_device("sim_device", "rate=120 seed=1");
//
// Search path, in order: the extra folders (--plugin-path), then DEIXIS_PLUGIN_PATH
// (colon-separated), then the built-in <executable dir>/plugins. An entry may also name one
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
};

const char* to_string(PluginStatus status);
const char* to_string(dx_device_status status);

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
  uint32_t channel_count() const;
  Result<dx_channel_info> channel_info(uint32_t index) const;
  std::vector<dx_channel_info> channels() const;  // all channels; those that fail are left out
  // Drains pending samples into `out` (at most out.size()); returns how many were written.
  Result<uint32_t> read(std::span<dx_sample> out, uint32_t timeout_ms = 0);
  void close();

 private:
  friend class PluginHost;
  std::shared_ptr<LoadedPlugin> plugin_;
  const dx_device_api* api_ = nullptr;
  dx_device handle_ = nullptr;
  std::string plugin_name_;
};

class PluginHost {
 public:
  explicit PluginHost(PluginHostOptions options = {});
  ~PluginHost();  // unloads every plugin (shutdown + dlclose)
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  // The folders/files searched, in order (after expanding the environment variable).
  std::vector<std::string> search_paths() const;

  // Loads every plugin on the search path. Fails (naming the folder) when an explicitly given
  // folder cannot be read, or when no folder at all could be read; plugins found elsewhere are
  // still loaded. A bad plugin does not make this fail: it is listed with status Failed.
  Status load_all();
  // Loads one file. Returns its record (status Ok or Failed with the reason); the reference
  // stays valid until the next load or unload.
  const PluginRecord& load(const std::string& path);
  // shutdown + dlclose of the plugin named `name`; its operations disappear.
  Status unload(std::string_view name);
  // Unloads and loads the same file again.
  Status reload(std::string_view name);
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

  // Opens a device of the device plugin named `plugin` with a config string.
  Result<Device> open_device(std::string_view plugin, const std::string& config);

  // For host functions (internal): called by the C trampolines.
  struct Context;

 private:
  void report(const PluginRecord& record) const;
  PluginRecord& fail(PluginRecord& record, std::string reason);
  void drop_operations_of(const Context* owner);
  Status scan_folder(const std::string& folder);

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

// PluginHost: dlopen, negotiation, init and the operation registry.
#include "deixis/plugin/plugin_host.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <spdlog/spdlog.h>

namespace dx {
namespace fs = std::filesystem;

namespace {

constexpr uint32_t kHostMinAbi = 1;
constexpr uint32_t kHostMaxAbi = DX_ABI_VERSION;
constexpr size_t kErrorCapacity = 512;

// The smallest struct sizes (in bytes) the host accepts from a plugin of ABI version 1: up to
// the end of the last field the host reads. Newer plugins may hand in bigger structs.
constexpr size_t kMinPluginInfoSize = offsetof(dx_plugin_info, device) + sizeof(void*);
constexpr size_t kMinDeviceApiSize = DX_DEVICE_API_V1_SIZE;
constexpr size_t kMinOperationDescSize = offsetof(dx_operation_desc, user_data) + sizeof(void*);

// The v1 layouts plugins of ABI 1 were built against; a change here breaks them.
static_assert(sizeof(dx_sample_v1) == 160 && DX_CHANNEL_INFO_V1_SIZE == 148 && DX_DEVICE_API_V1_SIZE == 56);
static_assert(offsetof(dx_sample, data) == offsetof(dx_sample_v1, data) && sizeof(dx_sample) == 184);

// Whether a plugin-filled dx_device_api is big enough to hold `field` (v2 functions).
#define DX_API_HAS(api, field) \
  ((api)->struct_size >= offsetof(dx_device_api, field) + sizeof((api)->field) && (api)->field != nullptr)

// Runs a plugin call; a C++ exception escaping the plugin becomes `false` instead of
// terminating the host (plugins must not throw, but a bad one must not take the app down).
template <class F>
bool guarded(F&& call) noexcept {
  try {
    call();
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace

const char* result_name(dx_result result) {
  switch (result) {
    case DX_OK: return "DX_OK";
    case DX_ERROR: return "DX_ERROR";
    case DX_ABI_MISMATCH: return "DX_ABI_MISMATCH";
    case DX_INVALID_ARGUMENT: return "DX_INVALID_ARGUMENT";
    case DX_NOT_FOUND: return "DX_NOT_FOUND";
    case DX_ALREADY_EXISTS: return "DX_ALREADY_EXISTS";
    case DX_BUFFER_TOO_SMALL: return "DX_BUFFER_TOO_SMALL";
    case DX_DEVICE_LOST: return "DX_DEVICE_LOST";
    case DX_NOT_SUPPORTED: return "DX_NOT_SUPPORTED";
    case DX_CHANNELS_CHANGED: return "DX_CHANNELS_CHANGED";
  }
  return "unknown result";
}

namespace {

// A plugin's message, or the result code when it wrote none.
std::string reason_or_code(const char* error, dx_result result) {
  if (error[0] != '\0') return std::string(error, strnlen(error, kErrorCapacity));
  return result_name(result);
}

// dlerror() lines start with the file name, which the report line already carries.
std::string strip_path_prefix(std::string message, const std::string& path) {
  const std::string prefix = path + ": ";
  if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
  return message;
}

const char* kind_name(dx_plugin_kind kind) {
  switch (kind) {
    case DX_PLUGIN_KIND_DEVICE: return "device";
    case DX_PLUGIN_KIND_ANIMATION: return "animation";
  }
  return "";
}

std::vector<std::string> split_colon_list(const char* text) {
  std::vector<std::string> parts;
  if (text == nullptr) return parts;
  std::string_view rest(text);
  while (!rest.empty()) {
    const size_t colon = rest.find(':');
    const std::string_view part = rest.substr(0, colon);
    if (!part.empty()) parts.emplace_back(part);
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  return parts;
}

// Always an absolute path: dlopen() of a name without a slash would search LD_LIBRARY_PATH and
// the system folders instead of the file the search path named.
std::string canonical_or_absolute(const std::string& path) {
  std::error_code error;
  const fs::path canonical = fs::weakly_canonical(path, error);
  if (!error) return canonical.string();
  const fs::path absolute = fs::absolute(path, error);
  return error ? path : absolute.lexically_normal().string();
}

// Why a plugin file may not be loaded although it exists: anyone on the machine could have
// replaced it (a world-writable file, or a world-writable folder without the sticky bit).
std::string writable_by_anyone(const std::string& path) {
  struct stat file {};
  if (::stat(path.c_str(), &file) == 0 && (file.st_mode & S_IWOTH)) {
    return "refused: the file is world-writable (chmod o-w " + path + ")";
  }
  const std::string folder = fs::path(path).parent_path().string();
  struct stat dir {};
  if (::stat(folder.c_str(), &dir) == 0 && (dir.st_mode & S_IWOTH) && !(dir.st_mode & S_ISVTX)) {
    return "refused: its folder is world-writable (chmod o-w " + folder + ")";
  }
  return "";
}

}  // namespace

// One per loaded plugin; the dx_host handle a plugin receives points here, so host functions
// know which plugin calls them. Outlives the host when a Device keeps the plugin alive, which
// is why `host` is cleared at unload.
struct PluginHost::Context {
  PluginHost* host = nullptr;
  std::string plugin_name;
  std::string path;
  std::vector<std::string> conflicts;  // duplicate operation names met during init
};

struct LoadedPlugin {
  void* library = nullptr;
  dx_plugin_info info{};
  void* state = nullptr;
  bool initialized = false;
  // Devices opened and not yet closed: reload is refused meanwhile. Atomic: a DeviceManager
  // opens devices on worker threads while the host's thread closes others of the plugin.
  std::atomic<int> open_devices{0};
  std::unique_ptr<PluginHost::Context> context;

  LoadedPlugin() = default;
  LoadedPlugin(const LoadedPlugin&) = delete;
  LoadedPlugin& operator=(const LoadedPlugin&) = delete;
  ~LoadedPlugin() {
    if (initialized && info.shutdown != nullptr) info.shutdown(state);
    if (library != nullptr) dlclose(library);
  }
};

// The C functions a plugin looks up through get_host_proc. None of them throws.
struct HostFunctions {
  static PluginHost::Context* context_of(dx_host host) {
    return reinterpret_cast<PluginHost::Context*>(host);
  }
  static dx_host handle_of(PluginHost::Context* context) {
    return reinterpret_cast<dx_host>(context);
  }

  static void log(dx_host host, dx_log_level level, const char* message) {
    const PluginHost::Context* context = context_of(host);
    const char* name = context != nullptr ? context->plugin_name.c_str() : "plugin";
    const char* text = message != nullptr ? message : "";
    try {
      switch (level) {
        case DX_LOG_DEBUG: spdlog::debug("[{}] {}", name, text); break;
        case DX_LOG_INFO: spdlog::info("[{}] {}", name, text); break;
        case DX_LOG_WARN: spdlog::warn("[{}] {}", name, text); break;
        default: spdlog::error("[{}] {}", name, text); break;
      }
    } catch (...) {
    }
  }

  static dx_result register_operation(dx_host host, const dx_operation_desc* desc) {
    PluginHost::Context* context = context_of(host);
    if (context == nullptr || context->host == nullptr) return DX_ERROR;
    if (desc == nullptr || desc->struct_size < kMinOperationDescSize) return DX_INVALID_ARGUMENT;
    if (desc->name == nullptr || desc->name[0] == '\0' || desc->invoke == nullptr) {
      return DX_INVALID_ARGUMENT;
    }
    try {
      auto& operations = context->host->operations_;
      if (auto existing = operations.find(desc->name); existing != operations.end()) {
        context->conflicts.push_back(fmt::format("operation '{}' is already registered by plugin '{}'",
                                                 desc->name, existing->second.plugin));
        return DX_ALREADY_EXISTS;
      }
      dx_operation_desc copy{};
      copy.struct_size = sizeof(dx_operation_desc);
      copy.version = desc->version;
      copy.invoke = desc->invoke;
      copy.user_data = desc->user_data;
      auto [it, inserted] = operations.emplace(
          std::string(desc->name), PluginHost::Operation{copy, context, context->plugin_name});
      it->second.desc.name = it->first.c_str();  // the map's key outlives the entry
      for (auto& record : context->host->records_) {
        if (record.path == context->path) record.operations.push_back(it->first);
      }
      return DX_OK;
    } catch (...) {
      return DX_ERROR;
    }
  }

  static dx_result find_operation(dx_host host, const char* name, dx_operation_desc* out) {
    const PluginHost::Context* context = context_of(host);
    if (context == nullptr || context->host == nullptr) return DX_ERROR;
    if (name == nullptr || out == nullptr || out->struct_size < sizeof(dx_operation_desc)) {
      return DX_INVALID_ARGUMENT;
    }
    const dx_operation_desc* found = context->host->find_operation(name);
    if (found == nullptr) return DX_NOT_FOUND;
    *out = *found;
    return DX_OK;
  }

  static dx_void_fn get_host_proc(const char* name) {
    if (name == nullptr) return nullptr;
    if (std::strcmp(name, "dx_log") == 0) return reinterpret_cast<dx_void_fn>(&log);
    if (std::strcmp(name, "dx_register_operation") == 0) {
      return reinterpret_cast<dx_void_fn>(&register_operation);
    }
    if (std::strcmp(name, "dx_find_operation") == 0) {
      return reinterpret_cast<dx_void_fn>(&find_operation);
    }
    return nullptr;
  }
};

// ---------------------------------------------------------------------------------------------

PluginHostOptions PluginHostOptions::from(std::string executable_dir,
                                          std::vector<std::string> extra_paths) {
  PluginHostOptions options;
  options.executable_dir = std::move(executable_dir);
  options.extra_paths = std::move(extra_paths);
  return options;
}

const char* to_string(PluginStatus status) { return status == PluginStatus::Ok ? "ok" : "failed"; }

const char* to_string(dx_device_status status) {
  switch (status) {
    case DX_DEVICE_CLOSED: return "closed";
    case DX_DEVICE_CONNECTING: return "connecting";
    case DX_DEVICE_STREAMING: return "streaming";
    case DX_DEVICE_STALLED: return "stalled";
    case DX_DEVICE_FAILED: return "failed";
  }
  return "unknown";
}

PluginHost::PluginHost(PluginHostOptions options) : options_(std::move(options)) {}

PluginHost::~PluginHost() { unload_all(); }

std::vector<std::string> PluginHost::search_paths() const {
  std::vector<std::string> paths = options_.extra_paths;
  if (options_.use_environment) {
    for (auto& part : split_colon_list(std::getenv("DEIXIS_PLUGIN_PATH"))) {
      if (fs::path(part).is_absolute()) paths.push_back(part);
    }
  }
  // Never the current folder: without a known executable folder there is no built-in default.
  if (has_default_dir()) {
    paths.push_back((fs::path(options_.executable_dir) / "plugins").string());
  }
  return paths;
}

std::vector<std::string> PluginHost::ignored_environment_entries() const {
  std::vector<std::string> ignored;
  if (!options_.use_environment) return ignored;
  for (auto& part : split_colon_list(std::getenv("DEIXIS_PLUGIN_PATH"))) {
    if (!fs::path(part).is_absolute()) ignored.push_back(part);
  }
  return ignored;
}

bool PluginHost::has_default_dir() const {
  return options_.use_default_dir && !options_.executable_dir.empty();
}

void PluginHost::report(const PluginRecord& record) const {
  warn(fmt::format("plugin {}: {}", record.path, record.reason));
}

void PluginHost::warn(const std::string& line) const {
  if (options_.on_error) {
    options_.on_error(line);
  } else {
    spdlog::warn("{}", line);
  }
}

PluginRecord& PluginHost::fail(PluginRecord& record, std::string reason) {
  record.status = PluginStatus::Failed;
  record.reason = std::move(reason);
  record.operations.clear();
  report(record);
  return record;
}

void PluginHost::drop_operations_of(const Context* owner) {
  std::erase_if(operations_, [owner](const auto& entry) { return entry.second.owner == owner; });
}

Status PluginHost::scan_folder(const std::string& folder) {
  std::error_code error;
  const auto type = fs::status(folder, error).type();
  if (type == fs::file_type::regular) {
    load(folder);
    return Status::Ok();
  }
  if (type != fs::file_type::directory) {
    return make_error("plugin path {}: {}", folder,
                      type == fs::file_type::not_found ? "no such folder" : "not a folder");
  }
  std::vector<std::string> files;
  fs::directory_iterator it(folder, error);
  if (error) return make_error("plugin path {}: {}", folder, error.message());
  for (; it != fs::directory_iterator(); it.increment(error)) {
    if (error) return make_error("plugin path {}: {}", folder, error.message());
    const fs::path& path = it->path();
    if (path.extension() == ".so" && it->is_regular_file(error)) files.push_back(path.string());
  }
  std::sort(files.begin(), files.end());  // deterministic load order
  for (const auto& file : files) load(file);
  return Status::Ok();
}

Status PluginHost::load_all() {
  const std::vector<std::string> paths = search_paths();
  for (const std::string& entry : ignored_environment_entries()) {
    warn(fmt::format("plugin path {} (DEIXIS_PLUGIN_PATH): ignored, not an absolute folder", entry));
  }
  const size_t explicit_count = paths.size() - (has_default_dir() ? 1 : 0);
  std::string errors;
  size_t readable = 0;
  for (size_t i = 0; i < paths.size(); ++i) {
    const bool explicit_entry = i < explicit_count;
    Status status = scan_folder(paths[i]);
    if (status) {
      ++readable;
    } else if (explicit_entry) {
      errors += (errors.empty() ? "" : "; ") + status.message();
    } else {
      spdlog::debug("{}", status.message());
    }
  }
  if (!errors.empty()) return Error{errors};
  if (readable == 0 && !paths.empty()) {
    return make_error("plugin path {}: cannot be read (no such folder)", paths.back());
  }
  return Status::Ok();
}

const PluginRecord& PluginHost::load(const std::string& path_in) {
  const std::string path = canonical_or_absolute(path_in);
  for (auto& record : records_) {
    if (record.path == path && record.status == PluginStatus::Ok) return record;
  }
  std::erase_if(records_, [&](const PluginRecord& record) { return record.path == path; });
  records_.push_back(PluginRecord{});
  PluginRecord& record = records_.back();
  record.path = path;
  record.name = fs::path(path).stem().string();

  if (std::string refusal = writable_by_anyone(path); !refusal.empty()) return fail(record, refusal);
  auto plugin = std::make_shared<LoadedPlugin>();
  dlerror();
  plugin->library = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (plugin->library == nullptr) {
    const char* message = dlerror();
    return fail(record, "cannot load: " + strip_path_prefix(message ? message : "dlopen failed", path));
  }
  void* entry = dlsym(plugin->library, DX_PLUGIN_ENTRY_NAME);
  if (entry == nullptr) return fail(record, "no entry point " DX_PLUGIN_ENTRY_NAME);
  auto negotiate = reinterpret_cast<dx_plugin_negotiate_fn>(entry);

  dx_negotiate_request request{};
  request.struct_size = sizeof(request);
  request.min_abi_version = kHostMinAbi;
  request.max_abi_version = kHostMaxAbi;
  request.get_host_proc = &HostFunctions::get_host_proc;
  dx_plugin_info& info = plugin->info;
  info.struct_size = sizeof(info);
  const dx_result negotiated = negotiate(&request, &info);
  if (negotiated == DX_ABI_MISMATCH) {
    return fail(record, fmt::format("ABI version mismatch: host speaks {}..{}, plugin asks for {}",
                                    kHostMinAbi, kHostMaxAbi, info.abi_version));
  }
  if (negotiated != DX_OK) {
    return fail(record, fmt::format("negotiation failed ({})", result_name(negotiated)));
  }
  if (info.abi_version < kHostMinAbi || info.abi_version > kHostMaxAbi) {
    return fail(record, fmt::format("ABI version mismatch: plugin chose {}, host speaks {}..{}",
                                    info.abi_version, kHostMinAbi, kHostMaxAbi));
  }
  record.abi = info.abi_version;
  if (info.struct_size < kMinPluginInfoSize) {
    return fail(record, fmt::format("dx_plugin_info struct_size {} is smaller than {}",
                                    info.struct_size, kMinPluginInfoSize));
  }
  if (info.name == nullptr || info.name[0] == '\0') return fail(record, "plugin info has no name");
  record.name = info.name;
  record.version = info.version != nullptr ? info.version : "";
  record.kind = kind_name(info.kind);
  if (record.kind.empty()) {
    return fail(record, fmt::format("unknown plugin kind {}", static_cast<int>(info.kind)));
  }
  if (info.kind == DX_PLUGIN_KIND_DEVICE) {
    const dx_device_api* api = info.device;
    if (api == nullptr) return fail(record, "device plugin without a device API");
    if (api->struct_size < kMinDeviceApiSize) {
      return fail(record, fmt::format("dx_device_api struct_size {} is smaller than {}",
                                      api->struct_size, kMinDeviceApiSize));
    }
    if (!api->open || !api->close || !api->status || !api->channel_count || !api->channel_info ||
        !api->read) {
      return fail(record, "device API has a null function");
    }
    if (info.abi_version >= 2 && api->struct_size < sizeof(dx_device_api)) {
      return fail(record, fmt::format("dx_device_api struct_size {} is smaller than {} (ABI 2)",
                                      api->struct_size, sizeof(dx_device_api)));
    }
  }
  if (auto other = loaded_.find(record.name); other != loaded_.end()) {
    return fail(record, fmt::format("plugin name '{}' is already loaded from {}", record.name,
                                    other->second->context->path));
  }

  plugin->context = std::make_unique<Context>();
  Context* context = plugin->context.get();
  context->host = this;
  context->plugin_name = record.name;
  context->path = path;
  dx_host_info host_info{};
  host_info.struct_size = sizeof(host_info);
  host_info.abi_version = info.abi_version;
  host_info.host = HostFunctions::handle_of(context);
  host_info.get_host_proc = &HostFunctions::get_host_proc;
  char error[kErrorCapacity] = {0};
  dx_result initialised = DX_OK;
  if (info.init != nullptr) initialised = info.init(&host_info, &plugin->state, error, sizeof(error) - 1);
  plugin->initialized = initialised == DX_OK;
  if (initialised != DX_OK || !context->conflicts.empty()) {
    // A duplicate name is the more useful reason even when the plugin then failed its init.
    std::string reason = !context->conflicts.empty()
                             ? context->conflicts.front()
                             : "init failed: " + reason_or_code(error, initialised);
    drop_operations_of(context);
    context->host = nullptr;
    plugin.reset();  // shutdown (when init succeeded) + dlclose before reporting
    return fail(record, std::move(reason));
  }
  record.status = PluginStatus::Ok;
  record.reason.clear();
  if (info.kind == DX_PLUGIN_KIND_DEVICE) record.config_keys = read_config_keys(*plugin);
  loaded_.emplace(record.name, std::move(plugin));
  return record;
}

std::vector<PluginRecord::ConfigKey> PluginHost::read_config_keys(const LoadedPlugin& plugin) {
  std::vector<PluginRecord::ConfigKey> keys;
  const dx_device_api* api = plugin.info.device;
  if (!DX_API_HAS(api, config_key_count) || !DX_API_HAS(api, config_key)) return keys;
  auto text = [](const char* s) { return std::string(s != nullptr ? s : ""); };
  const bool ok = guarded([&] {
    const uint32_t count = std::min<uint32_t>(api->config_key_count(plugin.state), 256);
    for (uint32_t i = 0; i < count; ++i) {
      dx_config_key key{};
      key.struct_size = sizeof(key);
      if (api->config_key(plugin.state, i, &key) != DX_OK || key.name == nullptr) continue;
      keys.push_back({key.name, text(key.type), text(key.default_value), text(key.description)});
    }
  });
  if (!ok) spdlog::warn("plugin '{}': config_key threw an exception", plugin.context->plugin_name);
  return keys;
}

Status PluginHost::unload(std::string_view name) {
  auto it = loaded_.find(name);
  if (it == loaded_.end()) return make_error("plugin '{}': not loaded", name);
  Context* context = it->second->context.get();
  drop_operations_of(context);
  context->host = nullptr;
  const std::string path = context->path;
  loaded_.erase(it);  // shutdown + dlclose, unless an open Device still holds the plugin
  std::erase_if(records_, [&](const PluginRecord& record) { return record.path == path; });
  return Status::Ok();
}

Status PluginHost::reload(std::string_view name) {
  auto it = loaded_.find(name);
  if (it == loaded_.end()) return make_error("plugin '{}': not loaded", name);
  if (const int open = it->second->open_devices; open > 0) {
    return make_error("plugin '{}': cannot reload while {} device{} of it {} open (close {} first)", name, open,
                      open == 1 ? "" : "s", open == 1 ? "is" : "are", open == 1 ? "it" : "them");
  }
  const std::string path = it->second->context->path;
  if (Status status = unload(name); !status) return status;
  const PluginRecord& record = load(path);
  if (record.status != PluginStatus::Ok) return make_error("plugin {}: {}", path, record.reason);
  return Status::Ok();
}

void PluginHost::unload_all() {
  // Reverse load order, so a plugin that uses another's operations goes first.
  std::vector<std::string> names;
  for (auto it = records_.rbegin(); it != records_.rend(); ++it) {
    if (it->status == PluginStatus::Ok) names.push_back(it->name);
  }
  for (const auto& name : names) (void)unload(name);
  records_.clear();
}

std::vector<PluginRecord> PluginHost::plugins() const { return records_; }

const PluginRecord* PluginHost::find_plugin(std::string_view name) const {
  for (const auto& record : records_) {
    if (record.name == name) return &record;
  }
  return nullptr;
}

const dx_operation_desc* PluginHost::find_operation(std::string_view name) const {
  auto it = operations_.find(name);
  return it == operations_.end() ? nullptr : &it->second.desc;
}

std::vector<std::string> PluginHost::operation_names() const {
  std::vector<std::string> names;
  for (const auto& [name, operation] : operations_) names.push_back(name);
  return names;
}

Status PluginHost::invoke(std::string_view name, const void* args, void* results) const {
  const dx_operation_desc* op = find_operation(name);
  if (op == nullptr) return make_error("operation '{}': not registered by any plugin", name);
  char error[kErrorCapacity] = {0};
  const dx_result result = op->invoke(op->user_data, args, results, error, sizeof(error) - 1);
  if (result != DX_OK) return make_error("operation '{}': {}", name, reason_or_code(error, result));
  return Status::Ok();
}

int PluginHost::open_device_count(std::string_view name) const {
  auto it = loaded_.find(name);
  return it == loaded_.end() ? 0 : it->second->open_devices.load();
}

Result<Device> PluginHost::open_device(std::string_view plugin_name, const std::string& config,
                                       bool* config_error) {
  if (config_error) *config_error = false;
  auto it = loaded_.find(plugin_name);
  if (it == loaded_.end()) return make_error("device plugin '{}': not loaded", plugin_name);
  const std::shared_ptr<LoadedPlugin>& plugin = it->second;
  if (plugin->info.kind != DX_PLUGIN_KIND_DEVICE) {
    return make_error("plugin '{}': not a device plugin", plugin_name);
  }
  char error[kErrorCapacity] = {0};
  dx_device handle = nullptr;
  dx_result result = DX_ERROR;
  if (!guarded([&] { result = plugin->info.device->open(plugin->state, config.c_str(), &handle, error, sizeof(error) - 1); })) {
    return make_error("device plugin '{}' (config \"{}\"): open threw an exception", plugin_name, config);
  }
  if (result != DX_OK || handle == nullptr) {
    if (config_error) *config_error = result == DX_INVALID_ARGUMENT;
    return make_error("device plugin '{}' (config \"{}\"): {}", plugin_name, config,
                      reason_or_code(error, result == DX_OK ? DX_ERROR : result));
  }
  Device device;
  device.plugin_ = plugin;
  device.api_ = plugin->info.device;
  device.handle_ = handle;
  device.plugin_name_ = std::string(plugin_name);
  device.abi_ = plugin->info.abi_version;
  ++plugin->open_devices;
  device.refresh_channels();
  device.channel_generation_ = 0;  // the list at open is generation 0
  return device;
}

int PluginHost::device_present(std::string_view plugin_name, const std::string& config) const {
  auto it = loaded_.find(plugin_name);
  if (it == loaded_.end() || it->second->info.kind != DX_PLUGIN_KIND_DEVICE) return -1;
  const LoadedPlugin& plugin = *it->second;
  if (!DX_API_HAS(plugin.info.device, present)) return -1;
  int32_t present = -1;
  if (!guarded([&] { present = plugin.info.device->present(plugin.state, config.c_str()); })) return -1;
  return present < 0 ? -1 : (present > 0 ? 1 : 0);
}

// ---------------------------------------------------------------------------------------------

Device::Device(Device&& other) noexcept { *this = std::move(other); }

Device& Device::operator=(Device&& other) noexcept {
  if (this != &other) {
    close();
    plugin_ = std::move(other.plugin_);
    api_ = other.api_;
    handle_ = other.handle_;
    plugin_name_ = std::move(other.plugin_name_);
    abi_ = other.abi_;
    channels_ = std::move(other.channels_);
    channel_generation_ = other.channel_generation_;
    v1_buffer_ = std::move(other.v1_buffer_);
    v1_sequence_ = other.v1_sequence_;
    v1_last_timestamp_ = other.v1_last_timestamp_;
    other.api_ = nullptr;
    other.handle_ = nullptr;
  }
  return *this;
}

Device::~Device() { close(); }

void Device::close() {
  if (handle_ != nullptr) {
    if (!guarded([&] { api_->close(handle_); })) {
      spdlog::warn("device '{}': close threw an exception", plugin_name_);
    }
    --plugin_->open_devices;
  }
  handle_ = nullptr;
  api_ = nullptr;
  channels_.clear();
  plugin_.reset();  // may unload the library when the host already let go of it
}

dx_device_status Device::status(std::string* reason) const {
  if (handle_ == nullptr) {
    if (reason) *reason = "not open";
    return DX_DEVICE_CLOSED;
  }
  char text[kErrorCapacity] = {0};
  dx_device_status status = DX_DEVICE_FAILED;
  if (!guarded([&] { status = api_->status(handle_, text, sizeof(text) - 1); })) {
    if (reason) *reason = "status threw an exception";
    return DX_DEVICE_FAILED;
  }
  if (reason) *reason = std::string(text, strnlen(text, sizeof(text)));
  return status;
}

uint32_t Device::channel_count() const {
  uint32_t count = 0;
  if (handle_ != nullptr && !guarded([&] { count = api_->channel_count(handle_); })) return 0;
  return std::min<uint32_t>(count, 4096);  // a garbage count must not make us loop for ever
}

Result<dx_channel_info> Device::channel_info(uint32_t index) const {
  if (handle_ == nullptr) return make_error("device '{}': not open", plugin_name_);
  dx_channel_info info{};  // zeroed: an ABI 1 plugin fills only the first 148 bytes
  info.struct_size = sizeof(info);
  dx_result result = DX_ERROR;
  if (!guarded([&] { result = api_->channel_info(handle_, index, &info); })) {
    return make_error("device '{}' channel {}: channel_info threw an exception", plugin_name_, index);
  }
  if (result != DX_OK) {
    return make_error("device '{}' channel {}: {}", plugin_name_, index, result_name(result));
  }
  if (info.struct_size < DX_CHANNEL_INFO_V1_SIZE) {
    return make_error("device '{}' channel {}: dx_channel_info struct_size {} is smaller than {}", plugin_name_,
                      index, info.struct_size, DX_CHANNEL_INFO_V1_SIZE);
  }
  if (info.struct_size < sizeof(dx_channel_info)) std::memset(info.units, 0, sizeof(info.units));
  info.name[DX_NAME_CAPACITY - 1] = '\0';
  info.frame[DX_NAME_CAPACITY - 1] = '\0';
  info.units[DX_UNITS_CAPACITY - 1] = '\0';
  return info;
}

void Device::refresh_channels() {
  std::vector<dx_channel_info> channels;
  const uint32_t count = channel_count();
  for (uint32_t i = 0; i < count; ++i) {
    auto info = channel_info(i);
    if (!info) {
      spdlog::warn("{}", info.error().message);
      continue;
    }
    info->index = i;  // samples name channels by position; keep the two the same
    channels.push_back(*info);
  }
  const bool same = channels.size() == channels_.size() &&
                    std::equal(channels.begin(), channels.end(), channels_.begin(), [](const auto& a, const auto& b) {
                      return std::memcmp(&a, &b, sizeof(a)) == 0;
                    });
  if (!same) ++channel_generation_;
  channels_ = std::move(channels);
}

namespace {

bool is_vector_channel(dx_channel_type type) {
  return type == DX_CHANNEL_ACCELEROMETER || type == DX_CHANNEL_GYROSCOPE || type == DX_CHANNEL_MAGNETOMETER;
}

bool all_finite(const float* values, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) return false;
  }
  return true;
}

// Why one sample does not fit the channel list, or "" when it does.
std::string sample_problem(const dx_sample& sample, const std::vector<dx_channel_info>& channels) {
  if (sample.channel >= channels.size()) {
    return fmt::format("channel {} out of range (the device has {} channel{})", sample.channel, channels.size(),
                       channels.size() == 1 ? "" : "s");
  }
  const dx_channel_info& channel = channels[sample.channel];
  if (sample.type != channel.type) {
    return fmt::format("type {} on channel {} '{}' of type {}", static_cast<int>(sample.type), sample.channel,
                       channel.name, to_string(channel.type));
  }
  const dx_sample_data& data = sample.data;
  switch (sample.type) {
    case DX_CHANNEL_ORIENTATION:
      if (!all_finite(data.orientation, 4)) return fmt::format("non-finite quaternion on channel {}", sample.channel);
      break;
    case DX_CHANNEL_ANALOG:
      if (data.analog.count > DX_ANALOG_CAPACITY || data.analog.count != channel.analog_count) {
        return fmt::format("{} analog values on channel {} '{}', which has {}", data.analog.count, sample.channel,
                           channel.name, channel.analog_count);
      }
      if (!all_finite(data.analog.values, data.analog.count)) {
        return fmt::format("non-finite analog value on channel {}", sample.channel);
      }
      break;
    case DX_CHANNEL_BUTTON: break;
    default:
      if (!is_vector_channel(sample.type)) return fmt::format("unknown channel type {}", static_cast<int>(sample.type));
      if (!all_finite(data.vector, 3)) return fmt::format("non-finite vector on channel {}", sample.channel);
  }
  const bool quality_ok = sample.quality == DX_QUALITY_UNKNOWN || (sample.quality >= 0.0f && sample.quality <= 1.0f);
  if (!quality_ok) return fmt::format("quality {} outside 0..1", sample.quality);
  return "";
}

}  // namespace

bool Device::validate(std::span<const dx_sample> samples, std::string& reason) const {
  for (size_t i = 0; i < samples.size(); ++i) {
    if (abi_ >= 2 && samples[i].struct_size < sizeof(dx_sample)) {
      reason = fmt::format("sample {}: struct_size {} is smaller than {}", i, samples[i].struct_size, sizeof(dx_sample));
      return false;
    }
    if (std::string problem = sample_problem(samples[i], channels_); !problem.empty()) {
      reason = fmt::format("sample {}: {}", i, problem);
      return false;
    }
  }
  return true;
}

// ABI 1 plugins write dx_sample_v1 arrays (another stride); read into a v1 buffer, then
// widen. Frames are recovered from timestamps: a v1 rig stamps one frame's channels alike.
dx_result Device::read_v1(std::span<dx_sample> out, uint32_t capacity, uint32_t& count, uint32_t timeout_ms) {
  if (v1_buffer_.size() < capacity) v1_buffer_.resize(capacity);
  v1_buffer_[0].struct_size = sizeof(dx_sample_v1);
  const dx_result result =
      api_->read(handle_, reinterpret_cast<dx_sample*>(v1_buffer_.data()), capacity, &count, timeout_ms);
  for (uint32_t i = 0; i < std::min(count, capacity); ++i) {
    const dx_sample_v1& in = v1_buffer_[i];
    dx_sample& sample = out[i];
    sample.struct_size = sizeof(dx_sample);
    sample.channel = in.channel;
    sample.type = in.type;
    sample.timestamp_ns = in.timestamp_ns;
    sample.data = in.data;
    if (in.timestamp_ns != v1_last_timestamp_ && v1_last_timestamp_ != UINT64_MAX) ++v1_sequence_;
    v1_last_timestamp_ = in.timestamp_ns;
    sample.sequence = v1_sequence_;
    sample.device_time_ns = 0;
    sample.flags = 0;
    sample.quality = DX_QUALITY_UNKNOWN;
  }
  return result;
}

ReadReport Device::read_batch(std::span<dx_sample> out, uint32_t timeout_ms) {
  ReadReport report;
  if (handle_ == nullptr) {
    report.outcome = ReadReport::Failed;
    report.code = DX_ERROR;
    report.reason = "not open";
    return report;
  }
  if (out.empty()) return report;
  const uint32_t capacity = static_cast<uint32_t>(std::min<size_t>(out.size(), UINT32_MAX));
  uint32_t count = 0;
  dx_result result = DX_ERROR;
  const bool returned = guarded([&] {
    if (abi_ >= 2) {
      out[0].struct_size = sizeof(dx_sample);  // tells the plugin the element size of the array
      result = api_->read(handle_, out.data(), capacity, &count, timeout_ms);
    } else {
      result = read_v1(out, capacity, count, timeout_ms);
    }
  });
  if (!returned) {
    report.outcome = ReadReport::Failed;
    report.code = DX_ERROR;
    report.reason = "read threw an exception";
    return report;
  }
  if (result == DX_CHANNELS_CHANGED && abi_ >= 2) {
    refresh_channels();
    report.channels_changed = true;
    result = DX_OK;
  }
  if (result != DX_OK) {
    std::string reason;
    status(&reason);
    report.outcome = ReadReport::Failed;
    report.code = result;
    report.reason = fmt::format("read failed ({}){}{}", result_name(result), reason.empty() ? "" : ": ", reason);
    return report;
  }
  if (count > capacity) {
    report.outcome = ReadReport::Rejected;
    report.reason = fmt::format("read returned {} samples into a buffer of {}", count, capacity);
    return report;
  }
  if (!validate(out.first(count), report.reason)) {
    report.outcome = ReadReport::Rejected;
    return report;
  }
  report.count = count;
  return report;
}

Result<uint32_t> Device::read(std::span<dx_sample> out, uint32_t timeout_ms) {
  if (handle_ == nullptr) return make_error("device '{}': not open", plugin_name_);
  ReadReport report = read_batch(out, timeout_ms);
  if (report.outcome != ReadReport::Ok) return make_error("device '{}': {}", plugin_name_, report.reason);
  return report.count;
}

CommandReply Device::command(std::string_view name, std::string_view args) {
  CommandReply reply;
  if (handle_ == nullptr) return {DX_ERROR, fmt::format("device '{}': not open", plugin_name_)};
  if (abi_ < 2 || !DX_API_HAS(api_, command)) {
    return {DX_NOT_SUPPORTED, fmt::format("device plugin '{}' takes no commands (ABI {})", plugin_name_, abi_)};
  }
  char text[kErrorCapacity] = {0};
  const std::string name_text(name), args_text(args);
  if (!guarded([&] { reply.result = api_->command(handle_, name_text.c_str(), args_text.c_str(), text, sizeof(text) - 1); })) {
    return {DX_ERROR, fmt::format("command '{}' threw an exception", name_text)};
  }
  reply.reply = std::string(text, strnlen(text, sizeof(text)));
  if (reply.result == DX_NOT_SUPPORTED && reply.reply.empty()) {
    reply.reply = fmt::format("command '{}' not supported by '{}'", name_text, plugin_name_);
  }
  return reply;
}

const char* to_string(dx_channel_type type) {
  switch (type) {
    case DX_CHANNEL_ORIENTATION: return "orientation";
    case DX_CHANNEL_ANALOG: return "analog";
    case DX_CHANNEL_BUTTON: return "button";
    case DX_CHANNEL_ACCELEROMETER: return "accelerometer";
    case DX_CHANNEL_GYROSCOPE: return "gyroscope";
    case DX_CHANNEL_MAGNETOMETER: return "magnetometer";
  }
  return "unknown";
}

}  // namespace dx

// PluginHost: dlopen, negotiation, init and the operation registry.
#include "deixis/plugin/plugin_host.hpp"

#include <dlfcn.h>

#include <algorithm>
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
constexpr size_t kMinDeviceApiSize = offsetof(dx_device_api, read) + sizeof(void*);
constexpr size_t kMinOperationDescSize = offsetof(dx_operation_desc, user_data) + sizeof(void*);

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
  }
  return "unknown result";
}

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

std::string canonical_or_same(const std::string& path) {
  std::error_code error;
  const fs::path canonical = fs::weakly_canonical(path, error);
  return error ? path : canonical.string();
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
    for (auto& part : split_colon_list(std::getenv("DEIXIS_PLUGIN_PATH"))) paths.push_back(part);
  }
  if (options_.use_default_dir) {
    const std::string base = options_.executable_dir.empty() ? "." : options_.executable_dir;
    paths.push_back((fs::path(base) / "plugins").string());
  }
  return paths;
}

void PluginHost::report(const PluginRecord& record) const {
  const std::string line = fmt::format("plugin {}: {}", record.path, record.reason);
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
  const size_t explicit_count = paths.size() - (options_.use_default_dir ? 1 : 0);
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
  const std::string path = canonical_or_same(path_in);
  for (auto& record : records_) {
    if (record.path == path && record.status == PluginStatus::Ok) return record;
  }
  std::erase_if(records_, [&](const PluginRecord& record) { return record.path == path; });
  records_.push_back(PluginRecord{});
  PluginRecord& record = records_.back();
  record.path = path;
  record.name = fs::path(path).stem().string();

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
  loaded_.emplace(record.name, std::move(plugin));
  return record;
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

Result<Device> PluginHost::open_device(std::string_view plugin_name, const std::string& config) {
  auto it = loaded_.find(plugin_name);
  if (it == loaded_.end()) return make_error("device plugin '{}': not loaded", plugin_name);
  const std::shared_ptr<LoadedPlugin>& plugin = it->second;
  if (plugin->info.kind != DX_PLUGIN_KIND_DEVICE) {
    return make_error("plugin '{}': not a device plugin", plugin_name);
  }
  char error[kErrorCapacity] = {0};
  dx_device handle = nullptr;
  const dx_result result =
      plugin->info.device->open(plugin->state, config.c_str(), &handle, error, sizeof(error) - 1);
  if (result != DX_OK || handle == nullptr) {
    return make_error("device plugin '{}' (config \"{}\"): {}", plugin_name, config,
                      reason_or_code(error, result == DX_OK ? DX_ERROR : result));
  }
  Device device;
  device.plugin_ = plugin;
  device.api_ = plugin->info.device;
  device.handle_ = handle;
  device.plugin_name_ = std::string(plugin_name);
  return device;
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
    other.api_ = nullptr;
    other.handle_ = nullptr;
  }
  return *this;
}

Device::~Device() { close(); }

void Device::close() {
  if (handle_ != nullptr) api_->close(handle_);
  handle_ = nullptr;
  api_ = nullptr;
  plugin_.reset();  // may unload the library when the host already let go of it
}

dx_device_status Device::status(std::string* reason) const {
  if (handle_ == nullptr) {
    if (reason) *reason = "not open";
    return DX_DEVICE_CLOSED;
  }
  char text[kErrorCapacity] = {0};
  const dx_device_status status = api_->status(handle_, text, sizeof(text) - 1);
  if (reason) *reason = std::string(text, strnlen(text, sizeof(text)));
  return status;
}

uint32_t Device::channel_count() const { return handle_ ? api_->channel_count(handle_) : 0; }

Result<dx_channel_info> Device::channel_info(uint32_t index) const {
  if (handle_ == nullptr) return make_error("device '{}': not open", plugin_name_);
  dx_channel_info info{};
  info.struct_size = sizeof(info);
  const dx_result result = api_->channel_info(handle_, index, &info);
  if (result != DX_OK) {
    return make_error("device '{}' channel {}: {}", plugin_name_, index, result_name(result));
  }
  info.name[DX_NAME_CAPACITY - 1] = '\0';
  info.frame[DX_NAME_CAPACITY - 1] = '\0';
  return info;
}

std::vector<dx_channel_info> Device::channels() const {
  std::vector<dx_channel_info> channels;
  const uint32_t count = channel_count();
  for (uint32_t i = 0; i < count; ++i) {
    if (auto info = channel_info(i)) channels.push_back(*info);
  }
  return channels;
}

Result<uint32_t> Device::read(std::span<dx_sample> out, uint32_t timeout_ms) {
  if (handle_ == nullptr) return make_error("device '{}': not open", plugin_name_);
  if (out.empty()) return 0u;
  out[0].struct_size = sizeof(dx_sample);  // tells the plugin the element size of the array
  uint32_t count = 0;
  const uint32_t capacity = static_cast<uint32_t>(std::min<size_t>(out.size(), UINT32_MAX));
  const dx_result result = api_->read(handle_, out.data(), capacity, &count, timeout_ms);
  if (result != DX_OK) {
    std::string reason;
    status(&reason);
    return make_error("device '{}': read failed ({}){}{}", plugin_name_, result_name(result),
                      reason.empty() ? "" : ": ", reason);
  }
  return std::min(count, capacity);
}

}  // namespace dx

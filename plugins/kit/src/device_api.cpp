// The one dx_device_api of the kit: C in, C++ Device inside, nothing thrown across.
#include <deixis/kit/device.hpp>

#include <time.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <new>

namespace dx::kit {
namespace {

struct PluginState {
  const Driver* driver = nullptr;
  Host host;
};

Device* as_device(dx_device handle) { return reinterpret_cast<Device*>(handle); }

// Runs `body`, turning any exception into DX_ERROR with the reason (when there is a buffer).
template <typename Body>
dx_result guarded(char* error, size_t capacity, Body&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    copy_text(error, capacity, "out of memory");
  } catch (const std::exception& e) {
    copy_text(error, capacity, e.what());
  } catch (...) {
    copy_text(error, capacity, "internal error");
  }
  return DX_ERROR;
}

dx_result api_open(void* plugin_state, const char* config, dx_device* out_device, char* error, size_t capacity) {
  if (plugin_state == nullptr || out_device == nullptr) return DX_INVALID_ARGUMENT;
  *out_device = nullptr;
  const auto* state = static_cast<const PluginState*>(plugin_state);
  return guarded(error, capacity, [&] {
    std::unique_ptr<Device> device;
    std::string message;
    const dx_result r = state->driver->open(state->host, config != nullptr ? config : "", device, message);
    if (r != DX_OK || device == nullptr) {
      copy_text(error, capacity, message.empty() ? "open failed" : message);
      return r != DX_OK ? r : DX_ERROR;
    }
    *out_device = reinterpret_cast<dx_device>(device.release());
    return DX_OK;
  });
}

void api_close(dx_device device) {
  try {
    delete as_device(device);
  } catch (...) {  // a destructor that throws must not take the host down
  }
}

dx_device_status api_status(dx_device handle, char* reason, size_t capacity) {
  if (handle == nullptr) {
    copy_text(reason, capacity, "no device");
    return DX_DEVICE_CLOSED;
  }
  try {
    std::string text;
    const dx_device_status status = as_device(handle)->status(text);
    copy_text(reason, capacity, text);
    return status;
  } catch (...) {
    copy_text(reason, capacity, "status failed");
    return DX_DEVICE_FAILED;
  }
}

uint32_t api_channel_count(dx_device handle) {
  if (handle == nullptr) return 0;
  try {
    return static_cast<uint32_t>(as_device(handle)->channels().size());
  } catch (...) {
    return 0;
  }
}

dx_result api_channel_info(dx_device handle, uint32_t index, dx_channel_info* out) {
  if (handle == nullptr || out == nullptr || out->struct_size < sizeof(dx_channel_info)) return DX_INVALID_ARGUMENT;
  return guarded(nullptr, 0, [&] {
    const std::vector<dx_channel_info> channels = as_device(handle)->channels();
    if (index >= channels.size()) return DX_NOT_FOUND;
    *out = channels[index];
    out->struct_size = sizeof(dx_channel_info);
    out->index = index;
    return DX_OK;
  });
}

dx_result api_read(dx_device handle, dx_sample* samples, uint32_t capacity, uint32_t* out_count, uint32_t timeout_ms) {
  if (out_count != nullptr) *out_count = 0;
  if (handle == nullptr || out_count == nullptr || (capacity > 0 && samples == nullptr)) return DX_INVALID_ARGUMENT;
  // ABI 2 only: the host states its element size in the first sample.
  if (capacity > 0 && samples[0].struct_size != sizeof(dx_sample)) return DX_INVALID_ARGUMENT;
  return guarded(nullptr, 0, [&] {
    uint32_t count = 0;
    const dx_result r = as_device(handle)->read(std::span<dx_sample>(samples, capacity), count, timeout_ms);
    *out_count = count <= capacity ? count : capacity;
    for (uint32_t i = 0; i < *out_count; ++i) samples[i].struct_size = sizeof(dx_sample);
    return r;
  });
}

dx_result api_command(dx_device handle, const char* name, const char* args, char* reply, size_t capacity) {
  if (handle == nullptr || name == nullptr) return DX_INVALID_ARGUMENT;
  Device* device = as_device(handle);
  return guarded(reply, capacity, [&] {
    std::string text;
    dx_result r = DX_OK;
    if (std::strcmp(name, "stats") == 0) {
      text = "errors=" + std::to_string(device->errors.load()) + " dropped=" + std::to_string(device->dropped.load());
    } else if (std::strcmp(name, "priority") == 0) {
      text = device->reader_priority();
    } else {
      r = device->command(name, args != nullptr ? args : "", text);
    }
    copy_text(reply, capacity, text);
    return r;
  });
}

uint32_t api_config_key_count(void* plugin_state) {
  const auto* state = static_cast<const PluginState*>(plugin_state);
  return state != nullptr ? static_cast<uint32_t>(state->driver->keys.size()) : 0;
}

dx_result api_config_key(void* plugin_state, uint32_t index, dx_config_key* out) {
  const auto* state = static_cast<const PluginState*>(plugin_state);
  if (state == nullptr || out == nullptr || out->struct_size < sizeof(dx_config_key)) return DX_INVALID_ARGUMENT;
  if (index >= state->driver->keys.size()) return DX_NOT_FOUND;
  *out = state->driver->keys[index];
  out->struct_size = sizeof(dx_config_key);
  return DX_OK;
}

int32_t api_present(void* plugin_state, const char* config) {
  const auto* state = static_cast<const PluginState*>(plugin_state);
  if (state == nullptr || state->driver->present == nullptr) return -1;
  try {
    return state->driver->present(config != nullptr ? config : "");
  } catch (...) {
    return -1;
  }
}

const dx_device_api kApi = {
    sizeof(dx_device_api), api_open,    api_close,            api_status,     api_channel_count, api_channel_info,
    api_read,              api_command, api_config_key_count, api_config_key, api_present,
};

void shutdown_plugin(void* state) { delete static_cast<PluginState*>(state); }

}  // namespace

void DeviceState::set(dx_device_status status, std::string reason) {
  std::lock_guard lock(mutex_);
  status_ = status;
  reason_ = std::move(reason);
}

dx_device_status DeviceState::get(std::string& reason) const {
  std::lock_guard lock(mutex_);
  reason = reason_;
  return status_;
}

dx_device_status DeviceState::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

dx_result Device::command(const std::string& name, const std::string&, std::string& reply) {
  reply = "command '" + name + "' not supported";
  return DX_NOT_SUPPORTED;
}

void Device::set_reader_priority(std::string text) {
  std::lock_guard lock(priority_mutex_);
  reader_priority_ = std::move(text);
}

std::string Device::reader_priority() const {
  std::lock_guard lock(priority_mutex_);
  return reader_priority_;
}

const dx_device_api* device_api() { return &kApi; }

dx_result init_plugin(const Driver* driver, const dx_host_info* host, void** out_state, char* error, size_t capacity) {
  if (driver == nullptr || host == nullptr || host->struct_size < sizeof(dx_host_info) || out_state == nullptr ||
      host->get_host_proc == nullptr) {
    copy_text(error, capacity, "host info missing or too small");
    return DX_INVALID_ARGUMENT;
  }
  auto* state = new (std::nothrow) PluginState;
  if (state == nullptr) return DX_ERROR;
  state->driver = driver;
  state->host.handle = host->host;
  state->host.log_fn = reinterpret_cast<dx_log_fn>(host->get_host_proc("dx_log"));
  *out_state = state;
  return DX_OK;
}

dx_result negotiate(const dx_negotiate_request* request, dx_plugin_info* info, const Driver* driver, InitFn init) {
  if (request == nullptr || info == nullptr || driver == nullptr || request->struct_size < sizeof(dx_negotiate_request) ||
      info->struct_size < sizeof(dx_plugin_info))
    return DX_INVALID_ARGUMENT;
  info->abi_version = DX_ABI_VERSION;  // the version wanted, also when refused
  if (request->min_abi_version > DX_ABI_VERSION || request->max_abi_version < DX_ABI_VERSION) return DX_ABI_MISMATCH;
  info->kind = DX_PLUGIN_KIND_DEVICE;
  info->name = driver->name;
  info->version = driver->version;
  info->init = init;
  info->shutdown = shutdown_plugin;
  info->device = &kApi;
  return DX_OK;
}

dx_channel_info make_channel(dx_channel_type type, const std::string& name, const std::string& frame, float rate_hz,
                             uint32_t analog_count, const std::string& units) {
  dx_channel_info info;
  std::memset(&info, 0, sizeof(info));
  info.struct_size = sizeof(info);
  info.type = type;
  info.analog_count = analog_count;
  info.rate_hz = rate_hz;
  copy_text(info.name, DX_NAME_CAPACITY, name);
  copy_text(info.frame, DX_NAME_CAPACITY, frame);
  copy_text(info.units, DX_UNITS_CAPACITY, units);
  return info;
}

dx_sample make_sample(uint32_t channel, dx_channel_type type, uint64_t timestamp_ns) {
  dx_sample sample;
  std::memset(&sample, 0, sizeof(sample));
  sample.struct_size = sizeof(sample);
  sample.channel = channel;
  sample.type = type;
  sample.timestamp_ns = timestamp_ns;
  sample.quality = DX_QUALITY_UNKNOWN;
  return sample;
}

void copy_text(char* out, size_t capacity, const std::string& text) {
  if (out == nullptr || capacity == 0) return;
  std::snprintf(out, capacity, "%s", text.c_str());
}

uint64_t monotonic_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<uint64_t>(now.tv_sec) * 1000000000ull + static_cast<uint64_t>(now.tv_nsec);
}

}  // namespace dx::kit

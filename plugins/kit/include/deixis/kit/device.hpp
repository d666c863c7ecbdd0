// A device driver as a small C++ class; the kit turns it into the C ABI (dx_device_api).
//
//   class ThreeSpace final : public dx::kit::Device { ... };
//   dx_result open_threespace(const dx::kit::Host& host, const char* config,
//                             std::unique_ptr<dx::kit::Device>& out, std::string& error);
//   constexpr dx_config_key kKeys[] = {...};
//   constexpr dx::kit::Driver kDriver{"threespace", "1.0.0", kKeys, open_threespace, threespace_present};
//   DX_KIT_DEVICE_PLUGIN(kDriver)
//
// The kit's dx_device_api checks every pointer and struct size the host passes, copies strings
// into the host's buffers (truncated, NUL-terminated), catches every exception (never across the
// ABI) and answers the "stats" command for every driver: "errors=N dropped=M" from the counters
// below, which `deixis devices probe` adds to what it reports, and the "priority" command: the
// scheduling its reader thread got (reader_thread.hpp).
#ifndef DEIXIS_KIT_DEVICE_HPP
#define DEIXIS_KIT_DEVICE_HPP

#include <deixis/plugin.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

namespace dx::kit {

// The host functions a driver may use (logging), looked up at init.
struct Host {
  dx_host handle = nullptr;
  dx_log_fn log_fn = nullptr;
  void log(dx_log_level level, const std::string& message) const {
    if (log_fn != nullptr) log_fn(handle, level, message.c_str());
  }
};

// Status and reason, readable from the host thread while a reader thread writes them.
class DeviceState {
 public:
  void set(dx_device_status status, std::string reason);
  dx_device_status get(std::string& reason) const;
  dx_device_status status() const;

 private:
  mutable std::mutex mutex_;
  dx_device_status status_ = DX_DEVICE_CONNECTING;
  std::string reason_ = "connecting";
};

class Device {
 public:
  virtual ~Device() = default;
  virtual dx_device_status status(std::string& reason) const = 0;
  // The channels now; index i describes channel i (index and struct_size are filled in by the kit).
  virtual std::vector<dx_channel_info> channels() const = 0;
  // Drains pending samples into `out` (never blocking longer than timeout_ms); sets `count`.
  // Returns DX_OK, DX_CHANNELS_CHANGED (the samples are valid, the list changed) or
  // DX_DEVICE_LOST (nothing more will come; the host may reopen).
  virtual dx_result read(std::span<dx_sample> out, uint32_t& count, uint32_t timeout_ms) = 0;
  // A host -> device command; the default knows none. "stats" is answered by the kit.
  virtual dx_result command(const std::string& name, const std::string& args, std::string& reply);

  // Malformed input (bad checksum, garbage, truncated packets) skipped, and samples dropped
  // because the host read too slowly. Drivers count; the kit reports them through "stats".
  std::atomic<uint64_t> errors{0};
  std::atomic<uint64_t> dropped{0};

  // What prepare_reader_thread gave the reader, set by the reader thread; "priority" answers it.
  void set_reader_priority(std::string text);
  std::string reader_priority() const;

 private:
  mutable std::mutex priority_mutex_;
  std::string reader_priority_ = "no reader thread";
};

// open(): DX_INVALID_ARGUMENT for a wrong config (the host does not retry), DX_DEVICE_LOST or
// DX_ERROR when the hardware is absent or busy (the host retries). `error` says why.
using OpenFn = dx_result (*)(const Host& host, const char* config, std::unique_ptr<Device>& out,
                             std::string& error);
// present(): 1 the hardware of this config is there, 0 it is not, -1 cannot tell.
using PresentFn = int32_t (*)(const char* config);

struct Driver {
  const char* name;
  const char* version;
  std::span<const dx_config_key> keys;
  OpenFn open;
  PresentFn present = nullptr;  // null: -1
};

// The dx_device_api the kit implements over Device (one table for every driver).
const dx_device_api* device_api();

using InitFn = dx_result (*)(const dx_host_info*, void**, char*, size_t);
// The body of dx_plugin_negotiate for a device plugin speaking ABI 2; `init` is the plugin's
// init, which calls init_plugin with the same driver (DX_KIT_DEVICE_PLUGIN writes both).
dx_result negotiate(const dx_negotiate_request* request, dx_plugin_info* info, const Driver* driver, InitFn init);
dx_result init_plugin(const Driver* driver, const dx_host_info* host, void** state, char* error, size_t capacity);

// Fills a channel description (the rest zeroed).
dx_channel_info make_channel(dx_channel_type type, const std::string& name, const std::string& frame,
                             float rate_hz, uint32_t analog_count = 0, const std::string& units = "");
// A zeroed ABI 2 sample of one channel, quality unknown.
dx_sample make_sample(uint32_t channel, dx_channel_type type, uint64_t timestamp_ns);

// Writes `text` into a caller-owned buffer (truncated, always NUL-terminated).
void copy_text(char* out, size_t capacity, const std::string& text);

// CLOCK_MONOTONIC in nanoseconds: the host's clock for dx_sample.timestamp_ns.
uint64_t monotonic_ns();

}  // namespace dx::kit

// The plugin's one exported symbol, for a dx::kit::Driver with static storage.
#define DX_KIT_DEVICE_PLUGIN(driver)                                                              \
  namespace {                                                                                     \
  dx_result dx_kit_init(const dx_host_info* host, void** state, char* error, size_t capacity) {   \
    return ::dx::kit::init_plugin(&(driver), host, state, error, capacity);                       \
  }                                                                                               \
  }                                                                                               \
  extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request, \
                                                            dx_plugin_info* info) {              \
    return ::dx::kit::negotiate(request, info, &(driver), dx_kit_init);                           \
  }

#endif  // DEIXIS_KIT_DEVICE_HPP

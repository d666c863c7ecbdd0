// sim_device: synthesizes timestamped samples like a body-worn sensor rig would deliver.
//
// Channels: 0..4 orientation (spine, head, right_upper_arm, right_forearm, right_hand; unit
// quaternions in the "y_up" frame), 5 analog "glove" (15 flexion values in [0, 1]), 6 button
// "buttons" (code 1 pressed once a second, released half a second later).
//
// Config string, space-separated key=value:
//   rate=120        sample frames per second (1..1000)
//   seed=1          varies the synthetic motion
//   clock=monotonic timestamps from CLOCK_MONOTONIC; frames become due as time passes
//   clock=virtual   every read delivers the next `frames` frames, timestamps 0, 1/rate, ...
//                   (deterministic, for tests and headless runs)
//   frames=1        frames per read in virtual mode (1..64)
//   fail_after=N    simulate an unplug after N frames (read returns DX_DEVICE_LOST)
//
// Like the serial drivers it stands in for, a device goes reset -> sync -> streaming: the first
// read performs the reset, the second the sync, and only then are samples delivered. status()
// reports each state with a reason.
#include <deixis/plugin.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <new>
#include <string>

namespace {

constexpr uint32_t kOrientationChannels = 5;
constexpr uint32_t kGloveChannel = 5;
constexpr uint32_t kButtonChannel = 6;
constexpr uint32_t kChannelCount = 7;
constexpr uint32_t kGloveValues = 15;
constexpr size_t kMaxQueuedSamples = 8192;  // about 1 s at 1 kHz: older samples are dropped
constexpr const char* kOrientationNames[kOrientationChannels] = {
    "spine", "head", "right_upper_arm", "right_forearm", "right_hand"};

struct PluginState {
  dx_host host = nullptr;
  dx_log_fn log = nullptr;
};

enum class Phase { Reset, Sync, Streaming, Failed };

struct Config {
  double rate = 120.0;
  uint64_t seed = 1;
  bool virtual_clock = false;
  uint32_t frames_per_read = 1;
  uint64_t fail_after = 0;  // 0: never
};

struct SimDevice {
  Config config;
  PluginState* plugin = nullptr;
  Phase phase = Phase::Reset;
  uint64_t start_ns = 0;       // time of frame 0
  uint64_t next_frame = 0;     // index of the next frame to synthesize
  double frequency[kOrientationChannels] = {};
  double phase_offset[kOrientationChannels] = {};
  std::deque<dx_sample> queue;
  std::string reason = "reset: waiting for the device to answer";
};

void copy_text(char* out, size_t capacity, const std::string& text) {
  if (out == nullptr || capacity == 0) return;
  std::snprintf(out, capacity, "%s", text.c_str());
}

uint64_t monotonic_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<uint64_t>(now.tv_sec) * 1000000000ull + static_cast<uint64_t>(now.tv_nsec);
}

// splitmix64: a tiny deterministic generator for the per-channel motion parameters.
uint64_t next_random(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double next_unit(uint64_t& state) { return static_cast<double>(next_random(state) >> 11) * 0x1.0p-53; }

bool parse_number(const std::string& text, double min, double max, double& out) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(value)) return false;
  if (value < min || value > max) return false;
  out = value;
  return true;
}

// Parses "key=value key=value"; on failure writes one line naming the key and the reason.
bool parse_config(const char* text, Config& config, std::string& error) {
  const std::string all = text != nullptr ? text : "";
  size_t pos = 0;
  while (pos < all.size()) {
    const size_t start = all.find_first_not_of(" \t", pos);
    if (start == std::string::npos) break;
    const size_t end = std::min(all.find_first_of(" \t", start), all.size());
    const std::string item = all.substr(start, end - start);
    pos = end;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      error = "config item '" + item + "' is not key=value";
      return false;
    }
    const std::string key = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    double number = 0;
    if (key == "rate") {
      if (!parse_number(value, 1, 1000, number)) {
        error = "rate=" + value + ": expected a number of Hz in 1..1000";
        return false;
      }
      config.rate = number;
    } else if (key == "seed") {
      if (!parse_number(value, 0, 4294967295.0, number) || number != std::floor(number)) {
        error = "seed=" + value + ": expected an integer >= 0";
        return false;
      }
      config.seed = static_cast<uint64_t>(number);
    } else if (key == "clock") {
      if (value != "monotonic" && value != "virtual") {
        error = "clock=" + value + ": expected monotonic or virtual";
        return false;
      }
      config.virtual_clock = value == "virtual";
    } else if (key == "frames") {
      if (!parse_number(value, 1, 64, number) || number != std::floor(number)) {
        error = "frames=" + value + ": expected an integer in 1..64";
        return false;
      }
      config.frames_per_read = static_cast<uint32_t>(number);
    } else if (key == "fail_after") {
      if (!parse_number(value, 1, 1e12, number) || number != std::floor(number)) {
        error = "fail_after=" + value + ": expected an integer >= 1";
        return false;
      }
      config.fail_after = static_cast<uint64_t>(number);
    } else {
      error = "unknown config key '" + key + "' (known: rate, seed, clock, frames, fail_after)";
      return false;
    }
  }
  return true;
}

void log(const SimDevice& device, dx_log_level level, const std::string& message) {
  if (device.plugin != nullptr && device.plugin->log != nullptr) {
    device.plugin->log(device.plugin->host, level, message.c_str());
  }
}

uint64_t frame_time_ns(const SimDevice& device, uint64_t frame) {
  return device.start_ns + static_cast<uint64_t>(std::llround(static_cast<double>(frame) * 1e9 / device.config.rate));
}

dx_sample make_sample(uint32_t channel, dx_channel_type type, uint64_t timestamp_ns) {
  dx_sample sample;
  std::memset(&sample, 0, sizeof(sample));
  sample.struct_size = sizeof(dx_sample);
  sample.channel = channel;
  sample.type = type;
  sample.timestamp_ns = timestamp_ns;
  return sample;
}

// One frame: an orientation per sensor (a swing about a tilted axis), the glove, and button
// edges. Everything is a function of the frame index, so virtual-clock runs repeat exactly.
void synthesize_frame(SimDevice& device, uint64_t frame) {
  const uint64_t timestamp = frame_time_ns(device, frame);
  const double t = static_cast<double>(frame) / device.config.rate;
  for (uint32_t c = 0; c < kOrientationChannels; ++c) {
    const double angle = 0.6 * std::sin(2.0 * M_PI * device.frequency[c] * t + device.phase_offset[c]);
    double ax = 0.3 + 0.1 * c, ay = 1.0, az = 0.2 * std::cos(device.phase_offset[c]);
    const double length = std::sqrt(ax * ax + ay * ay + az * az);
    ax /= length, ay /= length, az /= length;
    const double s = std::sin(angle / 2.0);
    dx_sample sample = make_sample(c, DX_CHANNEL_ORIENTATION, timestamp);
    sample.data.orientation[0] = static_cast<float>(ax * s);
    sample.data.orientation[1] = static_cast<float>(ay * s);
    sample.data.orientation[2] = static_cast<float>(az * s);
    sample.data.orientation[3] = static_cast<float>(std::cos(angle / 2.0));
    device.queue.push_back(sample);
  }
  dx_sample glove = make_sample(kGloveChannel, DX_CHANNEL_ANALOG, timestamp);
  glove.data.analog.count = kGloveValues;
  for (uint32_t i = 0; i < kGloveValues; ++i) {
    glove.data.analog.values[i] =
        static_cast<float>(0.5 + 0.5 * std::sin(2.0 * M_PI * 0.25 * t + 0.4 * i + device.phase_offset[0]));
  }
  device.queue.push_back(glove);
  const uint64_t per_second = static_cast<uint64_t>(std::llround(device.config.rate));
  const uint64_t in_second = per_second > 0 ? frame % per_second : 0;
  if (in_second == 0 || in_second == per_second / 2) {
    dx_sample button = make_sample(kButtonChannel, DX_CHANNEL_BUTTON, timestamp);
    button.data.button.code = 1;
    button.data.button.pressed = in_second == 0 ? 1u : 0u;
    device.queue.push_back(button);
  }
  while (device.queue.size() > kMaxQueuedSamples) device.queue.pop_front();
}

// Moves the reset -> sync -> streaming state machine one step; returns true when streaming.
bool advance_handshake(SimDevice& device) {
  switch (device.phase) {
    case Phase::Reset:
      device.phase = Phase::Sync;
      device.reason = "sync: aligning to the first frame";
      return false;
    case Phase::Sync:
      device.phase = Phase::Streaming;
      device.reason = "streaming at " + std::to_string(device.config.rate) + " Hz";
      device.start_ns = device.config.virtual_clock ? 0 : monotonic_ns();
      log(device, DX_LOG_DEBUG, "synchronised, " + device.reason);
      return true;
    case Phase::Streaming: return true;
    case Phase::Failed: return false;
  }
  return false;
}

void synthesize_due_frames(SimDevice& device, uint32_t timeout_ms) {
  uint64_t last_due = 0;
  if (device.config.virtual_clock) {
    last_due = device.next_frame + device.config.frames_per_read;
  } else {
    uint64_t now = monotonic_ns();
    const uint64_t next_time = frame_time_ns(device, device.next_frame);
    if (now < next_time && timeout_ms > 0 && device.queue.empty()) {
      // Wait for the next frame, but no longer than the caller allows.
      const uint64_t wait = std::min<uint64_t>(next_time - now, uint64_t(timeout_ms) * 1000000ull);
      timespec pause{static_cast<time_t>(wait / 1000000000ull), static_cast<long>(wait % 1000000000ull)};
      nanosleep(&pause, nullptr);
      now = monotonic_ns();
    }
    const double elapsed = static_cast<double>(now - std::min(now, device.start_ns)) * 1e-9;
    last_due = static_cast<uint64_t>(std::floor(elapsed * device.config.rate)) + 1;
    // After a long pause only the last second of frames is kept, as a real queue would.
    const uint64_t keep = static_cast<uint64_t>(device.config.rate) + 1;
    if (last_due > device.next_frame + keep) device.next_frame = last_due - keep;
  }
  for (; device.next_frame < last_due; ++device.next_frame) {
    if (device.config.fail_after != 0 && device.next_frame >= device.config.fail_after) {
      device.phase = Phase::Failed;
      device.reason = "simulated unplug after " + std::to_string(device.config.fail_after) + " frames";
      log(device, DX_LOG_WARN, device.reason);
      return;
    }
    synthesize_frame(device, device.next_frame);
  }
}

// ---- dx_device_api ----------------------------------------------------------------------------

dx_result sim_open(void* plugin_state, const char* config_text, dx_device* out_device, char* error,
                   size_t error_capacity) {
  if (out_device == nullptr) return DX_INVALID_ARGUMENT;
  *out_device = nullptr;
  Config config;
  std::string message;
  if (!parse_config(config_text, config, message)) {
    copy_text(error, error_capacity, message);
    return DX_INVALID_ARGUMENT;
  }
  auto* device = new (std::nothrow) SimDevice;
  if (device == nullptr) {
    copy_text(error, error_capacity, "out of memory");
    return DX_ERROR;
  }
  device->config = config;
  device->plugin = static_cast<PluginState*>(plugin_state);
  uint64_t random = config.seed;
  for (uint32_t c = 0; c < kOrientationChannels; ++c) {
    device->frequency[c] = 0.2 + 0.6 * next_unit(random);
    device->phase_offset[c] = 2.0 * M_PI * next_unit(random);
  }
  log(*device, DX_LOG_DEBUG, "opened with \"" + std::string(config_text ? config_text : "") + "\"");
  *out_device = reinterpret_cast<dx_device>(device);
  return DX_OK;
}

SimDevice* as_device(dx_device device) { return reinterpret_cast<SimDevice*>(device); }

void sim_close(dx_device device) { delete as_device(device); }

dx_device_status sim_status(dx_device handle, char* reason, size_t reason_capacity) {
  SimDevice* device = as_device(handle);
  if (device == nullptr) {
    copy_text(reason, reason_capacity, "no device");
    return DX_DEVICE_CLOSED;
  }
  copy_text(reason, reason_capacity, device->reason);
  switch (device->phase) {
    case Phase::Reset:
    case Phase::Sync: return DX_DEVICE_CONNECTING;
    case Phase::Streaming: return DX_DEVICE_STREAMING;
    case Phase::Failed: return DX_DEVICE_FAILED;
  }
  return DX_DEVICE_FAILED;
}

uint32_t sim_channel_count(dx_device) { return kChannelCount; }

dx_result sim_channel_info(dx_device handle, uint32_t index, dx_channel_info* out) {
  SimDevice* device = as_device(handle);
  if (device == nullptr || out == nullptr || out->struct_size < sizeof(dx_channel_info)) {
    return DX_INVALID_ARGUMENT;
  }
  if (index >= kChannelCount) return DX_NOT_FOUND;
  std::memset(out, 0, sizeof(dx_channel_info));
  out->struct_size = sizeof(dx_channel_info);
  out->index = index;
  out->rate_hz = static_cast<float>(device->config.rate);
  if (index < kOrientationChannels) {
    out->type = DX_CHANNEL_ORIENTATION;
    copy_text(out->name, DX_NAME_CAPACITY, kOrientationNames[index]);
    copy_text(out->frame, DX_NAME_CAPACITY, "y_up");
  } else if (index == kGloveChannel) {
    out->type = DX_CHANNEL_ANALOG;
    out->analog_count = kGloveValues;
    copy_text(out->name, DX_NAME_CAPACITY, "glove");
  } else {
    out->type = DX_CHANNEL_BUTTON;
    copy_text(out->name, DX_NAME_CAPACITY, "buttons");
  }
  return DX_OK;
}

dx_result sim_read(dx_device handle, dx_sample* out_samples, uint32_t capacity, uint32_t* out_count,
                   uint32_t timeout_ms) {
  SimDevice* device = as_device(handle);
  if (out_count != nullptr) *out_count = 0;
  if (device == nullptr || out_count == nullptr || (capacity > 0 && out_samples == nullptr)) {
    return DX_INVALID_ARGUMENT;
  }
  // The caller states its element size in the first sample; in ABI 1 it must be dx_sample's.
  if (capacity > 0 && out_samples[0].struct_size != sizeof(dx_sample)) return DX_INVALID_ARGUMENT;
  if (device->phase == Phase::Failed) return DX_DEVICE_LOST;
  if (!advance_handshake(*device)) return DX_OK;
  synthesize_due_frames(*device, timeout_ms);
  uint32_t count = 0;
  while (count < capacity && !device->queue.empty()) {
    out_samples[count++] = device->queue.front();
    device->queue.pop_front();
  }
  *out_count = count;
  if (count == 0 && device->phase == Phase::Failed) return DX_DEVICE_LOST;
  return DX_OK;
}

const dx_device_api kDeviceApi = {
    sizeof(dx_device_api), sim_open, sim_close, sim_status, sim_channel_count, sim_channel_info, sim_read,
};

// ---- plugin -------------------------------------------------------------------------------------

dx_result sim_init(const dx_host_info* host, void** out_state, char* error, size_t error_capacity) {
  if (host == nullptr || host->struct_size < sizeof(dx_host_info) || out_state == nullptr) {
    copy_text(error, error_capacity, "host info missing or too small");
    return DX_INVALID_ARGUMENT;
  }
  auto* state = new (std::nothrow) PluginState;
  if (state == nullptr) return DX_ERROR;
  state->host = host->host;
  state->log = reinterpret_cast<dx_log_fn>(host->get_host_proc("dx_log"));
  *out_state = state;
  return DX_OK;
}

void sim_shutdown(void* state) { delete static_cast<PluginState*>(state); }

}  // namespace

extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request,
                                                          dx_plugin_info* out_info) {
  if (request == nullptr || out_info == nullptr || request->struct_size < sizeof(dx_negotiate_request) ||
      out_info->struct_size < sizeof(dx_plugin_info)) {
    return DX_INVALID_ARGUMENT;
  }
  if (request->min_abi_version > DX_ABI_VERSION || request->max_abi_version < DX_ABI_VERSION) {
    out_info->abi_version = DX_ABI_VERSION;
    return DX_ABI_MISMATCH;
  }
  out_info->abi_version = DX_ABI_VERSION;
  out_info->kind = DX_PLUGIN_KIND_DEVICE;
  out_info->name = "sim_device";
  out_info->version = "1.0.0";
  out_info->init = sim_init;
  out_info->shutdown = sim_shutdown;
  out_info->device = &kDeviceApi;
  return DX_OK;
}

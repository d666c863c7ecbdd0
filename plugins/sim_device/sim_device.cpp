// sim_device: synthesizes timestamped samples like a body-worn sensor rig would deliver.
//
// Channels: 0..4 orientation (spine, head, right_upper_arm, right_forearm, right_hand; unit
// quaternions in the "y_up" frame), 5 analog "glove" (15 flexion values in [0, 1]), 6 button
// "buttons" (code 1 pressed once a second, released half a second later); with imu=1 also
// 7 accelerometer, 8 gyroscope, 9 magnetometer (raw vectors of the right hand sensor); with
// nunchuk_after=N a last analog channel "nunchuk" (stick x, y) appears after N frames, and
// that read returns DX_CHANNELS_CHANGED.
//
// ABI 2: every sample carries its frame number as `sequence`, a device clock in
// `device_time_ns` (frame time plus a fixed offset, as a sensor's own counter would), quality 1.
// Commands: "tare" (the current orientations become identity), "set_rate" "HZ", and the Wii
// remote's feedback "leds" "1 0 0 1" and "rumble" "SECONDS" (the scripted buttons stand in for
// a remote: both are checked and acknowledged, nothing lights up); others give
// DX_NOT_SUPPORTED. The config keys are in kKeys below (also listed by `deixis devices`):
//   rate=120 seed=1 clock=monotonic|virtual frames=1 fail_after=N imu=0 nunchuk_after=N
//   present_file=PATH (the "hardware" is plugged in while PATH exists: open fails without it,
//   a streaming device goes silent when it disappears, present() reports it)
//
// With motion=FILE (.bvh, .glb, .gltf) it is a simulated vest (dx::vest::SimulatedVest,
// docs/vest.md): the orientation channels are the vest's sites (vest=FILE, default the paper's
// five sites, the same as content/vests/paper.json), named by each site's `channel`, in each
// site's frame preset, reading what a sensor strapped there reads while the performer holds a
// T-pose (tpose_s), the optional extra poses (poses=tpose,arms_down), then plays the motion
// (holding its last frame, or loop=1), with noise_deg, bias_deg_per_s, mount_deg, heading_deg
// and latency_ms. The glove follows the motion's right-hand finger joints when it has them.
// buttons=t:code,... replaces the once-a-second button with scripted presses (codes by number or
// a remote button's name, "1.5:a"; buttons=none: no presses; each released
// 0.1 s later).
//
// Like the serial drivers it stands in for, a device goes reset -> sync -> streaming: the first
// read performs the reset, the second the sync, and only then are samples delivered. status()
// reports each state with a reason.
#include <deixis/plugin.h>

#include <optional>
#include <utility>
#include <vector>

#include "deixis/vest/simulated_vest.hpp"

#include <sys/stat.h>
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

constexpr uint32_t kOrientationChannels = 5;  // without motion=: the synthetic rig
constexpr uint32_t kImuChannels = 3;  // accelerometer, gyroscope, magnetometer
constexpr uint32_t kGloveValues = 15;
constexpr uint32_t kNunchukValues = 2;
constexpr size_t kMaxQueuedSamples = 8192;  // about 1 s at 1 kHz: older samples are dropped
constexpr uint64_t kDeviceClockOffsetNs = 5000000000ull;  // the sensor's counter started earlier
constexpr double kButtonHoldS = 0.1;                      // a scripted press lasts this long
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
  uint64_t fail_after = 0;     // 0: never
  bool imu = false;
  uint64_t nunchuk_after = 0;  // 0: never
  std::string present_file;    // "": always present
  std::string motion;          // "": the synthetic rig; else a simulated vest playing this file
  std::string vest;            // "": the built-in paper vest
  dx::vest::SimulatedVestOptions sim;
  std::vector<std::string> sim_keys;                // simulated-vest keys given (they need motion=)
  std::vector<std::pair<double, uint32_t>> buttons; // scripted presses: time (s), code
  bool scripted_buttons = false;
};

struct Quat {
  double x = 0, y = 0, z = 0, w = 1;
};

struct SimDevice {
  Config config;
  PluginState* plugin = nullptr;
  Phase phase = Phase::Reset;
  uint64_t base_ns = 0;        // time of frame base_frame (set_rate re-bases the clock)
  uint64_t base_frame = 0;
  uint64_t start_ns = 0;       // time of frame 0: the motion is a function of time since then
  uint64_t next_frame = 0;     // index of the next frame to synthesize
  double frequency[kOrientationChannels] = {};
  double phase_offset[kOrientationChannels] = {};
  Quat tare[kOrientationChannels];  // conjugates of the orientations at the last "tare"
  bool nunchuk = false;             // the late channel has appeared
  bool channels_changed = false;    // tell the host at the next read
  std::deque<dx_sample> queue;
  std::string reason = "reset: waiting for the device to answer";
  std::optional<dx::vest::SimulatedVest> vest;  // with motion=
  std::vector<Quat> vest_tare;                  // per vest site, like tare[]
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

bool file_exists(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0;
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

bool parse_integer(const std::string& text, double min, double max, uint64_t& out) {
  double number = 0;
  if (!parse_number(text, min, max, number) || number != std::floor(number)) return false;
  out = static_cast<uint64_t>(number);
  return true;
}

// A simulated-vest key: dx::vest::parse_sim_option checks it; remembered so that it can be
// refused without motion=.
bool sim_key(const char* key, const std::string& value, Config& config) {
  if (!dx::vest::parse_sim_option(key, value, config.sim).ok()) return false;
  config.sim_keys.emplace_back(key);
  return true;
}

// The Wii remote's buttons by name, with the wiimote plugin's codes (wiiuse's masks), so a
// scripted session reads "1.0:a,6.5:plus".
constexpr std::pair<const char*, uint32_t> kRemoteButtons[] = {
    {"two", 0x0001},  {"one", 0x0002},  {"b", 0x0004},     {"a", 0x0008},    {"minus", 0x0010}, {"home", 0x0080},
    {"left", 0x0100}, {"right", 0x0200}, {"down", 0x0400}, {"up", 0x0800},   {"plus", 0x1000}};

bool parse_button_code(const std::string& text, uint64_t& code) {
  for (const auto& [name, value] : kRemoteButtons)
    if (text == name) return code = value, true;
  return parse_integer(text, 0, 4294967295.0, code);
}

// "t:code,t:code" (a code is a number or a remote button's name): button presses at t seconds
// of stream time; "none": no button events at all.
bool parse_buttons(const std::string& text, Config& config) {
  config.buttons.clear();
  config.scripted_buttons = true;
  if (text == "none") return true;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t end = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, end - pos);
    const size_t colon = item.find(':');
    double t = 0;
    uint64_t code = 0;
    if (colon == std::string::npos || !parse_number(item.substr(0, colon), 0, 1e9, t) ||
        !parse_button_code(item.substr(colon + 1), code)) {
      return false;
    }
    config.buttons.emplace_back(t, static_cast<uint32_t>(code));
    pos = end + 1;
  }
  return !config.buttons.empty();
}

// ---- config keys: one table drives parsing and the descriptions the host lists ------------

struct KeyDesc {
  dx_config_key key;
  const char* expected;  // the error text after "key=value: "
  bool (*parse)(const std::string& value, Config& config);
};

const KeyDesc kKeys[] = {
    {{sizeof(dx_config_key), "rate", "float", "120", "sample frames per second, 1..1000"},
     "expected a number of Hz in 1..1000",
     [](const std::string& v, Config& c) { return parse_number(v, 1, 1000, c.rate); }},
    {{sizeof(dx_config_key), "seed", "int", "1", "varies the synthetic motion"},
     "expected an integer >= 0",
     [](const std::string& v, Config& c) { return parse_integer(v, 0, 4294967295.0, c.seed); }},
    {{sizeof(dx_config_key), "clock", "monotonic|virtual", "monotonic",
      "monotonic: frames become due as time passes; virtual: each read delivers the next `frames` frames, "
      "timestamps k/rate (deterministic)"},
     "expected monotonic or virtual",
     [](const std::string& v, Config& c) {
       c.virtual_clock = v == "virtual";
       return v == "monotonic" || v == "virtual";
     }},
    {{sizeof(dx_config_key), "frames", "int", "1", "frames per read with clock=virtual, 1..64"},
     "expected an integer in 1..64",
     [](const std::string& v, Config& c) {
       uint64_t n = 0;
       if (!parse_integer(v, 1, 64, n)) return false;
       c.frames_per_read = static_cast<uint32_t>(n);
       return true;
     }},
    {{sizeof(dx_config_key), "fail_after", "int", "", "simulate an unplug after N frames (read returns DX_DEVICE_LOST)"},
     "expected an integer >= 1",
     [](const std::string& v, Config& c) { return parse_integer(v, 1, 1e12, c.fail_after); }},
    {{sizeof(dx_config_key), "imu", "bool", "0", "1: raw accelerometer, gyroscope and magnetometer channels"},
     "expected 0 or 1",
     [](const std::string& v, Config& c) {
       c.imu = v == "1";
       return v == "0" || v == "1";
     }},
    {{sizeof(dx_config_key), "nunchuk_after", "int", "",
      "a channel 'nunchuk' appears after N frames (read returns DX_CHANNELS_CHANGED)"},
     "expected an integer >= 1",
     [](const std::string& v, Config& c) { return parse_integer(v, 1, 1e12, c.nunchuk_after); }},
    {{sizeof(dx_config_key), "present_file", "path", "",
      "the hardware is plugged in while this file exists (open fails, streaming goes silent without it)"},
     "expected a path",
     [](const std::string& v, Config& c) {
       c.present_file = v;
       return !v.empty();
     }},
    {{sizeof(dx_config_key), "motion", "path", "",
      "a .bvh/.glb/.gltf motion: the orientation channels become a simulated vest playing it (docs/vest.md)"},
     "expected a path",
     [](const std::string& v, Config& c) {
       c.motion = v;
       return !v.empty();
     }},
    {{sizeof(dx_config_key), "vest", "path", "", "the vest file giving the sites with motion= (default: the paper's "
                                                 "five sites, as content/vests/paper.json)"},
     "expected a path",
     [](const std::string& v, Config& c) {
       c.vest = v;
       c.sim_keys.emplace_back("vest");
       return !v.empty();
     }},
    {{sizeof(dx_config_key), "noise_deg", "float", "0", "white noise, RMS angle per sample in degrees (with motion=)"},
     "expected degrees in 0..45",
     [](const std::string& v, Config& c) { return sim_key("noise_deg", v, c); }},
    {{sizeof(dx_config_key), "bias_deg_per_s", "float", "0", "gyro bias drift per sensor, deg/s (with motion=)"},
     "expected deg/s in 0..10",
     [](const std::string& v, Config& c) { return sim_key("bias_deg_per_s", v, c); }},
    {{sizeof(dx_config_key), "mount_deg", "float", "0", "mounting error per sensor, degrees about a random axis (with motion=)"},
     "expected degrees in 0..180",
     [](const std::string& v, Config& c) { return sim_key("mount_deg", v, c); }},
    {{sizeof(dx_config_key), "heading_deg", "float", "0", "the performer's unknown heading about +Y, degrees (with motion=)"},
     "expected degrees in -360..360",
     [](const std::string& v, Config& c) { return sim_key("heading_deg", v, c); }},
    {{sizeof(dx_config_key), "latency_ms", "float", "0", "readings show the pose this long ago (with motion=)"},
     "expected milliseconds in 0..1000",
     [](const std::string& v, Config& c) { return sim_key("latency_ms", v, c); }},
    {{sizeof(dx_config_key), "tpose_s", "float", "2", "seconds of T-pose (the rest pose) before the motion (with motion=)"},
     "expected seconds in 0.1..60",
     [](const std::string& v, Config& c) { return sim_key("tpose_s", v, c); }},
    {{sizeof(dx_config_key), "settle_s", "float", "0", "then the motion's first frame held this long: the performer "
                                                   "settles into rest before demonstrating (with motion=)"},
     "expected seconds in 0..60",
     [](const std::string& v, Config& c) { return sim_key("settle_s", v, c); }},
    {{sizeof(dx_config_key), "poses", "list", "tpose", "calibration poses before the motion, 2 s each after the T-pose: "
                                                     "tpose or tpose,arms_down (with motion=)"},
     "expected tpose or tpose,arms_down",
     [](const std::string& v, Config& c) { return sim_key("poses", v, c); }},
    {{sizeof(dx_config_key), "loop", "bool", "0", "after the motion: 1 loops it, 0 holds its last frame (with motion=)"},
     "expected 0 or 1",
     [](const std::string& v, Config& c) { return sim_key("loop", v, c); }},
    {{sizeof(dx_config_key), "buttons", "list", "", "scripted presses t:code,... (t in seconds of stream time; each "
                                                   "released 0.1 s later; code a number or a Wii remote button: a, b, "
                                                   "plus, minus, home, one, two, up, down, left, right), or none, "
                                                   "instead of code 1 once a second"},
     "expected none or t:code,... with t >= 0 seconds and code an integer or a remote button's name",
     [](const std::string& v, Config& c) { return parse_buttons(v, c); }},
};
constexpr uint32_t kKeyCount = sizeof(kKeys) / sizeof(kKeys[0]);

std::string known_keys() {
  std::string names;
  for (const KeyDesc& desc : kKeys) names += (names.empty() ? "" : ", ") + std::string(desc.key.name);
  return names;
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
    const KeyDesc* desc = std::find_if(std::begin(kKeys), std::end(kKeys),
                                       [&](const KeyDesc& d) { return key == d.key.name; });
    if (desc == std::end(kKeys)) {
      error = "unknown config key '" + key + "' (known: " + known_keys() + ")";
      return false;
    }
    if (!desc->parse(value, config)) {
      error = key + "=" + value + ": " + desc->expected;
      return false;
    }
  }
  if (config.motion.empty() && !config.sim_keys.empty()) {
    error = config.sim_keys.front() + " needs motion=FILE (a simulated vest)";
    return false;
  }
  config.sim.rate_hz = config.rate;
  config.sim.seed = config.seed;
  return true;
}

void log(const SimDevice& device, dx_log_level level, const std::string& message) {
  if (device.plugin != nullptr && device.plugin->log != nullptr) {
    device.plugin->log(device.plugin->host, level, message.c_str());
  }
}

// Channels: the orientations, the glove, the buttons, then the optional IMU and Nunchuk.
uint32_t orientation_count(const SimDevice& device) {
  return device.vest ? static_cast<uint32_t>(device.vest->sites().size()) : kOrientationChannels;
}
uint32_t glove_channel(const SimDevice& device) { return orientation_count(device); }
uint32_t button_channel(const SimDevice& device) { return orientation_count(device) + 1; }
uint32_t base_channel_count(const SimDevice& device) { return orientation_count(device) + 2; }

uint32_t channel_count(const SimDevice& device) {
  return base_channel_count(device) + (device.config.imu ? kImuChannels : 0) + (device.nunchuk ? 1 : 0);
}
uint32_t nunchuk_channel(const SimDevice& device) { return channel_count(device) - 1; }

uint64_t frame_time_ns(const SimDevice& device, uint64_t frame) {
  const double since_base = static_cast<double>(frame - device.base_frame) * 1e9 / device.config.rate;
  return device.base_ns + static_cast<uint64_t>(std::llround(since_base));
}

dx_sample make_sample(uint32_t channel, dx_channel_type type, uint64_t frame, uint64_t timestamp_ns) {
  dx_sample sample;
  std::memset(&sample, 0, sizeof(sample));
  sample.struct_size = sizeof(dx_sample);
  sample.channel = channel;
  sample.type = type;
  sample.timestamp_ns = timestamp_ns;
  sample.sequence = frame;
  sample.device_time_ns = kDeviceClockOffsetNs + timestamp_ns;
  sample.quality = 1.0f;
  return sample;
}

Quat multiply(const Quat& a, const Quat& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

// A swing about a tilted axis: a function of time only, so virtual-clock runs repeat exactly.
Quat sensor_orientation(const SimDevice& device, uint32_t c, double t) {
  const double angle = 0.6 * std::sin(2.0 * M_PI * device.frequency[c] * t + device.phase_offset[c]);
  double ax = 0.3 + 0.1 * c, ay = 1.0, az = 0.2 * std::cos(device.phase_offset[c]);
  const double length = std::sqrt(ax * ax + ay * ay + az * az);
  const double s = std::sin(angle / 2.0) / length;
  return {ax * s, ay * s, az * s, std::cos(angle / 2.0)};
}

double frame_seconds(const SimDevice& device, uint64_t frame) {
  return static_cast<double>(frame_time_ns(device, frame) - device.start_ns) * 1e-9;
}

void push_vector(SimDevice& device, uint32_t channel, dx_channel_type type, uint64_t frame, uint64_t timestamp,
                 double x, double y, double z) {
  dx_sample sample = make_sample(channel, type, frame, timestamp);
  sample.data.vector[0] = static_cast<float>(x);
  sample.data.vector[1] = static_cast<float>(y);
  sample.data.vector[2] = static_cast<float>(z);
  device.queue.push_back(sample);
}

// Raw IMU readings of the right hand sensor: gravity plus a sway, a turn rate, the earth's field.
void synthesize_imu(SimDevice& device, uint64_t frame, uint64_t timestamp, double t) {
  const double sway = std::sin(2.0 * M_PI * device.frequency[4] * t + device.phase_offset[4]);
  const uint32_t imu = base_channel_count(device);
  push_vector(device, imu + 0, DX_CHANNEL_ACCELEROMETER, frame, timestamp, 0.8 * sway, 9.81, 0.1);
  push_vector(device, imu + 1, DX_CHANNEL_GYROSCOPE, frame, timestamp, 0.0,
              0.6 * 2.0 * M_PI * device.frequency[4] * std::cos(2.0 * M_PI * device.frequency[4] * t), 0.0);
  push_vector(device, imu + 2, DX_CHANNEL_MAGNETOMETER, frame, timestamp, 22.0, -40.0, 5.0 * sway);
}

Quat vest_reading(const SimDevice& device, const dx::vest::SimulatedFrame& f, uint32_t c) {
  const glm::quat& q = f.readings[c];
  return multiply(device.vest_tare[c], Quat{q.x, q.y, q.z, q.w});
}

void push_orientations(SimDevice& device, uint64_t frame, uint64_t timestamp, double t) {
  std::optional<dx::vest::SimulatedFrame> simulated;
  if (device.vest) simulated = device.vest->sample(t, frame);
  for (uint32_t c = 0; c < orientation_count(device); ++c) {
    const Quat q = simulated ? vest_reading(device, *simulated, c) : multiply(device.tare[c], sensor_orientation(device, c, t));
    dx_sample sample = make_sample(c, DX_CHANNEL_ORIENTATION, frame, timestamp);
    sample.data.orientation[0] = static_cast<float>(q.x);
    sample.data.orientation[1] = static_cast<float>(q.y);
    sample.data.orientation[2] = static_cast<float>(q.z);
    sample.data.orientation[3] = static_cast<float>(q.w);
    device.queue.push_back(sample);
  }
}

// The glove: the motion's finger flexion when it has finger joints, else a slow wave.
void push_glove(SimDevice& device, uint64_t frame, uint64_t timestamp, double t) {
  dx_sample glove = make_sample(glove_channel(device), DX_CHANNEL_ANALOG, frame, timestamp);
  glove.data.analog.count = kGloveValues;
  const std::vector<float> fingers = device.vest ? device.vest->glove(t) : std::vector<float>{};
  for (uint32_t i = 0; i < kGloveValues; ++i) {
    glove.data.analog.values[i] =
        i < fingers.size() ? fingers[i]
                           : static_cast<float>(0.5 + 0.5 * std::sin(2.0 * M_PI * 0.25 * t + 0.4 * i + device.phase_offset[0]));
  }
  device.queue.push_back(glove);
}

void push_button(SimDevice& device, uint64_t frame, uint64_t timestamp, uint32_t code, bool pressed) {
  dx_sample button = make_sample(button_channel(device), DX_CHANNEL_BUTTON, frame, timestamp);
  button.data.button.code = code;
  button.data.button.pressed = pressed ? 1u : 0u;
  device.queue.push_back(button);
}

// Button edges: scripted (buttons=) in the frame whose interval [t, t + 1/rate) holds the
// press or the release; else code 1 pressed once a second, released half a second later.
void push_buttons(SimDevice& device, uint64_t frame, uint64_t timestamp, double t) {
  if (device.config.scripted_buttons) {
    const double next = frame_seconds(device, frame + 1);  // the next frame's own time: no event twice
    for (const auto& [at, code] : device.config.buttons) {
      if (at >= t && at < next) push_button(device, frame, timestamp, code, true);
      if (at + kButtonHoldS >= t && at + kButtonHoldS < next) push_button(device, frame, timestamp, code, false);
    }
    return;
  }
  const uint64_t per_second = static_cast<uint64_t>(std::llround(device.config.rate));
  const uint64_t in_second = per_second > 0 ? frame % per_second : 0;
  if (in_second == 0 || in_second == per_second / 2) push_button(device, frame, timestamp, 1, in_second == 0);
}

// One frame: an orientation per sensor, the glove, button edges, and the optional channels.
void synthesize_frame(SimDevice& device, uint64_t frame) {
  const uint64_t timestamp = frame_time_ns(device, frame);
  const double t = frame_seconds(device, frame);
  push_orientations(device, frame, timestamp, t);
  push_glove(device, frame, timestamp, t);
  push_buttons(device, frame, timestamp, t);
  if (device.config.imu) synthesize_imu(device, frame, timestamp, t);
  if (device.config.nunchuk_after != 0 && frame >= device.config.nunchuk_after) {
    if (!device.nunchuk) {
      device.nunchuk = true;
      device.channels_changed = true;
      log(device, DX_LOG_INFO, "nunchuk plugged in");
    }
    dx_sample stick = make_sample(nunchuk_channel(device), DX_CHANNEL_ANALOG, frame, timestamp);
    stick.data.analog.count = kNunchukValues;
    stick.data.analog.values[0] = static_cast<float>(std::sin(t));
    stick.data.analog.values[1] = static_cast<float>(std::cos(t));
    device.queue.push_back(stick);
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
      device.base_ns = device.config.virtual_clock ? 0 : monotonic_ns();
      device.base_frame = 0;
      device.start_ns = device.base_ns;
      log(device, DX_LOG_DEBUG, "synchronised, " + device.reason);
      return true;
    case Phase::Streaming: return true;
    case Phase::Failed: return false;
  }
  return false;
}

// The index one past the last frame due now (monotonic clock), after an optional wait.
uint64_t due_frames_monotonic(SimDevice& device, uint32_t timeout_ms) {
  uint64_t now = monotonic_ns();
  const uint64_t next_time = frame_time_ns(device, device.next_frame);
  if (now < next_time && timeout_ms > 0 && device.queue.empty()) {
    // Wait for the next frame, but no longer than the caller allows.
    const uint64_t wait = std::min<uint64_t>(next_time - now, uint64_t(timeout_ms) * 1000000ull);
    timespec pause{static_cast<time_t>(wait / 1000000000ull), static_cast<long>(wait % 1000000000ull)};
    nanosleep(&pause, nullptr);
    now = monotonic_ns();
  }
  const double elapsed = static_cast<double>(now - std::min(now, device.base_ns)) * 1e-9;
  const uint64_t last_due = device.base_frame + static_cast<uint64_t>(std::floor(elapsed * device.config.rate)) + 1;
  // After a long pause only the last second of frames is kept, as a real queue would.
  const uint64_t keep = static_cast<uint64_t>(device.config.rate) + 1;
  if (last_due > device.next_frame + keep) device.next_frame = last_due - keep;
  return last_due;
}

void synthesize_due_frames(SimDevice& device, uint32_t timeout_ms) {
  const uint64_t last_due = device.config.virtual_clock ? device.next_frame + device.config.frames_per_read
                                                        : due_frames_monotonic(device, timeout_ms);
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

bool hardware_present(const Config& config) { return config.present_file.empty() || file_exists(config.present_file); }

dx::Result<dx::vest::SimulatedVest> load_simulated_vest(const Config& config) {
  dx::vest::VestFile vest = dx::vest::default_sim_vest();
  if (!config.vest.empty()) {
    auto loaded = dx::vest::load_vest(config.vest);
    if (!loaded) return loaded.error();
    vest = std::move(*loaded);
  }
  return dx::vest::SimulatedVest::load(config.motion, vest, config.sim);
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
  if (!hardware_present(config)) {
    copy_text(error, error_capacity, "no hardware: " + config.present_file + " does not exist");
    return DX_DEVICE_LOST;
  }
  auto* device = new (std::nothrow) SimDevice;
  if (device == nullptr) {
    copy_text(error, error_capacity, "out of memory");
    return DX_ERROR;
  }
  device->config = config;
  device->plugin = static_cast<PluginState*>(plugin_state);
  if (!config.motion.empty()) {
    auto vest = load_simulated_vest(config);
    if (!vest) {
      delete device;
      copy_text(error, error_capacity, "motion=" + config.motion + ": " + vest.error().message);
      return DX_INVALID_ARGUMENT;
    }
    device->vest.emplace(std::move(*vest));
    device->vest_tare.assign(device->vest->sites().size(), Quat{});
  }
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

uint32_t sim_channel_count(dx_device handle) { return handle ? channel_count(*as_device(handle)) : 0; }

void describe_vector_channel(dx_channel_info* out, uint32_t imu_index) {
  static const dx_channel_type types[kImuChannels] = {DX_CHANNEL_ACCELEROMETER, DX_CHANNEL_GYROSCOPE,
                                                      DX_CHANNEL_MAGNETOMETER};
  static const char* names[kImuChannels] = {"right_hand_accel", "right_hand_gyro", "right_hand_mag"};
  static const char* units[kImuChannels] = {"m/s^2", "rad/s", "uT"};
  out->type = types[imu_index];
  copy_text(out->name, DX_NAME_CAPACITY, names[imu_index]);
  copy_text(out->frame, DX_NAME_CAPACITY, "y_up");
  copy_text(out->units, DX_UNITS_CAPACITY, units[imu_index]);
}

dx_result sim_channel_info(dx_device handle, uint32_t index, dx_channel_info* out) {
  SimDevice* device = as_device(handle);
  if (device == nullptr || out == nullptr || out->struct_size < sizeof(dx_channel_info)) {
    return DX_INVALID_ARGUMENT;
  }
  if (index >= channel_count(*device)) return DX_NOT_FOUND;
  std::memset(out, 0, sizeof(dx_channel_info));
  out->struct_size = sizeof(dx_channel_info);
  out->index = index;
  out->rate_hz = static_cast<float>(device->config.rate);
  if (index < orientation_count(*device)) {
    out->type = DX_CHANNEL_ORIENTATION;
    if (device->vest) {
      const dx::vest::VestFile& vest = device->vest->vest();
      copy_text(out->name, DX_NAME_CAPACITY, vest.sites[index].channel);
      copy_text(out->frame, DX_NAME_CAPACITY, device->vest->sites()[index].frame.name);
    } else {
      copy_text(out->name, DX_NAME_CAPACITY, kOrientationNames[index]);
      copy_text(out->frame, DX_NAME_CAPACITY, "y_up");
    }
  } else if (index == glove_channel(*device)) {
    out->type = DX_CHANNEL_ANALOG;
    out->analog_count = kGloveValues;
    const auto& glove = device->vest ? device->vest->vest().glove : std::nullopt;
    copy_text(out->name, DX_NAME_CAPACITY, glove ? glove->channel : "glove");
  } else if (index == button_channel(*device)) {
    out->type = DX_CHANNEL_BUTTON;
    copy_text(out->name, DX_NAME_CAPACITY, "buttons");
  } else if (device->nunchuk && index == nunchuk_channel(*device)) {
    out->type = DX_CHANNEL_ANALOG;
    out->analog_count = kNunchukValues;
    copy_text(out->name, DX_NAME_CAPACITY, "nunchuk");
  } else {
    describe_vector_channel(out, index - base_channel_count(*device));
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
  // The caller states its element size in the first sample; in ABI 2 it must be dx_sample's.
  if (capacity > 0 && out_samples[0].struct_size != sizeof(dx_sample)) return DX_INVALID_ARGUMENT;
  if (device->phase == Phase::Failed) return DX_DEVICE_LOST;
  // Unplugged without a word, like a serial adapter pulled out: the stream just stops.
  if (!hardware_present(device->config)) return DX_OK;
  if (!advance_handshake(*device)) return DX_OK;
  synthesize_due_frames(*device, timeout_ms);
  uint32_t count = 0;
  while (count < capacity && !device->queue.empty()) {
    out_samples[count++] = device->queue.front();
    device->queue.pop_front();
  }
  *out_count = count;
  if (count == 0 && device->phase == Phase::Failed) return DX_DEVICE_LOST;
  if (device->channels_changed) {
    device->channels_changed = false;
    return DX_CHANNELS_CHANGED;
  }
  return DX_OK;
}

// "tare": the current orientation of every sensor becomes identity.
void tare(SimDevice& device) {
  const double t = frame_seconds(device, device.next_frame);
  for (uint32_t c = 0; c < kOrientationChannels; ++c) {
    const Quat q = sensor_orientation(device, c, t);
    device.tare[c] = {-q.x, -q.y, -q.z, q.w};
  }
  if (device.vest) {
    const dx::vest::SimulatedFrame f = device.vest->sample(t, device.next_frame);
    for (size_t c = 0; c < f.readings.size(); ++c) device.vest_tare[c] = {-f.readings[c].x, -f.readings[c].y, -f.readings[c].z, f.readings[c].w};
  }
}

// "set_rate" "HZ": re-bases the clock at the next frame, so timestamps stay continuous.
bool set_rate(SimDevice& device, const char* args, std::string& reply) {
  double rate = 0;
  if (!parse_number(args != nullptr ? args : "", 1, 1000, rate)) {
    reply = std::string("set_rate '") + (args ? args : "") + "': expected a number of Hz in 1..1000";
    return false;
  }
  if (device.phase == Phase::Streaming) {
    device.base_ns = frame_time_ns(device, device.next_frame);
    device.base_frame = device.next_frame;
  }
  device.config.rate = rate;
  device.channels_changed = true;  // rate_hz in the channel list changed
  reply = "rate " + std::to_string(rate) + " Hz";
  return true;
}

// The scripted buttons stand in for the Wii remote, so its feedback commands are accepted
// with the wiimote plugin's arguments: "leds 1 0 0 1" (four 0/1) and "rumble on|off|SECONDS".
bool remote_feedback(const std::string& name, const std::string& args, std::string& reply) {
  if (name == "leds") {
    int v[4];
    char tail = 0;
    const bool ok = std::sscanf(args.c_str(), "%d %d %d %d %c", &v[0], &v[1], &v[2], &v[3], &tail) == 4 &&
                    std::all_of(v, v + 4, [](int x) { return x == 0 || x == 1; });
    reply = ok ? "leds " + args : "leds: expected four 0/1 values, got \"" + args + "\"";
    return ok;
  }
  char* end = nullptr;
  const double seconds = std::strtod(args.c_str(), &end);
  const bool ok = args == "on" || args == "off" || (end != args.c_str() && *end == 0 && seconds >= 0 && seconds <= 10);
  reply = ok ? "rumble " + args : "rumble: expected on, off or seconds 0..10, got \"" + args + "\"";
  return ok;
}

dx_result sim_command(dx_device handle, const char* name, const char* args, char* reply, size_t capacity) {
  SimDevice* device = as_device(handle);
  if (device == nullptr || name == nullptr) return DX_INVALID_ARGUMENT;
  std::string text;
  if (std::strcmp(name, "tare") == 0) {
    tare(*device);
    copy_text(reply, capacity, "tared");
    return DX_OK;
  }
  if (std::strcmp(name, "set_rate") == 0) {
    const bool ok = set_rate(*device, args, text);
    copy_text(reply, capacity, text);
    return ok ? DX_OK : DX_INVALID_ARGUMENT;
  }
  if (std::strcmp(name, "leds") == 0 || std::strcmp(name, "rumble") == 0) {
    const bool ok = remote_feedback(name, args ? args : "", text);
    copy_text(reply, capacity, text);
    return ok ? DX_OK : DX_INVALID_ARGUMENT;
  }
  copy_text(reply, capacity,
            std::string("command '") + name + "' not supported (sim_device knows tare, set_rate, leds, rumble)");
  return DX_NOT_SUPPORTED;
}

uint32_t sim_config_key_count(void*) { return kKeyCount; }

dx_result sim_config_key(void*, uint32_t index, dx_config_key* out) {
  if (out == nullptr || out->struct_size < sizeof(dx_config_key)) return DX_INVALID_ARGUMENT;
  if (index >= kKeyCount) return DX_NOT_FOUND;
  *out = kKeys[index].key;
  return DX_OK;
}

int32_t sim_present(void*, const char* config_text) {
  Config config;
  std::string error;
  if (!parse_config(config_text, config, error)) return -1;
  return hardware_present(config) ? 1 : 0;
}

const dx_device_api kDeviceApi = {
    sizeof(dx_device_api), sim_open,    sim_close,           sim_status,     sim_channel_count, sim_channel_info,
    sim_read,              sim_command, sim_config_key_count, sim_config_key, sim_present,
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

// Speaks ABI 2 only: its samples carry sequence and device time.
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
  out_info->version = "2.0.0";
  out_info->init = sim_init;
  out_info->shutdown = sim_shutdown;
  out_info->device = &kDeviceApi;
  return DX_OK;
}

// The sim_device plugin end to end through the host: open, channel_info, read, status, close.
#include <time.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <filesystem>

#include "deixis/plugin/plugin_host.hpp"
#include "support/plugins.hpp"

namespace {

const std::string kSimDevice = std::string(DEIXIS_PLUGIN_DIR) + "/sim_device.so";

struct SimHost {
  dx::PluginHost host;
  SimHost() : host(options()) {
    const dx::PluginRecord& record = host.load(kSimDevice);
    EXPECT_EQ(record.status, dx::PluginStatus::Ok) << record.reason;
    EXPECT_EQ(record.kind, "device");
  }
  static dx::PluginHostOptions options() {
    dx::PluginHostOptions o;
    o.use_default_dir = false;
    o.use_environment = false;
    return o;
  }
  dx::Device open(const std::string& config) {
    auto device = host.open_device("sim_device", config);
    EXPECT_TRUE(device) << (device ? "" : device.error().message);
    return device ? std::move(*device) : dx::Device{};
  }
};

std::vector<dx_sample> read_all(dx::Device& device, size_t capacity = 256) {
  std::vector<dx_sample> samples(capacity);
  auto count = device.read(samples);
  EXPECT_TRUE(count) << (count ? "" : count.error().message);
  samples.resize(count ? *count : 0);
  return samples;
}

TEST(SimDevice, ChannelsDescribeTheRig) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("rate=90 seed=3");
  const std::vector<dx_channel_info> channels = device.channels();
  ASSERT_EQ(channels.size(), 7u);
  const char* names[] = {"spine", "head", "right_upper_arm", "right_forearm", "right_hand", "glove", "buttons"};
  for (uint32_t i = 0; i < 7; ++i) {
    EXPECT_STREQ(channels[i].name, names[i]);
    EXPECT_EQ(channels[i].index, i);
    EXPECT_FLOAT_EQ(channels[i].rate_hz, 90.0f);
  }
  for (uint32_t i = 0; i < 5; ++i) {
    EXPECT_EQ(channels[i].type, DX_CHANNEL_ORIENTATION);
    EXPECT_STREQ(channels[i].frame, "y_up");
  }
  EXPECT_EQ(channels[5].type, DX_CHANNEL_ANALOG);
  EXPECT_EQ(channels[5].analog_count, 15u);
  EXPECT_EQ(channels[6].type, DX_CHANNEL_BUTTON);
  EXPECT_FALSE(device.channel_info(7));
}

TEST(SimDevice, ResetThenSyncThenStreaming) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("clock=virtual");
  std::string reason;
  EXPECT_EQ(device.status(&reason), DX_DEVICE_CONNECTING);
  EXPECT_EQ(reason.rfind("reset", 0), 0u) << reason;
  EXPECT_TRUE(read_all(device).empty()) << "no samples before the handshake is done";
  EXPECT_EQ(device.status(&reason), DX_DEVICE_CONNECTING);
  EXPECT_EQ(reason.rfind("sync", 0), 0u) << reason;
  EXPECT_FALSE(read_all(device).empty());
  EXPECT_EQ(device.status(&reason), DX_DEVICE_STREAMING);
  EXPECT_EQ(reason.rfind("streaming", 0), 0u) << reason;
  device.close();
  EXPECT_EQ(device.status(), DX_DEVICE_CLOSED);
}

TEST(SimDevice, VirtualClockFramesAreTimestampedAndValid) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("rate=120 seed=1 clock=virtual frames=4");
  read_all(device);  // reset
  std::vector<dx_sample> samples;
  for (int i = 0; i < 30; ++i) {  // 120 frames: one second
    auto batch = read_all(device);
    samples.insert(samples.end(), batch.begin(), batch.end());
  }
  size_t orientation = 0, analog = 0;
  std::vector<std::pair<uint64_t, uint32_t>> buttons;
  uint64_t last_time = 0;
  for (const dx_sample& s : samples) {
    EXPECT_EQ(s.struct_size, sizeof(dx_sample));
    EXPECT_GE(s.timestamp_ns, last_time) << "timestamps never go back";
    last_time = s.timestamp_ns;
    // Frame k sits at k / 120 s exactly (rounded to ns).
    const double frame = double(s.timestamp_ns) * 120.0 / 1e9;
    EXPECT_NEAR(frame, std::round(frame), 1e-6);
    if (s.type == DX_CHANNEL_ORIENTATION) {
      ++orientation;
      EXPECT_LT(s.channel, 5u);
      const float* q = s.data.orientation;
      EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0, 1e-5);
    } else if (s.type == DX_CHANNEL_ANALOG) {
      ++analog;
      EXPECT_EQ(s.channel, 5u);
      ASSERT_EQ(s.data.analog.count, 15u);
      for (uint32_t i = 0; i < 15; ++i) {
        EXPECT_GE(s.data.analog.values[i], 0.0f);
        EXPECT_LE(s.data.analog.values[i], 1.0f);
      }
    } else {
      EXPECT_EQ(s.type, DX_CHANNEL_BUTTON);
      buttons.emplace_back(s.timestamp_ns, s.data.button.pressed);
    }
  }
  EXPECT_EQ(orientation, 120u * 5);
  EXPECT_EQ(analog, 120u);
  ASSERT_EQ(buttons.size(), 2u);  // pressed at 0 s, released at 0.5 s
  EXPECT_EQ(buttons[0], (std::pair<uint64_t, uint32_t>{0, 1}));
  EXPECT_EQ(buttons[1], (std::pair<uint64_t, uint32_t>{500000000, 0}));
  EXPECT_EQ(last_time, 119ull * 1000000000ull / 120ull + 1);  // frame 119, rounded up
}

TEST(SimDevice, OrientationActuallyMoves) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("clock=virtual frames=60");
  read_all(device);
  const auto first = read_all(device);
  ASSERT_FALSE(first.empty());
  const dx_sample& a = first.front();
  const dx_sample* b = nullptr;
  for (const auto& s : first) {
    if (s.channel == a.channel) b = &s;  // the same sensor, half a second later
  }
  ASSERT_NE(b, nullptr);
  const float dot = a.data.orientation[0] * b->data.orientation[0] + a.data.orientation[1] * b->data.orientation[1] +
                    a.data.orientation[2] * b->data.orientation[2] + a.data.orientation[3] * b->data.orientation[3];
  EXPECT_LT(std::fabs(dot), 0.99999f);
}

TEST(SimDevice, SameSeedRepeatsOtherSeedDiffers) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  auto collect = [&](const std::string& config) {
    dx::Device device = sim.open(config);
    read_all(device);
    return read_all(device);
  };
  const auto a = collect("seed=7 clock=virtual frames=10");
  const auto b = collect("seed=7 clock=virtual frames=10");
  const auto c = collect("seed=8 clock=virtual frames=10");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].timestamp_ns, b[i].timestamp_ns);
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(a[i].data.orientation[k], b[i].data.orientation[k]);
      differs |= a[i].data.orientation[k] != c[i].data.orientation[k];
    }
  }
  EXPECT_TRUE(differs);
}

TEST(SimDevice, SmallReadBuffersLoseNothing) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("clock=virtual frames=1");
  read_all(device);
  size_t total = 0;
  uint64_t last = 0;
  for (int i = 0; i < 40; ++i) {
    auto batch = read_all(device, 3);
    EXPECT_LE(batch.size(), 3u);
    for (const auto& s : batch) {
      EXPECT_GE(s.timestamp_ns, last);
      last = s.timestamp_ns;
    }
    total += batch.size();
  }
  // 40 reads of 3 drain 120 samples: frames of 6 (7 with the button at frame 0) queue up.
  EXPECT_EQ(total, 120u);
  // The rest is still queued: 41 frames of 6 samples plus the press at frame 0 in all.
  total += read_all(device, 1024).size();
  EXPECT_EQ(total, 41u * 6 + 1);
}

TEST(SimDevice, SimulatedUnplugReportsDeviceLost) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("clock=virtual frames=2 fail_after=3");
  read_all(device);
  EXPECT_FALSE(read_all(device).empty());  // frames 0, 1
  std::vector<dx_sample> samples(64);
  auto partial = device.read(samples);     // frame 2, then the unplug
  ASSERT_TRUE(partial);
  EXPECT_GT(*partial, 0u);
  auto lost = device.read(samples);
  ASSERT_FALSE(lost);
  EXPECT_NE(lost.error().message.find("DX_DEVICE_LOST"), std::string::npos) << lost.error().message;
  EXPECT_NE(lost.error().message.find("simulated unplug after 3 frames"), std::string::npos);
  std::string reason;
  EXPECT_EQ(device.status(&reason), DX_DEVICE_FAILED);
  EXPECT_EQ(reason, "simulated unplug after 3 frames");
}

TEST(SimDevice, BadConfigIsRefusedWithTheKey) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  struct Case {
    const char* config;
    const char* reason;
  };
  for (const Case& c : {Case{"rate=abc", "rate=abc: expected a number of Hz in 1..1000"},
                        Case{"rate=0", "rate=0"}, Case{"seed=-2", "seed=-2"},
                        Case{"clock=sundial", "clock=sundial"}, Case{"colour=red", "unknown config key 'colour'"},
                        Case{"rate", "not key=value"}}) {
    auto device = sim.host.open_device("sim_device", c.config);
    ASSERT_FALSE(device) << c.config;
    EXPECT_NE(device.error().message.find(c.reason), std::string::npos) << device.error().message;
    EXPECT_NE(device.error().message.find("sim_device"), std::string::npos);
  }
}

TEST(SimDevice, MonotonicClockStampsInHostTime) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("rate=200");
  read_all(device);
  read_all(device);  // sync: streaming starts now
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::vector<dx_sample> samples(1024);
  auto count = device.read(samples, 20);
  ASSERT_TRUE(count);
  ASSERT_GT(*count, 0u);
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const uint64_t now_ns = uint64_t(now.tv_sec) * 1000000000ull + uint64_t(now.tv_nsec);
  const uint64_t newest = samples[*count - 1].timestamp_ns;
  EXPECT_LE(newest, now_ns);
  EXPECT_LT(now_ns - newest, 1000000000ull) << "timestamps are in CLOCK_MONOTONIC";
}

TEST(SimDevice, AbiTwoFieldsSequenceDeviceTimeQuality) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  const dx::PluginRecord* record = sim.host.find_plugin("sim_device");
  ASSERT_NE(record, nullptr);
  EXPECT_EQ(record->abi, 2u);
  ASSERT_GE(record->config_keys.size(), 8u);
  EXPECT_EQ(record->config_keys[0].name, "rate");
  EXPECT_EQ(record->config_keys[0].default_value, "120");
  dx::Device device = sim.open("rate=100 clock=virtual frames=3");
  read_all(device);
  const auto samples = read_all(device);
  ASSERT_EQ(samples.size(), 3u * 6 + 1);
  for (const dx_sample& s : samples) {
    EXPECT_EQ(s.sequence, s.timestamp_ns / 10000000ull) << "sequence is the frame number";
    EXPECT_EQ(s.device_time_ns, s.timestamp_ns + 5000000000ull);
    EXPECT_EQ(s.quality, 1.0f);
    EXPECT_EQ(s.flags, 0u);
  }
}

TEST(SimDevice, ImuChannelsCarryUnitsAndVectors) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("clock=virtual imu=1");
  ASSERT_EQ(device.channels().size(), 10u);
  EXPECT_EQ(device.channels()[7].type, DX_CHANNEL_ACCELEROMETER);
  EXPECT_STREQ(device.channels()[8].units, "rad/s");
  EXPECT_EQ(device.channels()[9].type, DX_CHANNEL_MAGNETOMETER);
  read_all(device);
  size_t vectors = 0;
  for (const dx_sample& s : read_all(device)) vectors += s.type == DX_CHANNEL_GYROSCOPE || s.type == DX_CHANNEL_MAGNETOMETER ||
                                                         s.type == DX_CHANNEL_ACCELEROMETER;
  EXPECT_EQ(vectors, 3u);
}

TEST(SimDevice, CommandsAndChannelsChanged) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  dx::Device device = sim.open("clock=virtual nunchuk_after=2");
  std::vector<dx_sample> samples(64);
  EXPECT_EQ(device.read_batch(samples).count, 0u);  // reset
  EXPECT_FALSE(device.read_batch(samples).channels_changed);  // frame 0
  EXPECT_FALSE(device.read_batch(samples).channels_changed);  // frame 1
  const dx::ReadReport changed = device.read_batch(samples);  // frame 2: the nunchuk
  EXPECT_TRUE(changed.channels_changed);
  EXPECT_EQ(changed.outcome, dx::ReadReport::Ok) << changed.reason;
  EXPECT_EQ(device.channel_generation(), 1u);
  ASSERT_EQ(device.channels().size(), 8u);
  EXPECT_STREQ(device.channels()[7].name, "nunchuk");
  EXPECT_EQ(device.command("set_rate", "500").result, DX_OK);
  EXPECT_TRUE(device.read_batch(samples).channels_changed);
  EXPECT_FLOAT_EQ(device.channels()[0].rate_hz, 500.0f);
  // The remote's feedback is acknowledged when well formed (the scripted buttons stand in for a
  // Wii remote), refused with the reason otherwise; other commands are not supported.
  EXPECT_EQ(device.command("leds", "1 0 0 1").result, DX_OK);
  EXPECT_EQ(device.command("rumble", "0.2").result, DX_OK);
  const dx::CommandReply bad = device.command("leds", "1 2");
  EXPECT_EQ(bad.result, DX_INVALID_ARGUMENT);
  EXPECT_NE(bad.reply.find("expected four 0/1 values"), std::string::npos) << bad.reply;
  const dx::CommandReply unknown = device.command("vibrate", "");
  EXPECT_EQ(unknown.result, DX_NOT_SUPPORTED);
  EXPECT_NE(unknown.reply.find("command 'vibrate' not supported"), std::string::npos) << unknown.reply;
}

TEST(SimDevice, PresentFileGatesOpenAndPresence) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  SimHost sim;
  const std::string plug = std::string(DEIXIS_TEST_BINARY_DIR) + "/sim_present_file";
  std::remove(plug.c_str());
  const std::string config = "clock=virtual present_file=" + plug;
  EXPECT_EQ(sim.host.device_present("sim_device", config), 0);
  auto absent = sim.host.open_device("sim_device", config);
  ASSERT_FALSE(absent);
  EXPECT_NE(absent.error().message.find("no hardware: " + plug + " does not exist"), std::string::npos);
  if (FILE* f = std::fopen(plug.c_str(), "w")) std::fclose(f);
  EXPECT_EQ(sim.host.device_present("sim_device", config), 1);
  EXPECT_TRUE(sim.host.open_device("sim_device", config));
  EXPECT_EQ(sim.host.device_present("sim_device", "rate=nope"), -1);
  std::remove(plug.c_str());
}

}  // namespace

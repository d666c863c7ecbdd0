// DeviceManager over sim_device and the plugin fixtures, on a virtual clock: streaming and
// ordering, unplug and reopen, the watchdog and its back-off, broken plugins, hot reload,
// channels changing, commands. No test sleeps: time is whatever now_ns says, so reopens run
// inside poll (background_reopen off; the background ones: background_reopen_test.cpp).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deixis/device/device_manager.hpp"
#include "support/plugins.hpp"

namespace {

namespace fs = std::filesystem;
constexpr uint64_t kMs = 1000000ull;
constexpr uint64_t kSecond = 1000000000ull;
const std::string kSimDevice = std::string(DEIXIS_PLUGIN_DIR) + "/sim_device.so";
std::string fixture(const std::string& name) { return std::string(DEIXIS_PLUGIN_FIXTURE_DIR) + "/fixture_" + name + ".so"; }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A host with sim_device and the device fixtures, a manager logging into `lines`, and a
// virtual clock advanced by step(). On a virtual clock a reopen must happen within the poll
// that makes it, not whenever a worker thread finishes: background_reopen is off.
struct Rig {
  std::vector<std::string> lines;
  dx::PluginHost host;
  dx::DeviceManager devices;
  uint64_t now = 0;

  explicit Rig(dx::WatchdogOptions options = {})
      : host(host_options()),
        devices(host, in_poll(options), [this](dx_log_level, const std::string& line) { lines.push_back(line); }) {
    for (const std::string& path : {kSimDevice, fixture("v1_device"), fixture("throws_in_open"), fixture("garbage_read")}) {
      const dx::PluginRecord& record = host.load(path);
      EXPECT_EQ(record.status, dx::PluginStatus::Ok) << path << ": " << record.reason;
    }
  }
  static dx::WatchdogOptions in_poll(dx::WatchdogOptions options) {
    options.background_reopen = false;
    return options;
  }
  static dx::PluginHostOptions host_options() {
    dx::PluginHostOptions options;
    options.extra_paths = {"/nonexistent/deixis-test-plugins"};  // what "searched" must name
    options.use_environment = false;
    options.use_default_dir = false;
    options.on_error = [](const std::string&) {};
    return options;
  }
  int open(const std::string& text) { return devices.open(*dx::DeviceSpec::parse(text), now); }
  // Polls every `dt` for `seconds` of virtual time; returns everything delivered.
  std::vector<dx::DeviceSample> step(double seconds, double dt = 1.0 / 60.0) {
    std::vector<dx::DeviceSample> all;
    const uint64_t end = now + static_cast<uint64_t>(std::llround(seconds * 1e9));
    const uint64_t delta = static_cast<uint64_t>(std::llround(dt * 1e9));
    while (now < end) {
      now += delta;
      devices.poll(now, all);
    }
    return all;
  }
  dx::DeviceSnapshot snap(int id) const {
    for (auto& s : devices.snapshot(now)) {
      if (s.id == id) return s;
    }
    ADD_FAILURE() << "no slot " << id;
    return {};
  }
  bool logged(const std::string& part) const {
    for (const auto& line : lines) {
      if (contains(line, part)) return true;
    }
    return false;
  }
};

std::string temp_path(const std::string& name) {
  const fs::path dir = fs::path(DEIXIS_TEST_BINARY_DIR) / "device_tests";
  fs::create_directories(dir);
  return (dir / name).string();
}

void touch(const std::string& path) { std::ofstream(path) << "plugged in\n"; }

TEST(DeviceSpec, FirstWordIsThePluginTheRestItsConfig) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto spec = dx::DeviceSpec::parse("  sim_device rate=1000  seed=2 ");
  ASSERT_TRUE(spec);
  EXPECT_EQ(spec->plugin, "sim_device");
  EXPECT_EQ(spec->config, "rate=1000  seed=2");
  EXPECT_EQ(spec->text(), "sim_device rate=1000  seed=2");
  auto bare = dx::DeviceSpec::parse("wiimote");
  ASSERT_TRUE(bare);
  EXPECT_EQ(bare->config, "");
  EXPECT_FALSE(dx::DeviceSpec::parse("   "));
  auto keyed = dx::DeviceSpec::parse("rate=1 sim_device");
  ASSERT_FALSE(keyed);
  EXPECT_TRUE(contains(keyed.error().message, "first word must name the device plugin")) << keyed.error().message;
}

TEST(DeviceManager, StreamsEverySampleInTimestampOrder) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int a = rig.open("sim_device clock=virtual frames=16 rate=1000 seed=1");
  const int b = rig.open("sim_device clock=virtual frames=2 rate=120 seed=2");
  EXPECT_EQ(rig.snap(a).status, dx::SlotStatus::Connecting);
  size_t from_a = 0, from_b = 0;
  for (int poll = 0; poll < 60; ++poll) {
    const auto samples = rig.step(1.0 / 60.0);  // one poll: sorted across both devices
    for (size_t i = 0; i < samples.size(); ++i) {
      if (i > 0) {
        EXPECT_LE(samples[i - 1].sample.timestamp_ns, samples[i].sample.timestamp_ns) << "poll " << poll << " " << i;
      }
      (samples[i].device_id == a ? from_a : from_b)++;
    }
  }
  const dx::DeviceSnapshot sa = rig.snap(a);
  EXPECT_EQ(sa.status, dx::SlotStatus::Streaming);
  EXPECT_EQ(sa.samples, from_a);
  EXPECT_EQ(rig.snap(b).samples, from_b);
  // 60 polls; the first only resets the device, the second syncs and streams: 59 x 16 frames
  // of 6 samples, plus the button press at frame 0 and release at frame 500.
  EXPECT_EQ(from_a, 59u * 16 * 6 + 2);
  EXPECT_GT(from_b, 0u);
  EXPECT_EQ(sa.errors, 0u);
  EXPECT_EQ(sa.dropped, 0u);
  EXPECT_NEAR(sa.rate_hz, 16 * 60.0, 1.0) << "frames per second of arrival";
  EXPECT_NEAR(sa.last_sample_age_s, 0.0, 1e-9);
  EXPECT_EQ(sa.channels.size(), 7u);
  EXPECT_TRUE(rig.logged("device 'sim_device' (id 1): connecting -> streaming"))
      << (rig.lines.empty() ? "nothing logged" : rig.lines.front());
}

TEST(DeviceManager, UnplugReopensWithBackoff) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int id = rig.open("sim_device clock=virtual frames=4 fail_after=20");
  rig.step(10.0 / 60.0);  // handshake + 5 reads of 4 frames, then the unplug
  dx::DeviceSnapshot s = rig.snap(id);
  EXPECT_EQ(s.status, dx::SlotStatus::Reopening);
  EXPECT_TRUE(contains(s.reason, "device lost: read failed (DX_DEVICE_LOST): simulated unplug after 20 frames")) << s.reason;
  EXPECT_TRUE(contains(s.reason, "next attempt in 0.25 s")) << s.reason;
  EXPECT_TRUE(rig.logged("streaming -> reopening")) << "transition logged with the name";
  EXPECT_EQ(s.samples, 20u * 6 + 1);
  rig.step(0.3);
  s = rig.snap(id);
  EXPECT_EQ(s.reopens, 1u);
  EXPECT_EQ(s.status, dx::SlotStatus::Streaming) << s.reason;
  EXPECT_GE(s.errors, 1u);
}

TEST(DeviceManager, SilentDeviceStallsThenRecoversWithinOneSecondOfReturning) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const std::string plug = temp_path("present_stall");
  touch(plug);
  Rig rig;
  const int id = rig.open("sim_device clock=virtual frames=2 present_file=" + plug);
  rig.step(1.0);
  ASSERT_EQ(rig.snap(id).status, dx::SlotStatus::Streaming);
  const uint64_t pulled = rig.now;
  fs::remove(plug);  // unplugged: the stream just stops
  rig.step(2.0 - 1.0 / 60.0);
  EXPECT_EQ(rig.snap(id).status, dx::SlotStatus::Streaming) << "not yet 2 s without a sample";
  rig.step(2.0 / 60.0);
  dx::DeviceSnapshot s = rig.snap(id);
  EXPECT_EQ(s.status, dx::SlotStatus::Stalled);
  EXPECT_TRUE(contains(s.reason, "no valid sample for 2.0")) << s.reason;
  EXPECT_TRUE(rig.logged("device 'sim_device' (id 1): streaming -> stalled"));
  rig.step(0.25);
  s = rig.snap(id);
  EXPECT_EQ(s.status, dx::SlotStatus::Reopening);
  EXPECT_TRUE(contains(s.reason, "hardware not present")) << s.reason;
  EXPECT_TRUE(rig.logged("stalled -> reopening"));
  rig.step(20.0);  // long enough for the back-off to reach its 4 s ceiling
  EXPECT_EQ(rig.snap(id).status, dx::SlotStatus::Reopening);
  EXPECT_EQ(rig.snap(id).reopens, 0u);

  touch(plug);
  const uint64_t returned = rig.now;
  while (rig.snap(id).status != dx::SlotStatus::Streaming && rig.now < returned + 5 * kSecond) rig.step(1.0 / 60.0);
  EXPECT_EQ(rig.snap(id).status, dx::SlotStatus::Streaming);
  EXPECT_LE(rig.now - returned, 1 * kSecond) << "recovered " << (rig.now - returned) / kMs << " ms after the hardware came back";
  EXPECT_EQ(rig.snap(id).reopens, 1u);
  EXPECT_GT(returned, pulled);
  fs::remove(plug);
}

TEST(DeviceManager, OpenThatThrowsRetriesWithDoublingBackoff) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int id = rig.open("fixture_throws_in_open");
  dx::DeviceSnapshot s = rig.snap(id);
  EXPECT_EQ(s.status, dx::SlotStatus::Reopening);
  EXPECT_TRUE(contains(s.reason, "open threw an exception")) << s.reason;
  // Record when each attempt (an error) happens, polling every millisecond for 20 s.
  std::vector<uint64_t> attempts = {0};
  uint64_t errors = s.errors;
  std::vector<dx::DeviceSample> out;
  while (rig.now < 20 * kSecond) {
    rig.now += kMs;
    rig.devices.poll(rig.now, out);
    if (rig.snap(id).errors != errors) {
      errors = rig.snap(id).errors;
      attempts.push_back(rig.now);
    }
  }
  const std::vector<double> expected_gaps = {0.25, 0.5, 1, 2, 4, 4, 4, 4};
  ASSERT_GE(attempts.size(), expected_gaps.size() + 1);
  for (size_t i = 0; i < expected_gaps.size(); ++i) {
    EXPECT_NEAR((attempts[i + 1] - attempts[i]) * 1e-9, expected_gaps[i], 0.0011) << "gap " << i;
  }
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(rig.snap(id).status, dx::SlotStatus::Reopening);
}

TEST(DeviceManager, GarbageReadsAreRejectedCountedAndExplained) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int bad_channel = rig.open("fixture_garbage_read");
  const int overflow = rig.open("fixture_garbage_read mode=overflow");
  const int good = rig.open("fixture_garbage_read mode=good");
  const auto samples = rig.step(1.0);
  for (const auto& s : samples) EXPECT_EQ(s.device_id, good) << "no garbage sample gets through";
  dx::DeviceSnapshot s = rig.snap(bad_channel);
  EXPECT_EQ(s.samples, 0u);
  EXPECT_EQ(s.errors, 60u) << "one rejected batch per poll";
  EXPECT_EQ(s.status, dx::SlotStatus::Connecting);
  EXPECT_EQ(s.reason, "read returned garbage: sample 0: channel 42 out of range (the device has 1 channel)");
  EXPECT_EQ(rig.snap(overflow).last_error, "read returned garbage: read returned 1124 samples into a buffer of 1024");
  EXPECT_EQ(rig.snap(good).status, dx::SlotStatus::Streaming);
  EXPECT_EQ(rig.snap(good).samples, 60u);
  rig.step(1.05);
  EXPECT_EQ(rig.snap(bad_channel).status, dx::SlotStatus::Stalled) << "garbage is not a sign of life";
}

TEST(DeviceManager, MissingPluginGivesAFailedSlotNamingPluginAndPaths) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int missing = rig.open("no_such_device port=/dev/ttyUSB7");
  const int sim = rig.open("sim_device clock=virtual");
  dx::DeviceSnapshot s = rig.snap(missing);
  EXPECT_EQ(s.status, dx::SlotStatus::Failed);
  EXPECT_EQ(s.reason, "device plugin 'no_such_device' not found (searched: /nonexistent/deixis-test-plugins)");
  EXPECT_EQ(s.spec, "no_such_device port=/dev/ttyUSB7");
  rig.step(5.0);
  EXPECT_EQ(rig.snap(missing).status, dx::SlotStatus::Failed);
  EXPECT_EQ(rig.snap(missing).errors, 1u) << "a missing plugin is not retried";
  EXPECT_EQ(rig.snap(sim).status, dx::SlotStatus::Streaming) << "the rest keeps running";
}

TEST(DeviceManager, BadConfigFailsWithoutRetrying) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int id = rig.open("sim_device rate=abc");
  rig.step(10.0);
  const dx::DeviceSnapshot s = rig.snap(id);
  EXPECT_EQ(s.status, dx::SlotStatus::Failed);
  EXPECT_TRUE(contains(s.reason, "rate=abc: expected a number of Hz in 1..1000")) << s.reason;
  EXPECT_EQ(s.errors, 1u);
}

TEST(DeviceManager, HotReloadRefusedWhileOpenThenPicksUpTheRebuiltFile) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const std::string plugin = temp_path("fixture_reload.so");
  const std::string reload_dir = std::string(DEIXIS_PLUGIN_FIXTURE_DIR) + "/reload/";
  fs::copy_file(reload_dir + "fixture_reload_v1.so", plugin, fs::copy_options::overwrite_existing);
  Rig rig;
  ASSERT_EQ(rig.host.load(plugin).status, dx::PluginStatus::Ok);
  EXPECT_EQ(rig.host.find_plugin("fixture_reload")->version, "1");
  const int id = rig.open("fixture_reload");
  ASSERT_EQ(rig.snap(id).status, dx::SlotStatus::Connecting);

  const dx::Status refused = rig.devices.reload_plugin("fixture_reload");
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.message(), "cannot reload plugin 'fixture_reload': its device (id 1) is open; close it first");
  EXPECT_EQ(rig.host.find_plugin("fixture_reload")->version, "1");

  // "Rebuild": a new file under the same name (written beside it, then renamed, as a linker would).
  fs::copy_file(reload_dir + "fixture_reload_v2.so", plugin + ".new", fs::copy_options::overwrite_existing);
  fs::rename(plugin + ".new", plugin);
  ASSERT_TRUE(rig.devices.close(id));
  ASSERT_TRUE(rig.devices.reload_plugin("fixture_reload"));
  EXPECT_EQ(rig.host.find_plugin("fixture_reload")->version, "2");
  EXPECT_EQ(rig.devices.replace(id, *dx::DeviceSpec::parse("fixture_reload"), rig.now), id);
  EXPECT_EQ(rig.snap(id).reason, "opened; version 2");
}

TEST(DeviceManager, ChannelsChangedIsReportedOnce) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  std::vector<std::pair<int, size_t>> changes;
  rig.devices.on_channels_changed([&](int id, const std::vector<dx_channel_info>& channels) {
    changes.emplace_back(id, channels.size());
  });
  const int id = rig.open("sim_device clock=virtual frames=4 nunchuk_after=10");
  const uint32_t generation = rig.snap(id).channel_generation;
  const auto samples = rig.step(0.5);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0], (std::pair<int, size_t>{id, 8}));
  const dx::DeviceSnapshot s = rig.snap(id);
  EXPECT_EQ(s.channel_generation, generation + 1);
  ASSERT_EQ(s.channels.size(), 8u);
  EXPECT_STREQ(s.channels[7].name, "nunchuk");
  size_t nunchuk = 0;
  for (const auto& sample : samples) nunchuk += sample.sample.channel == 7;
  EXPECT_EQ(nunchuk, 4u * 29 - 10) << "frames 10 onwards of 29 streaming reads of 4";
  EXPECT_EQ(s.errors, 0u) << "the new channel's samples were validated against the new list";
  EXPECT_TRUE(rig.logged("channels changed, now 8"));
}

TEST(DeviceManager, CommandsReachTheDeviceAndUnknownOnesAreNotSupported) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int id = rig.open("sim_device clock=virtual frames=1");
  const int v1 = rig.open("fixture_v1_device");
  rig.step(3.0 / 60.0);
  dx::CommandReply rate = rig.devices.command(id, "set_rate", "250");
  EXPECT_TRUE(rate.ok()) << rate.reply;
  rig.step(1.0 / 60.0);
  EXPECT_FLOAT_EQ(rig.snap(id).channels[0].rate_hz, 250.0f) << "the channel list was re-read";
  EXPECT_FALSE(rig.devices.command(id, "set_rate", "fast").ok());

  EXPECT_TRUE(rig.devices.command(id, "tare").ok());
  const auto after = rig.step(1.0 / 60.0);
  ASSERT_FALSE(after.empty());
  EXPECT_NEAR(after.front().sample.data.orientation[3], 1.0f, 1e-3) << "the tared pose is identity";

  const dx::CommandReply unknown = rig.devices.command(id, "vibrate", "0.5");
  EXPECT_EQ(unknown.result, DX_NOT_SUPPORTED);
  EXPECT_EQ(unknown.reply, "command 'vibrate' not supported (sim_device knows tare, set_rate, leds, rumble)");
  const dx::CommandReply old = rig.devices.command(v1, "leds", "1 0 0 1");
  EXPECT_EQ(old.result, DX_NOT_SUPPORTED);
  EXPECT_EQ(old.reply, "device plugin 'fixture_v1_device' takes no commands (ABI 1)");
  EXPECT_EQ(rig.devices.command(99, "tare").result, DX_NOT_FOUND);
}

TEST(DeviceManager, AbiOnePluginStreamsConvertedSamples) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int id = rig.open("fixture_v1_device");
  const auto samples = rig.step(0.5);
  ASSERT_EQ(samples.size(), 60u);  // 30 polls, a frame of two channels each
  for (size_t i = 0; i < samples.size(); ++i) {
    const dx_sample& s = samples[i].sample;
    EXPECT_EQ(s.struct_size, sizeof(dx_sample));
    EXPECT_EQ(s.sequence, i / 2) << "both channels of a frame share a sequence";
    EXPECT_EQ(s.device_time_ns, 0u);
    EXPECT_EQ(s.quality, DX_QUALITY_UNKNOWN);
    if (s.channel == 1) {
      EXPECT_EQ(s.data.analog.count, 3u);
      EXPECT_FLOAT_EQ(s.data.analog.values[2], 0.5f);
    }
  }
  EXPECT_EQ(rig.snap(id).status, dx::SlotStatus::Streaming);
  EXPECT_STREQ(rig.snap(id).channels[1].units, "");
}

TEST(DeviceManager, BoundPerPollDropsOldestAndCounts) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  dx::WatchdogOptions options;
  options.max_samples_per_poll = 10;
  Rig rig(options);
  const int id = rig.open("sim_device clock=virtual frames=4");
  std::vector<dx::DeviceSample> out;
  for (int i = 0; i < 2; ++i) rig.devices.poll(rig.now += 16 * kMs, out);  // reset, then 4 frames
  ASSERT_EQ(out.size(), 10u);
  EXPECT_EQ(out.back().sample.sequence, 3u) << "the newest are kept";
  EXPECT_EQ(rig.snap(id).dropped, 4u * 6 + 1 - 10);
  EXPECT_EQ(rig.snap(id).samples, 10u);
}

TEST(DeviceManager, ReplaceKeepsTheIdAndSwapsTheDevice) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  Rig rig;
  const int id = rig.open("fixture_v1_device");
  rig.step(0.1);
  EXPECT_EQ(rig.devices.replace(id, *dx::DeviceSpec::parse("sim_device clock=virtual imu=1"), rig.now), id);
  const auto samples = rig.step(0.1);
  const dx::DeviceSnapshot s = rig.snap(id);
  EXPECT_EQ(s.name, "sim_device");
  ASSERT_EQ(s.channels.size(), 10u);
  EXPECT_EQ(s.channels[7].type, DX_CHANNEL_ACCELEROMETER);
  EXPECT_STREQ(s.channels[7].units, "m/s^2");
  EXPECT_STREQ(s.channels[8].units, "rad/s");
  EXPECT_STREQ(s.channels[9].units, "uT");
  bool gravity = false;
  for (const auto& sample : samples) {
    if (sample.sample.type == DX_CHANNEL_ACCELEROMETER) gravity |= std::fabs(sample.sample.data.vector[1] - 9.81f) < 1e-3f;
  }
  EXPECT_TRUE(gravity);
  EXPECT_EQ(rig.devices.replace(42, *dx::DeviceSpec::parse("sim_device"), rig.now), -1);
  EXPECT_FALSE(rig.devices.close(42));
}

}  // namespace

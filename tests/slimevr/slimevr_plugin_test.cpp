// The built slimevr plugin through the real plugin host, with emulated trackers on loopback
// (a free UDP port per test), and once through `deixis devices probe`.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <thread>

#include <deixis/kit/device.hpp>

#include "support/isolated_host.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "emulated_tracker.hpp"
#include "support/command.hpp"
#include "support/plugins.hpp"

namespace {

using dx::test::EmulatedTracker;
using dx::test::free_udp_port;
using Clock = std::chrono::steady_clock;
const dx::slimevr::Mac kMacA = {0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0x01};
const dx::slimevr::Mac kMacB = {0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0x02};
const std::string kSites = "sites=AA:BB:CC:DD:EE:01/0:spine,AA:BB:CC:DD:EE:02/0:head";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

using dx::test::isolated_host_options;

struct Rig {
  dx::PluginHost host{isolated_host_options()};
  uint16_t port = free_udp_port();
  dx::Device device;
  std::vector<dx_sample> samples;  // everything read so far
  bool channels_changed = false;

  Rig() {
    const dx::PluginRecord& record = host.load(std::string(DEIXIS_PLUGIN_DIR) + "/slimevr.so");
    EXPECT_EQ(record.status, dx::PluginStatus::Ok) << record.reason;
  }
  dx::Result<dx::Device> try_open(const std::string& config, bool* config_error = nullptr) {
    return host.open_device("slimevr", config, config_error);
  }
  bool open(const std::string& config = "") {
    auto opened = try_open("udp_port=" + std::to_string(port) + " " + config);
    EXPECT_TRUE(opened) << (opened ? "" : opened.error().message);
    if (!opened) return false;
    device = std::move(*opened);
    return true;
  }
  // Reads (and lets the trackers answer the server) until `done` holds or timeout_ms passes.
  template <typename Done>
  bool read_until(std::initializer_list<EmulatedTracker*> trackers, Done done, int timeout_ms = 3000) {
    const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
    std::vector<dx_sample> buffer(256);
    buffer[0].struct_size = sizeof(dx_sample);
    while (!done()) {
      if (Clock::now() > end) return false;
      buffer[0].struct_size = sizeof(dx_sample);
      const dx::ReadReport report = device.read_batch(buffer, 10);
      EXPECT_EQ(report.outcome, dx::ReadReport::Ok) << report.reason;
      channels_changed = channels_changed || report.channels_changed;
      samples.insert(samples.end(), buffer.begin(), buffer.begin() + report.count);
      for (EmulatedTracker* t : trackers) t->pump(0);
    }
    return true;
  }
  size_t count_on(uint32_t channel) const {
    size_t n = 0;
    for (const dx_sample& s : samples) n += s.channel == channel ? 1 : 0;
    return n;
  }
  std::string reason() const {
    std::string text;
    device.status(&text);
    return text;
  }
};

TEST(SlimeVrPlugin, HandshakeReplyIsExactlyTheServersBytes) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  ASSERT_TRUE(rig.open());
  EXPECT_EQ(rig.device.status(), DX_DEVICE_CONNECTING);
  EXPECT_TRUE(contains(rig.reason(), "waiting for SlimeVR trackers on UDP 127.0.0.1:" + std::to_string(rig.port)))
      << rig.reason();
  EmulatedTracker tracker(rig.port, kMacA);
  ASSERT_TRUE(tracker.connect());
  std::vector<uint8_t> expected(64, 0);
  const std::string hey = "\x03Hey OVR =D 5";
  std::copy(hey.begin(), hey.end(), expected.begin());
  EXPECT_EQ(tracker.handshake_reply(), expected);
}

TEST(SlimeVrPlugin, RotationArrivesOnTheAssignedSiteAndTheServerAnswersLikeSlimeVR) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  ASSERT_TRUE(rig.open(kSites));
  ASSERT_EQ(rig.device.channels().size(), 2u);
  EXPECT_STREQ(rig.device.channels()[0].name, "spine");
  EXPECT_STREQ(rig.device.channels()[1].name, "head");
  EXPECT_STREQ(rig.device.channels()[0].frame, "slimevr");
  EXPECT_EQ(rig.device.channels()[0].type, DX_CHANNEL_ORIENTATION);
  EmulatedTracker tracker(rig.port, kMacA);
  ASSERT_TRUE(tracker.connect());
  tracker.send_sensor_info(0);
  tracker.send_feature_flags();
  const uint64_t before = dx::kit::monotonic_ns();
  tracker.set_number(41);
  tracker.send_rotation(0, 0.5f, 0.5f, 0.5f, 0.5f);
  ASSERT_TRUE(rig.read_until({&tracker}, [&] { return !rig.samples.empty(); }));
  const uint64_t after = dx::kit::monotonic_ns();
  const dx_sample& s = rig.samples[0];
  EXPECT_EQ(s.channel, 0u) << "AA:BB:CC:DD:EE:01/0 is the spine";
  EXPECT_EQ(s.type, DX_CHANNEL_ORIENTATION);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(s.data.orientation[i], 0.5f) << i;
  EXPECT_EQ(s.sequence, 41u) << "the packet number";
  EXPECT_GE(s.timestamp_ns, before);
  EXPECT_LE(s.timestamp_ns, after);
  // The sensor info ack, the feature flags answer and heartbeats (every 500 ms) arrive.
  ASSERT_TRUE(rig.read_until({&tracker}, [&] {
    return tracker.acked().count(0) == 1 && tracker.feature_flags_received() == 1 && tracker.heartbeats_received() >= 2;
  })) << "acked " << tracker.acked().size() << ", flags " << tracker.feature_flags_received() << ", heartbeats "
      << tracker.heartbeats_received();
  EXPECT_EQ(tracker.acked().at(0), 1);
  EXPECT_EQ(rig.device.status(), DX_DEVICE_STREAMING) << rig.reason();
  EXPECT_EQ(rig.device.command("stats").reply, "errors=0 dropped=0");
}

TEST(SlimeVrPlugin, TwoTrackersByMacAndSensorIdAndAnUnassignedSensorAddsAChannel) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  ASSERT_TRUE(rig.open(kSites));
  EmulatedTracker a(rig.port, kMacA), b(rig.port, kMacB);
  ASSERT_TRUE(b.connect());
  ASSERT_TRUE(a.connect());
  b.send_rotation(0, 0, 0, 0.8f, 0.6f);
  a.send_rotation(0, 0, 0, 0, 1);
  ASSERT_TRUE(rig.read_until({&a, &b}, [&] { return rig.count_on(0) == 1 && rig.count_on(1) == 1; }));
  for (const dx_sample& s : rig.samples) {
    EXPECT_FLOAT_EQ(s.data.orientation[3], s.channel == 1 ? 0.6f : 1.0f) << "head is B's, spine is A's";
  }
  EXPECT_FALSE(rig.channels_changed);
  a.send_rotation(1, 1, 0, 0, 0);  // A's extension sensor: in no site
  ASSERT_TRUE(rig.read_until({&a, &b}, [&] { return rig.count_on(2) == 1; }));
  EXPECT_TRUE(rig.channels_changed) << "read returned DX_CHANNELS_CHANGED";
  ASSERT_EQ(rig.device.channels().size(), 3u);
  EXPECT_STREQ(rig.device.channels()[2].name, "tracker_aabbccddee01_1");
  const std::string trackers = rig.device.command("trackers").reply;
  EXPECT_TRUE(contains(trackers, "AA:BB:CC:DD:EE:01 at 127.0.0.1:")) << trackers;
  EXPECT_TRUE(contains(trackers, "sensor 1 -> tracker_aabbccddee01_1")) << trackers;
  EXPECT_TRUE(contains(trackers, "sensor 0 -> head")) << trackers;
}

TEST(SlimeVrPlugin, ReorderedAndDuplicatePacketsAreRejectedAndCounted) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  ASSERT_TRUE(rig.open(kSites));
  EmulatedTracker tracker(rig.port, kMacA);
  ASSERT_TRUE(tracker.connect());
  for (uint64_t n : {10ull, 11ull, 11ull, 9ull, 12ull}) tracker.send_rotation_numbered(n, 0, 0, 0, 0, 1);
  ASSERT_TRUE(rig.read_until({&tracker}, [&] { return !rig.samples.empty() && rig.samples.back().sequence == 12; }));
  std::vector<uint64_t> sequences;
  for (const dx_sample& s : rig.samples) sequences.push_back(s.sequence);
  EXPECT_EQ(sequences, (std::vector<uint64_t>{10, 11, 12}));
  EXPECT_EQ(rig.device.command("stats").reply, "errors=2 dropped=0");
  EXPECT_TRUE(contains(rig.device.command("trackers").reply, "malformed=0 reordered=2"));
}

TEST(SlimeVrPlugin, GarbageDatagramsAreCountedAndTheStreamContinues) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  ASSERT_TRUE(rig.open(kSites));
  EmulatedTracker tracker(rig.port, kMacA);
  ASSERT_TRUE(tracker.connect());
  const std::vector<std::vector<uint8_t>> garbage = {
      {1, 2, 3},                                              // shorter than the header
      {0, 0, 0, 77, 0, 0, 0, 0, 0, 0, 0, 9},                  // unknown type
      {0, 0, 0, 17, 0, 0, 0, 0, 0, 0, 0, 9, 0, 1, 0x3F, 0},   // rotation data cut short
      std::vector<uint8_t>(2000, 0xA5),                       // larger than any packet
  };
  for (const auto& bytes : garbage) tracker.send_raw(bytes);
  tracker.send_rotation(0, 0, 0, 0, 1);
  ASSERT_TRUE(rig.read_until({&tracker}, [&] { return rig.samples.size() == 1; }));
  EXPECT_EQ(rig.device.command("stats").reply, "errors=4 dropped=0");
  EXPECT_EQ(rig.device.status(), DX_DEVICE_STREAMING) << rig.reason();
}

TEST(SlimeVrPlugin, SilentTrackerIsReportedStalledWhileTheOtherStreamsAndRecovers) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  ASSERT_TRUE(rig.open(kSites));
  EmulatedTracker a(rig.port, kMacA), b(rig.port, kMacB);
  ASSERT_TRUE(a.connect());
  ASSERT_TRUE(b.connect());
  b.send_rotation(0, 0, 0, 0.8f, 0.6f);
  // A streams every 20 ms; B stays silent (it does not even answer heartbeats) until the
  // device says it is stalled.
  auto last_send = Clock::now();
  const auto a_streams = [&] {
    if (Clock::now() - last_send > std::chrono::milliseconds(20)) {
      a.send_rotation(0, 0, 0, 0, 1);
      last_send = Clock::now();
    }
  };
  ASSERT_TRUE(rig.read_until({&a}, [&] {
    a_streams();
    return contains(rig.reason(), "stalled");
  }, 5000)) << rig.reason();
  EXPECT_EQ(rig.device.status(), DX_DEVICE_STREAMING) << "the other tracker keeps the device streaming";
  EXPECT_EQ(rig.reason(), "streaming from 1 of 2 tracker(s); stalled (silent for more than 1 s): tracker AA:BB:CC:DD:EE:02 (head)");
  ASSERT_TRUE(rig.read_until({&a}, [&] {
    a_streams();
    for (const dx_sample& s : rig.samples) {
      if (s.channel == 1 && s.quality == 0.0f) return true;
    }
    return false;
  })) << "a quality-0 sample marks the head's data stale";
  const size_t spine_before = rig.count_on(0);
  b.send_rotation(0, 0, 0, 0, 1);  // speaks again
  ASSERT_TRUE(rig.read_until({&a, &b}, [&] {
    a_streams();
    return rig.reason() == "streaming from 2 of 2 tracker(s)";
  })) << rig.reason();
  EXPECT_TRUE(rig.read_until({&a, &b}, [&] {
    a_streams();
    return rig.count_on(0) > spine_before;
  })) << "the spine streamed throughout";
}

TEST(SlimeVrPlugin, EveryTrackerSilentStallsTheDevice) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  ASSERT_TRUE(rig.open(kSites));
  EmulatedTracker a(rig.port, kMacA);
  ASSERT_TRUE(a.connect());
  a.send_rotation(0, 0, 0, 0, 1);
  ASSERT_TRUE(rig.read_until({}, [&] { return rig.device.status() == DX_DEVICE_STALLED; }, 5000)) << rig.reason();
  EXPECT_EQ(rig.reason(), "every tracker stalled (silent for more than 1 s): tracker AA:BB:CC:DD:EE:01 (spine)");
  a.send_heartbeat();  // any packet is a sign of life
  a.send_rotation(0, 0, 0, 0, 1);
  ASSERT_TRUE(rig.read_until({&a}, [&] { return rig.device.status() == DX_DEVICE_STREAMING; })) << rig.reason();
}

TEST(SlimeVrPlugin, BadConfigIsRefusedNamingTheKey) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"bind=localhost", "bind=localhost: expected an IPv4 address such as 127.0.0.1 or 0.0.0.0"},
      {"bind=127.0.0.300", "bind=127.0.0.300: expected an IPv4 address"},
      {"udp_port=0", "udp_port=0: expected an integer in 1..65535"},
      {"udp_port=65536", "udp_port=65536: expected an integer in 1..65535"},
      {"udp_port=abc", "udp_port=abc: expected an integer in 1..65535"},
      {"port=6969", "unknown config key 'port' (known: udp_port, bind, sites, realtime)"},
      {"realtime=yes", "realtime=yes: expected one of auto|on|off"},
      {"sites=AA:BB:CC:DD:EE:01:spine", "sites item 'AA:BB:CC:DD:EE:01:spine': '/' and a sensor id must follow"},
  };
  for (const auto& [config, reason] : cases) {
    bool config_error = false;
    auto opened = rig.try_open(config, &config_error);
    ASSERT_FALSE(opened) << config;
    EXPECT_TRUE(config_error) << config << ": not retried";
    EXPECT_TRUE(contains(opened.error().message, reason)) << opened.error().message;
  }
}

TEST(SlimeVrPlugin, PortInUseIsAClearRetryableError) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  ASSERT_TRUE(rig.open());
  bool config_error = true;
  auto second = rig.try_open("udp_port=" + std::to_string(rig.port), &config_error);
  ASSERT_FALSE(second);
  EXPECT_FALSE(config_error) << "the port may be free later: the host retries";
  EXPECT_TRUE(contains(second.error().message, "cannot bind UDP 127.0.0.1:" + std::to_string(rig.port) +
                                                   ": Address already in use (another SlimeVR server or deixis"))
      << second.error().message;
}

TEST(SlimeVrPlugin, BindAddressDecidesWhereTrackersAreHeard) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  Rig rig;
  // 192.0.2.1 (TEST-NET-1) is on no local interface.
  auto absent = rig.try_open("bind=192.0.2.1 udp_port=" + std::to_string(rig.port));
  ASSERT_FALSE(absent);
  EXPECT_TRUE(contains(absent.error().message, "cannot bind UDP 192.0.2.1:" + std::to_string(rig.port) +
                                                   ": Cannot assign requested address"))
      << absent.error().message;
  ASSERT_TRUE(rig.open("bind=0.0.0.0"));
  EXPECT_TRUE(contains(rig.reason(), "on UDP 0.0.0.0:")) << rig.reason();
  EmulatedTracker tracker(rig.port, kMacA);  // sends to 127.0.0.1, which 0.0.0.0 covers
  ASSERT_TRUE(tracker.connect());
  tracker.send_rotation(0, 0, 0, 0, 1);
  ASSERT_TRUE(rig.read_until({&tracker}, [&] { return rig.samples.size() == 1; }));
}

TEST(SlimeVrPlugin, DevicesProbeStreamsFromAnEmulatedTracker) {
  DEIXIS_REQUIRE_PLUGIN("slimevr");
  const uint16_t port = free_udp_port();
  std::atomic<bool> stop{false};
  std::thread firmware([&] {
    EmulatedTracker tracker(port, kMacA);
    while (!stop && !tracker.connect(200)) {
    }
    tracker.send_sensor_info(0);
    while (!stop) {
      tracker.send_rotation(0, 0, 0, 0, 1);
      tracker.pump(10);
    }
  });
  const dx::test::CommandResult run =
      dx::test::run_deixis("devices probe \"slimevr udp_port=" + std::to_string(port) + "\" --seconds 1.5 --json");
  stop = true;
  firmware.join();
  const nlohmann::json probe = nlohmann::json::parse(run.output, nullptr, false);
  ASSERT_FALSE(probe.is_discarded()) << run.output;
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(probe["device"], "slimevr");
  EXPECT_EQ(probe["status"], "streaming") << probe["reason"];
  EXPECT_EQ(probe["reason"], "streaming from 1 of 1 tracker(s)");
  ASSERT_EQ(probe["channels"].size(), 1u) << run.output;
  EXPECT_EQ(probe["channels"][0]["name"], "tracker_aabbccddee01_0");
  EXPECT_EQ(probe["channels"][0]["type"], "orientation");
  EXPECT_GT(probe["samples"].get<int>(), 20) << run.output;
  EXPECT_EQ(probe["errors"], 0) << run.output;
}

}  // namespace

// The real threespace plugin, loaded by the plugin host, against the 3-Space emulator on ptys:
// handshake bytes, one and five units, faults counted and skipped, silence, unplug and replug
// through DeviceManager, commands, a refused 3.x firmware, config errors, and the CLI probe.
// Timeouts are generous (a loaded 2-core machine); no test asserts a timing.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include <deixis/kit/reader_thread.hpp>

#include "support/isolated_host.hpp"
#include "deixis/device/device_manager.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "emulator.hpp"
#include "support/command.hpp"
#include "support/plugins.hpp"

namespace {

using dx::test::ThreeSpaceEmulator;
using Bytes = std::vector<uint8_t>;
const std::string kPlugin = std::string(DEIXIS_PLUGIN_DIR) + "/threespace.so";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string link_path(const std::string& name) {
  return dx::test::temp_path("deixis_threespace_test_", name + "_" + std::to_string(::getpid())).string();
}

using dx::test::isolated_host_options;

struct Host {
  dx::PluginHost host{isolated_host_options()};
  Host() {
    const dx::PluginRecord& record = host.load(kPlugin);
    EXPECT_EQ(record.status, dx::PluginStatus::Ok) << record.reason;
  }
};

// Reads until `want` samples arrived or `timeout_ms` passed.
std::vector<dx_sample> read_samples(dx::Device& device, size_t want, int timeout_ms, dx::ReadReport* last = nullptr) {
  std::vector<dx_sample> all;
  std::vector<dx_sample> buffer(256);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (all.size() < want && std::chrono::steady_clock::now() < deadline) {
    const dx::ReadReport report = device.read_batch(buffer, 20);
    if (last != nullptr) *last = report;
    if (report.outcome == dx::ReadReport::Failed) break;
    EXPECT_EQ(report.outcome, dx::ReadReport::Ok) << report.reason;
    all.insert(all.end(), buffer.begin(), buffer.begin() + report.count);
  }
  return all;
}

uint64_t stat(dx::Device& device, const std::string& key) {
  const dx::CommandReply reply = device.command("stats");
  const size_t at = reply.reply.find(key + "=");
  return at == std::string::npos ? ~0ull : std::stoull(reply.reply.substr(at + key.size() + 1));
}

std::vector<ThreeSpaceEmulator::Received> commands_of(const ThreeSpaceEmulator& emulator, uint8_t command) {
  std::vector<ThreeSpaceEmulator::Received> out;
  for (const auto& r : emulator.received()) {
    if (r.command == command) out.push_back(r);
  }
  return out;
}

TEST(ThreeSpace, OneWiredUnitSyncsThenStreamsTaredQuaternions) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator emulator({link_path("one")});
  Host h;
  auto device = h.host.open_device("threespace", "port=" + emulator.port());
  ASSERT_TRUE(device) << device.error().message;
  ASSERT_EQ(device->channels().size(), 1u);
  EXPECT_STREQ(device->channels()[0].name, "unit0");
  EXPECT_STREQ(device->channels()[0].frame, "threespace");
  EXPECT_EQ(device->channels()[0].type, DX_CHANNEL_ORIENTATION);
  EXPECT_FLOAT_EQ(device->channels()[0].rate_hz, 120.0f);

  const auto samples = read_samples(*device, 60, 5000);
  ASSERT_GE(samples.size(), 60u);
  std::string reason;
  EXPECT_EQ(device->status(&reason), DX_DEVICE_STREAMING) << reason;
  EXPECT_TRUE(contains(reason, "firmware 25Apr2013A00")) << reason;
  for (size_t i = 1; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].sequence, samples[i - 1].sequence + 1);
    EXPECT_GE(samples[i].timestamp_ns, samples[i - 1].timestamp_ns);
    EXPECT_GT(samples[i].device_time_ns, samples[i - 1].device_time_ns);
  }
  const float* q = samples.back().data.orientation;
  EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0f, 1e-5);
  EXPECT_EQ(stat(*device, "errors"), 0u);

  // The handshake, in order, byte for byte.
  std::vector<Bytes> raw;
  for (const auto& r : emulator.received()) raw.push_back(r.raw);
  const std::vector<Bytes> expected = {
      {0xF7, 0x56, 0x56},                                                   // stop streaming
      {0xF7, 0xDD, 0x00, 0x00, 0x00, 0x4B, 0x28},                           // header: success, timestamp, checksum, length
      {0xF9, 0xDF, 0xDF},                                                   // firmware version, with header
      {0xF7, 0x50, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x49},   // slot 0: tared quaternion
      {0xF7, 0x52, 0x00, 0x00, 0x20, 0x8D, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0, 0xFB},  // 8333 us, forever, no delay
      {0xF9, 0x55, 0x55},                                                   // start, streamed with header
  };
  ASSERT_GE(raw.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(raw[i], expected[i]) << "command " << i;
}

// A unit that answers 0xDF 450 ms late gets the query again at 200 and 400 ms and answers every
// one: the answers to the repeats arrive while it streams, and are no damaged packets.
TEST(ThreeSpace, LateAnswersToARepeatedFirmwareQueryAreNotErrors) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator::Options options{link_path("slow")};
  options.version_delay_ms = 450;
  ThreeSpaceEmulator emulator(options);
  Host h;
  auto device = h.host.open_device("threespace", "port=" + emulator.port());
  ASSERT_TRUE(device) << device.error().message;
  const auto samples = read_samples(*device, 120, 5000);
  ASSERT_GE(samples.size(), 120u);
  size_t queries = 0;
  for (const auto& r : emulator.received()) queries += r.command == 0xDF ? 1 : 0;
  EXPECT_GE(queries, 2u) << "the driver did not repeat the query: the test shows nothing";
  EXPECT_EQ(stat(*device, "errors"), 0u) << queries << " queries, all answered";
}

TEST(ThreeSpace, FiveLogicalIdsOnOneDongleStreamOnFiveChannels) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator emulator({link_path("five"), {0, 1, 2, 3, 4}});
  Host h;
  auto device = h.host.open_device("threespace", "port=" + emulator.port() +
                                                     " ids=0,1,2,3,4 sites=spine,head,left_arm,right_arm,pelvis");
  ASSERT_TRUE(device) << device.error().message;
  ASSERT_EQ(device->channels().size(), 5u);
  EXPECT_STREQ(device->channels()[1].name, "head");
  const auto samples = read_samples(*device, 5 * 40, 6000);
  std::vector<uint64_t> per_channel(5);
  for (const dx_sample& s : samples) per_channel.at(s.channel)++;
  for (size_t c = 0; c < 5; ++c) EXPECT_GE(per_channel[c], 30u) << "channel " << c;
  EXPECT_EQ(stat(*device, "errors"), 0u);

  const auto header = commands_of(emulator, 0xDB);
  ASSERT_FALSE(header.empty()) << "the wireless response header is set on the dongle";
  EXPECT_EQ(header[0].raw, (Bytes{0xF7, 0xDB, 0x00, 0x00, 0x00, 0x5B, 0x36}));
  std::vector<int> queried, started;
  for (const auto& r : commands_of(emulator, 0xDF)) queried.push_back(r.id);
  for (const auto& r : commands_of(emulator, 0x55)) started.push_back(r.id);
  EXPECT_EQ(queried, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(started, (std::vector<int>{0, 1, 2, 3, 4, -1})) << "each id (0xFA framing), then the dongle";
  EXPECT_EQ(commands_of(emulator, 0xDF)[3].raw, (Bytes{0xFA, 0x03, 0xDF, 0xE2}));
}

TEST(ThreeSpace, OneUnitPerPortStreamsIndependently) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator a({link_path("port_a")});
  ThreeSpaceEmulator b({link_path("port_b")});
  Host h;
  auto da = h.host.open_device("threespace", "port=" + a.port() + " sites=head");
  auto db = h.host.open_device("threespace", "port=" + b.port() + " sites=spine");
  ASSERT_TRUE(da && db);
  EXPECT_GE(read_samples(*da, 30, 5000).size(), 30u);
  EXPECT_GE(read_samples(*db, 30, 5000).size(), 30u);
  EXPECT_STREQ(db->channels()[0].name, "spine");
}

TEST(ThreeSpace, GarbageBadChecksumAndTruncatedPacketsAreCountedAndSkipped) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator emulator({link_path("faults")});
  Host h;
  auto device = h.host.open_device("threespace", "port=" + emulator.port());
  ASSERT_TRUE(device);
  std::vector<dx_sample> samples = read_samples(*device, 10, 5000);
  ASSERT_GE(samples.size(), 10u);
  ASSERT_EQ(stat(*device, "errors"), 0u);
  auto next_tick = [&] {
    const uint64_t t = emulator.ticks();
    return ThreeSpaceEmulator::wait_until([&] { return emulator.ticks() >= t + 2; }, 3000);
  };
  emulator.inject_garbage({0x42, 0xFF, 0x13, 0x37, 0xF7, 0x99});
  ASSERT_TRUE(next_tick());
  emulator.corrupt_next_checksum();
  ASSERT_TRUE(next_tick());
  emulator.truncate_next(11);
  ASSERT_TRUE(next_tick());
  // Everything valid the emulator sent arrives: the stream went on past every fault.
  const uint64_t sent_after_faults = emulator.sent(0);
  auto more = read_samples(*device, sent_after_faults + 10 - samples.size(), 5000);
  samples.insert(samples.end(), more.begin(), more.end());
  EXPECT_GE(samples.size(), sent_after_faults + 10);
  EXPECT_EQ(stat(*device, "errors"), 3u) << "one per fault";
  std::string reason;
  EXPECT_EQ(device->status(&reason), DX_DEVICE_STREAMING) << reason;
  for (size_t i = 1; i < samples.size(); ++i) ASSERT_EQ(samples[i].sequence, samples[i - 1].sequence + 1);
}

dx::WatchdogOptions quick_watchdog() {
  dx::WatchdogOptions options;
  options.stall_after_s = 0.5;
  options.backoff_initial_s = 0.1;
  options.backoff_max_s = 0.4;
  options.presence_poll_s = 0.05;
  return options;
}

uint64_t now_ns() { return ThreeSpaceEmulator::monotonic_us() * 1000; }

// DeviceManager on the real clock, polled every 5 ms until `done` or the timeout.
struct Managed {
  Host h;
  std::vector<std::string> log;
  dx::DeviceManager devices{h.host, quick_watchdog(), [this](dx_log_level, const std::string& line) { log.push_back(line); }};
  std::vector<dx::DeviceSample> samples;
  int open(const std::string& spec) { return devices.open(*dx::DeviceSpec::parse(spec), now_ns()); }
  dx::DeviceSnapshot snap(int id) { return devices.snapshot(now_ns()).at(static_cast<size_t>(id - 1)); }
  bool poll_until(int id, dx::SlotStatus status, int timeout_ms) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
      devices.poll(now_ns(), samples);
      if (snap(id).status == status) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
};

TEST(ThreeSpace, SilenceStallsAndTheStreamComesBack) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator emulator({link_path("silence")});
  Managed m;
  const int id = m.open("threespace port=" + emulator.port());
  ASSERT_TRUE(m.poll_until(id, dx::SlotStatus::Streaming, 5000)) << m.snap(id).reason;
  emulator.set_silent(true);
  ASSERT_TRUE(m.poll_until(id, dx::SlotStatus::Stalled, 5000)) << m.snap(id).reason;
  EXPECT_TRUE(contains(m.snap(id).reason, "no valid sample")) << m.snap(id).reason;
  emulator.set_silent(false);
  ASSERT_TRUE(m.poll_until(id, dx::SlotStatus::Streaming, 8000)) << m.snap(id).reason;
}

TEST(ThreeSpace, UnplugReopensAndStreamsAgainAfterReplug) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator emulator({link_path("unplug")});
  Managed m;
  const int id = m.open("threespace port=" + emulator.port());
  ASSERT_TRUE(m.poll_until(id, dx::SlotStatus::Streaming, 5000)) << m.snap(id).reason;
  emulator.unplug();
  ASSERT_TRUE(m.poll_until(id, dx::SlotStatus::Reopening, 5000)) << m.snap(id).reason;
  EXPECT_TRUE(contains(m.snap(id).last_error, "hung up") || contains(m.snap(id).last_error, "end of file"))
      << m.snap(id).last_error;
  EXPECT_EQ(m.h.host.device_present("threespace", "port=" + emulator.port()), 0) << "the link is gone";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  emulator.replug();
  ASSERT_TRUE(m.poll_until(id, dx::SlotStatus::Streaming, 8000)) << m.snap(id).reason;
  EXPECT_GE(m.snap(id).reopens, 1u);
}

TEST(ThreeSpace, TareAndSetRateReachTheSensorAsTheirBytes) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator emulator({link_path("commands"), {1, 2}});
  Host h;
  auto device = h.host.open_device("threespace", "port=" + emulator.port() + " ids=1,2 sites=spine,head");
  ASSERT_TRUE(device);
  ASSERT_GE(read_samples(*device, 10, 5000).size(), 10u);
  emulator.clear_received();

  dx::CommandReply reply = device->command("tare", "head");
  ASSERT_TRUE(reply.ok()) << reply.reply;
  EXPECT_EQ(reply.reply, "tared head");
  ASSERT_TRUE(ThreeSpaceEmulator::wait_until([&] { return emulator.tares(1) == 1; }, 3000));
  EXPECT_EQ(emulator.tares(0), 0u);
  EXPECT_EQ(commands_of(emulator, 0x60).at(0).raw, (Bytes{0xF8, 0x02, 0x60, 0x62}));
  EXPECT_TRUE(device->command("tare").ok());
  ASSERT_TRUE(ThreeSpaceEmulator::wait_until([&] { return emulator.tares(0) == 1 && emulator.tares(1) == 2; }, 3000));
  EXPECT_EQ(device->command("tare", "knee").result, DX_INVALID_ARGUMENT);

  reply = device->command("set_rate", "200");
  ASSERT_TRUE(reply.ok()) << reply.reply;
  ASSERT_TRUE(ThreeSpaceEmulator::wait_until([&] { return emulator.interval_us(1) == 5000; }, 3000));
  EXPECT_EQ(commands_of(emulator, 0x52).at(0).raw,
            (Bytes{0xF8, 0x01, 0x52, 0x00, 0x00, 0x13, 0x88, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0, 0xEA}));
  dx::ReadReport report;
  read_samples(*device, 20, 3000, &report);
  EXPECT_FLOAT_EQ(device->channels()[0].rate_hz, 200.0f) << "re-read after DX_CHANNELS_CHANGED";
  EXPECT_EQ(device->command("set_rate", "fast").result, DX_INVALID_ARGUMENT);
  EXPECT_EQ(device->command("calibrate").result, DX_NOT_SUPPORTED);
}

TEST(ThreeSpace, FirmwareThreeIsRefusedWithTheReason) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator::Options options{link_path("v3")};
  options.firmware = "3.0.6";
  ThreeSpaceEmulator emulator(options);
  Host h;
  auto device = h.host.open_device("threespace", "port=" + emulator.port());
  ASSERT_TRUE(device);
  dx::ReadReport report;
  const auto samples = read_samples(*device, 1, 5000, &report);
  EXPECT_TRUE(samples.empty());
  EXPECT_EQ(report.outcome, dx::ReadReport::Failed);
  EXPECT_EQ(report.code, DX_NOT_SUPPORTED);
  EXPECT_TRUE(contains(report.reason, "firmware '3.0.6' is 3-Space 3.x")) << report.reason;
  std::string reason;
  EXPECT_EQ(device->status(&reason), DX_DEVICE_FAILED);
  EXPECT_TRUE(commands_of(emulator, 0x55).empty()) << "never asked to stream";
}

TEST(ThreeSpace, ConfigErrorsNameTheKey) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  Host h;
  bool config_error = false;
  auto unknown = h.host.open_device("threespace", "port=/dev/null speed=9", &config_error);
  ASSERT_FALSE(unknown);
  EXPECT_TRUE(config_error);
  EXPECT_TRUE(contains(unknown.error().message, "speed")) << unknown.error().message;
  auto missing = h.host.open_device("threespace", "baud=115200", &config_error);
  ASSERT_FALSE(missing);
  EXPECT_TRUE(config_error);
  EXPECT_TRUE(contains(missing.error().message, "port")) << missing.error().message;
  auto bad_ids = h.host.open_device("threespace", "port=/dev/null ids=0,20", &config_error);
  EXPECT_TRUE(!bad_ids && config_error && contains(bad_ids.error().message, "'20'")) << bad_ids.error().message;
  auto sites = h.host.open_device("threespace", "port=/dev/null ids=0,1 sites=head", &config_error);
  EXPECT_TRUE(!sites && config_error && contains(sites.error().message, "1 names for 2 units")) << sites.error().message;
  auto realtime = h.host.open_device("threespace", "port=/dev/null realtime=fast", &config_error);
  EXPECT_TRUE(!realtime && config_error && contains(realtime.error().message, "realtime=fast")) << realtime.error().message;
}

// The reader thread's scheduling (kit/reader_thread.hpp), as the "priority" command reports it
// once the thread runs.
std::string reader_priority(dx::Device& device) {
  std::string reply;
  ThreeSpaceEmulator::wait_until([&] { return (reply = device.command("priority").reply) != "no reader thread"; }, 5000);
  return reply;
}

TEST(ThreeSpace, TheReaderThreadRunsRealtimeUnlessTurnedOff) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  ThreeSpaceEmulator emulator({link_path("rt")});
  Host h;
  {
    auto device = h.host.open_device("threespace", "port=" + emulator.port() + " realtime=off");
    ASSERT_TRUE(device) << device.error().message;
    EXPECT_EQ(reader_priority(*device), "normal (realtime=off)");
  }
  std::string refused;
  const bool granted = dx::kit::check_realtime(dx::kit::Realtime::kOn, refused);
  auto device = h.host.open_device("threespace", "port=" + emulator.port() + " realtime=on");
  if (granted) {
    ASSERT_TRUE(device) << device.error().message;
    EXPECT_EQ(reader_priority(*device), "SCHED_FIFO 10");
    EXPECT_GE(read_samples(*device, 30, 5000).size(), 30u);  // and it streams
  } else {
    ASSERT_FALSE(device);
    EXPECT_TRUE(contains(device.error().message, "realtime=on")) << device.error().message;
  }
}

TEST(ThreeSpace, AMissingPortIsRetryableAndNotPresent) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  Host h;
  const std::string port = link_path("absent");
  bool config_error = true;
  auto device = h.host.open_device("threespace", "port=" + port, &config_error);
  ASSERT_FALSE(device);
  EXPECT_FALSE(config_error) << "the hardware may come back";
  EXPECT_TRUE(contains(device.error().message, port)) << device.error().message;
  EXPECT_EQ(h.host.device_present("threespace", "port=" + port), 0);
  EXPECT_EQ(h.host.device_present("threespace", "port=/dev/null"), 1);
  EXPECT_EQ(h.host.device_present("threespace", "nonsense"), -1);
}

TEST(ThreeSpace, DevicesProbeStreamsThroughTheCli) {
  DEIXIS_REQUIRE_PLUGIN("threespace");
  if (!std::filesystem::exists(DEIXIS_BIN_DIR "/deixis")) GTEST_SKIP() << "no deixis binary in " DEIXIS_BIN_DIR;
  ThreeSpaceEmulator emulator({link_path("probe")});
  const dx::test::CommandResult run =
      dx::test::run_deixis("devices probe \"threespace port=" + emulator.port() + " sites=head\" --seconds 1.5 --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json probe = nlohmann::json::parse(run.output, nullptr, false);
  ASSERT_FALSE(probe.is_discarded()) << run.output;
  EXPECT_EQ(probe["device"], "threespace");
  EXPECT_EQ(probe["status"], "streaming") << run.output;
  ASSERT_EQ(probe["channels"].size(), 1u);
  EXPECT_EQ(probe["channels"][0]["name"], "head");
  EXPECT_EQ(probe["channels"][0]["type"], "orientation");
  EXPECT_GT(probe["samples"].get<int>(), 60);
  EXPECT_EQ(probe["errors"], 0);
}

}  // namespace

// DeviceManager's background reopen (WatchdogOptions::background_reopen, on by default) on the
// monotonic clock: a device whose reopen handshakes for 1.5 s (fixture_slow_open) delays
// neither poll() nor another device's samples; closing or destroying the manager while such
// an open is in flight neither waits for ever nor leaks what the open brings. The waits are
// the fixture's own sleeps; bounds on wall time are generous (a blocked poll takes the whole
// 1.5 s, the asserts allow a third of it).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "deixis/device/device_manager.hpp"

namespace {

namespace fs = std::filesystem;
constexpr uint64_t kSecond = 1000000000ull;
const std::string kSlowOpen = std::string(DEIXIS_DEVICE_FIXTURE_DIR) + "/fixture_slow_open.so";
const std::string kGoodDevice = std::string(DEIXIS_PLUGIN_FIXTURE_DIR) + "/fixture_good_device.so";
const std::string kThrowsInOpen = std::string(DEIXIS_PLUGIN_FIXTURE_DIR) + "/fixture_throws_in_open.so";

uint64_t monotonic_ns() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

dx::PluginHostOptions isolated() {
  dx::PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  options.on_error = [](const std::string&) {};
  return options;
}

// Back-off of 10 ms: the reopen starts at the poll after the loss, not 0.25 s later.
dx::WatchdogOptions quick_backoff(bool background = true) {
  dx::WatchdogOptions options;
  options.backoff_initial_s = 0.01;
  options.background_reopen = background;
  return options;
}

struct Host {
  dx::PluginHost host{isolated()};
  Host() {
    for (const std::string& path : {kSlowOpen, kGoodDevice, kThrowsInOpen}) {
      const dx::PluginRecord& record = host.load(path);
      EXPECT_EQ(record.status, dx::PluginStatus::Ok) << path << ": " << record.reason;
    }
  }
};

dx::DeviceSnapshot snap(const dx::DeviceManager& devices, int id) {
  for (auto& s : devices.snapshot(monotonic_ns())) {
    if (s.id == id) return s;
  }
  ADD_FAILURE() << "no slot " << id;
  return {};
}

// Polls every 2 ms until `until` holds or 5 s passed; false on the timeout.
template <class Until>
bool poll_until(dx::DeviceManager& devices, Until until) {
  std::vector<dx::DeviceSample> out;
  for (const uint64_t end = monotonic_ns() + 5 * kSecond; monotonic_ns() < end;) {
    out.clear();
    devices.poll(monotonic_ns(), out);
    if (until()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

// The fixture's "counts" over a device of its own: how many devices it opened and closed.
std::string counts(dx::Device& probe) { return probe.command("counts").reply; }

// What a streaming device saw while another one reopened with a 1.5 s handshake.
struct SlowReopen {
  size_t polls_while_opening = 0;  // polls that found the slow slot's open in flight
  double longest_poll_s = 0;       // the longest poll() call
  double longest_gap_s = 0;        // the longest time between two polls delivering the other device
  dx::DeviceSnapshot slow;         // the slow slot at the end
};

// The streaming device is opened first, so in each poll it is read before the slow one reopens.
SlowReopen run_slow_reopen(bool background) {
  Host h;
  dx::DeviceManager devices(h.host, quick_backoff(background));
  const int other = devices.open(*dx::DeviceSpec::parse("fixture_good_device"), monotonic_ns());
  const int slow = devices.open(*dx::DeviceSpec::parse("fixture_slow_open open_ms=1500 lose_after=3"), monotonic_ns());
  SlowReopen figures;
  std::vector<dx::DeviceSample> out;
  uint64_t last_delivery = monotonic_ns();
  for (const uint64_t end = monotonic_ns() + 10 * kSecond; monotonic_ns() < end;) {
    out.clear();
    const uint64_t start = monotonic_ns();
    devices.poll(start, out);
    figures.longest_poll_s = std::max(figures.longest_poll_s, (monotonic_ns() - start) * 1e-9);
    if (std::any_of(out.begin(), out.end(), [&](const dx::DeviceSample& s) { return s.device_id == other; })) {
      figures.longest_gap_s = std::max(figures.longest_gap_s, (start - last_delivery) * 1e-9);
      last_delivery = start;
    }
    figures.slow = snap(devices, slow);
    if (figures.slow.opening) {
      ++figures.polls_while_opening;
      EXPECT_EQ(figures.slow.status, dx::SlotStatus::Reopening) << "an open in flight shows as reopening";
      EXPECT_NE(figures.slow.reason.find("opening in the background"), std::string::npos) << figures.slow.reason;
    }
    if (figures.slow.reopens == 1 && figures.slow.status == dx::SlotStatus::Streaming) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(snap(devices, other).status, dx::SlotStatus::Streaming);
  std::printf("background_reopen=%d: %zu polls during the reopen, longest poll %.2f ms, longest gap of the other "
              "device %.2f ms\n",
              background ? 1 : 0, figures.polls_while_opening, figures.longest_poll_s * 1e3, figures.longest_gap_s * 1e3);
  return figures;
}

TEST(BackgroundReopen, ASlowReopenBlocksNeitherPollNorTheOtherDevice) {
  const SlowReopen figures = run_slow_reopen(true);
  EXPECT_EQ(figures.slow.reopens, 1u);
  EXPECT_EQ(figures.slow.status, dx::SlotStatus::Streaming) << figures.slow.reason;
  EXPECT_FALSE(figures.slow.opening);
  // 1.5 s of handshake at a poll every ~2 ms: hundreds of polls, each quick, each with samples.
  EXPECT_GE(figures.polls_while_opening, 50u);
  EXPECT_LT(figures.longest_poll_s, 0.5);
  EXPECT_LT(figures.longest_gap_s, 0.5);
}

TEST(BackgroundReopen, InPollTheSameReopenBlocksThePollAndTheOtherDevice) {
  // What the test above would see without the worker: the check can fail.
  const SlowReopen figures = run_slow_reopen(false);
  EXPECT_EQ(figures.slow.reopens, 1u);
  EXPECT_EQ(figures.polls_while_opening, 0u);
  EXPECT_GE(figures.longest_poll_s, 1.4);
  EXPECT_GE(figures.longest_gap_s, 1.4);
}

TEST(BackgroundReopen, FailedBackgroundOpensAreCountedAndRetried) {
  Host h;
  dx::DeviceManager devices(h.host, quick_backoff());
  const int id = devices.open(*dx::DeviceSpec::parse("fixture_throws_in_open"), monotonic_ns());
  ASSERT_EQ(snap(devices, id).errors, 1u) << "the first open, in open()";
  // Back-off 10, 20, 40 ms...: a few attempts within 5 s, each on a worker.
  size_t polls_opening = 0;
  ASSERT_TRUE(poll_until(devices, [&] {
    polls_opening += snap(devices, id).opening;
    return snap(devices, id).errors >= 4;
  }));
  EXPECT_GE(polls_opening, 3u) << "each attempt shows until the next poll collects it";
  const dx::DeviceSnapshot s = snap(devices, id);
  EXPECT_EQ(s.status, dx::SlotStatus::Reopening);
  EXPECT_NE(s.last_error.find("open threw an exception"), std::string::npos) << s.last_error;
  EXPECT_EQ(s.reopens, 0u);
}

TEST(BackgroundReopen, DestroyingTheManagerWaitsForTheOpenAndClosesItsDevice) {
  Host h;
  dx::Result<dx::Device> probe = h.host.open_device("fixture_slow_open", "");
  ASSERT_TRUE(probe) << probe.error().message;
  auto devices = std::make_unique<dx::DeviceManager>(h.host, quick_backoff());
  const int id = devices->open(*dx::DeviceSpec::parse("fixture_slow_open open_ms=500 lose_after=1"), monotonic_ns());
  ASSERT_TRUE(poll_until(*devices, [&] { return snap(*devices, id).opening; }));
  EXPECT_EQ(counts(*probe), "opened=2 closed=1") << "the probe and the first device, lost";
  const auto start = std::chrono::steady_clock::now();
  devices.reset();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(took, 5.0) << "never hangs: it waits for the open's 0.5 s";
  EXPECT_EQ(counts(*probe), "opened=3 closed=2") << "the reopen finished and its device was closed";
  EXPECT_EQ(h.host.open_device_count("fixture_slow_open"), 1) << "only the probe";
}

TEST(BackgroundReopen, CloseDuringAnOpenReturnsAtOnceAndALaterPollClosesWhatItBrought) {
  Host h;
  dx::Result<dx::Device> probe = h.host.open_device("fixture_slow_open", "");
  ASSERT_TRUE(probe) << probe.error().message;
  const std::string gate = (fs::path(DEIXIS_TEST_BINARY_DIR) / "background_reopen_gate").string();
  std::ofstream(gate) << "the reopen waits while this file exists\n";
  dx::DeviceManager devices(h.host, quick_backoff());
  const int id = devices.open(*dx::DeviceSpec::parse("fixture_slow_open lose_after=1 gate=" + gate), monotonic_ns());
  ASSERT_TRUE(poll_until(devices, [&] { return snap(devices, id).opening; }));

  const dx::Status refused = devices.reload_plugin("fixture_good_device");
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.message(),
            "cannot reload plugin 'fixture_good_device' while a device is being opened in the background (id 1); try "
            "again when it is done");
  // The gate is still there, so the open has not returned: close cannot have waited for it.
  ASSERT_TRUE(devices.close(id));
  EXPECT_EQ(snap(devices, id).status, dx::SlotStatus::Closed);
  EXPECT_FALSE(snap(devices, id).opening);
  EXPECT_EQ(counts(*probe), "opened=2 closed=1");

  fs::remove(gate);
  EXPECT_TRUE(poll_until(devices, [&] { return counts(*probe) == "opened=3 closed=2"; })) << counts(*probe);
  EXPECT_EQ(snap(devices, id).status, dx::SlotStatus::Closed) << "a closed slot stays closed";
  EXPECT_TRUE(devices.reload_plugin("fixture_good_device")) << "nothing in flight any more";
}

}  // namespace

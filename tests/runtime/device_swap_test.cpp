// The live swap the product promises: a running app follows the synthetic vest, then a
// recording of it replayed, then real hardware (a 3-Space bus on a pseudo-terminal, played
// by the protocol emulator) — each swapped in while the app runs, the character re-bound to
// the new device's sites every time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>

#include "deixis/recording/recording.hpp"
#include "deixis/runtime/systems.hpp"
#include "runtime_test_util.hpp"
#include "support/plugins.hpp"
#include "threespace/emulator.hpp"

namespace dx::runtime {
namespace {

using test::offscreen_options;
using test::test_host;

const char* kSites = "spine,head,right_upper_arm,right_forearm,right_hand";

// A recording of sim_device (clock=virtual): `reads` reads of every channel.
std::string record_sim(PluginHost& host, const std::string& path, int reads) {
  std::filesystem::remove(path);
  auto device = host.open_device("sim_device", "clock=virtual rate=120 seed=5");
  EXPECT_TRUE(device) << device.error().message;
  auto writer = recording::Writer::create(path);
  EXPECT_TRUE(writer) << writer.error().message;
  if (!device || !writer) return path;
  auto id = (*writer)->add_device("sim_device", "clock=virtual rate=120 seed=5", device->channels());
  EXPECT_TRUE(id);
  std::vector<dx_sample> samples(256);
  for (int i = 0; i < reads; ++i) {
    auto n = device->read(samples);
    if (!n) break;
    for (uint32_t k = 0; k < *n; ++k) EXPECT_TRUE((*writer)->append(*id, samples[k]).ok());
  }
  EXPECT_TRUE((*writer)->close().ok());
  return path;
}

// The name of the device entity the character's drive follows ("" when none).
std::string driving_device(App& app) {
  std::string name;
  app.world().each<DeviceDrive>([&](const DeviceDrive& drive) {
    if (const DeviceInput* input = app.world().get<DeviceInput>(drive.device)) name = input->name;
  });
  return name;
}

size_t driven_sites(App& app) {
  size_t sites = 0;
  app.world().each<DeviceDrive>([&](const DeviceDrive& drive) { sites = drive.sites.size(); });
  return sites;
}

// Runs frames until `done` or `limit` frames; false when a frame failed.
bool run_until(App& app, int limit, const std::function<bool()>& done) {
  for (int i = 0; i < limit && !done(); ++i) {
    auto more = app.frame();
    if (!more) return false;
  }
  return done();
}

// Frames until `done` or `seconds` of real time: hardware on a pty needs time, not frames (the
// offscreen frames are not paced), and a loaded machine holds pty bytes back for seconds
// (docs/devices.md "Faults").
bool run_for(App& app, double seconds, const std::function<bool()>& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done() && std::chrono::steady_clock::now() < end) {
    auto more = app.frame();
    if (!more) return false;
  }
  return done();
}

TEST(DeviceSwap, SimulatedThenReplayedThenHardwareWhileRunning) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  DEIXIS_REQUIRE_PLUGIN("replay");
  DEIXIS_REQUIRE_PLUGIN("threespace");
  auto host = test_host();
  const std::string dir = std::filesystem::temp_directory_path() / ("deixis_swap_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string recording = record_sim(*host, dir + "/sim.dxrec", 240);

  AppOptions options = offscreen_options(100000);  // frames are driven below
  options.virtual_time = false;                     // the hardware lives on the real clock
  options.devices = {{"sim_device", "rate=120"}};
  auto created = App::create(options, *host);
  ASSERT_TRUE(created) << created.error().message;
  App& app = **created;
  const int id = 1;

  // 1. The synthetic vest.
  ASSERT_TRUE(run_until(app, 200, [&] { return driving_device(app).rfind("sim_device#", 0) == 0; }));
  EXPECT_EQ(driven_sites(app), 5u);

  // 2. Its recording, replayed (looping, at the recorded pace).
  ASSERT_EQ(app.devices().replace(id, DeviceSpec{"replay", "file=" + recording + " loop=1"}, 0), id);
  ASSERT_TRUE(run_until(app, 400, [&] { return driving_device(app).rfind("replay#", 0) == 0; }))
      << app.report(false).dump(2);
  EXPECT_EQ(driven_sites(app), 5u);

  // 3. Real hardware: five 3-Space units on one wireless bus, on a pseudo-terminal.
  dx::test::ThreeSpaceEmulator::Options bus;
  bus.link = dir + "/ttyYost";
  bus.ids = {0, 1, 2, 3, 4};
  dx::test::ThreeSpaceEmulator emulator(bus);
  ASSERT_EQ(app.devices().replace(id, DeviceSpec{"threespace", "port=" + bus.link + " ids=0,1,2,3,4 sites=" + std::string(kSites)}, 0), id);
  ASSERT_TRUE(run_for(app, 20.0, [&] {
    const auto s = app.devices().snapshot(0).front();
    return s.status == SlotStatus::Streaming && driving_device(app).rfind("threespace#", 0) == 0;
  })) << app.report(false).dump(2);
  EXPECT_EQ(driven_sites(app), 5u);
  const auto report = app.report(false);
  EXPECT_EQ(report["devices"].size(), 1u);
  EXPECT_EQ(report["devices"][0]["name"], "threespace");
  EXPECT_GT(report["devices"][0]["samples"].get<int>(), 0);
  EXPECT_EQ(report["vest"]["sites"][0]["frame"], "threespace");  // the channel's own frame preset
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dx::runtime

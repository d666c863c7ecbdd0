// A kit driver through the real plugin host and DeviceManager: negotiation, config keys over
// the ABI, exceptions kept inside, and the driver's "stats" counters summed over reopens.
#include <gtest/gtest.h>

#include "support/isolated_host.hpp"
#include "deixis/device/device_manager.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace {

constexpr uint64_t kMs = 1000000ull;

using dx::test::isolated_host_options;

// A virtual clock stepped by step(): a reopen must happen within the poll that makes it, not
// whenever a worker thread finishes, so background_reopen is off.
dx::WatchdogOptions reopen_in_poll() {
  dx::WatchdogOptions options;
  options.background_reopen = false;
  return options;
}

struct KitRig {
  dx::PluginHost host{isolated_host_options()};
  dx::DeviceManager devices{host, reopen_in_poll(), [](dx_log_level, const std::string&) {}};
  uint64_t now = 0;
  KitRig() {
    const dx::PluginRecord& record = host.load(DEIXIS_KIT_FIXTURE);
    EXPECT_EQ(record.status, dx::PluginStatus::Ok) << record.reason;
  }
  int open(const std::string& config) {
    return devices.open(*dx::DeviceSpec::parse("fixture_kit_device " + config), now);
  }
  void step(int polls) {
    std::vector<dx::DeviceSample> samples;
    for (int i = 0; i < polls; ++i) {
      now += 10 * kMs;
      devices.poll(now, samples);
    }
  }
  dx::DeviceSnapshot snap(int id) {
    for (const auto& s : devices.snapshot(now)) {
      if (s.id == id) return s;
    }
    return {};
  }
};

TEST(KitDeviceApi, ConfigKeysReachTheHost) {
  KitRig rig;
  const std::vector<dx::PluginRecord> plugins = rig.host.plugins();  // a copy: keep it alive
  const dx::PluginRecord* record = nullptr;
  for (const auto& r : plugins) {
    if (r.name == "fixture_kit_device") record = &r;
  }
  ASSERT_NE(record, nullptr);
  ASSERT_EQ(record->config_keys.size(), 3u);
  EXPECT_EQ(record->config_keys[1].name, "lose_after");
  EXPECT_EQ(record->config_keys[1].default_value, "0");
}

TEST(KitDeviceApi, BadConfigFailsNamingTheKey) {
  KitRig rig;
  const int id = rig.open("errors_per_read=lots");
  const dx::DeviceSnapshot s = rig.snap(id);
  EXPECT_EQ(s.status, dx::SlotStatus::Failed);
  EXPECT_NE(s.reason.find("errors_per_read=lots: expected an integer"), std::string::npos) << s.reason;
}

TEST(KitDeviceApi, ExceptionsStayInsideThePlugin) {
  KitRig rig;
  const int thrower = rig.open("throw_in_open=1");
  EXPECT_NE(rig.snap(thrower).reason.find("open threw on purpose"), std::string::npos) << rig.snap(thrower).reason;
  const int id = rig.open("");
  rig.step(3);
  const dx::CommandReply reply = rig.devices.command(id, "throw");
  EXPECT_EQ(reply.result, DX_ERROR);
  EXPECT_NE(reply.reply.find("thrown inside the driver"), std::string::npos) << reply.reply;
  EXPECT_EQ(rig.devices.command(id, "echo", "hello").reply, "hello");
  EXPECT_EQ(rig.devices.command(id, "dance").result, DX_NOT_SUPPORTED);
  EXPECT_EQ(rig.snap(id).status, dx::SlotStatus::Streaming);
}

TEST(KitDeviceApi, DriverErrorsAreSummedOverReopens) {
  KitRig rig;
  const int id = rig.open("errors_per_read=2 lose_after=10");
  rig.step(10);  // 10 reads: 20 errors, then the device is lost
  rig.step(200);  // reopened after the back-off, streaming again
  rig.devices.refresh_driver_stats(rig.now);
  const dx::DeviceSnapshot s = rig.snap(id);
  EXPECT_GE(s.reopens, 1u);
  EXPECT_GT(s.driver_errors, 20u);
  EXPECT_EQ(s.driver_errors % 2, 0u);  // exactly two per read, none lost at the reopen
  EXPECT_EQ(s.driver_dropped, 0u);
}

}  // namespace

// The wiimote plugin through the real host, on a machine without a Wii remote: its config
// keys, a refused config, the "not found" path of the hidapi transport.
#include <deixis/kit/hid_port.hpp>

#include <gtest/gtest.h>

#include "codec.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "support/plugins.hpp"

namespace {

const std::string kPlugin = std::string(DEIXIS_PLUGIN_DIR) + "/wiimote.so";
constexpr const char* kNotFound = "no HID device with VID:PID 057e:0306 or 057e:0330 found";

bool remote_attached() { return !dx::kit::find_hid_devices(dx::wiimote::kVendorId, dx::wiimote::kProductIds).empty(); }

#define SKIP_IF_A_REMOTE_IS_ATTACHED()                                                              \
  if (remote_attached()) GTEST_SKIP() << "a Wii remote is attached: the 'not found' path cannot be tested"

struct Host {
  dx::PluginHost host{options()};
  Host() {
    const dx::PluginRecord& record = host.load(kPlugin);
    EXPECT_EQ(record.status, dx::PluginStatus::Ok) << record.reason;
    EXPECT_EQ(record.kind, "device");
    EXPECT_EQ(record.abi, 2u);
  }
  static dx::PluginHostOptions options() {
    dx::PluginHostOptions o;
    o.use_default_dir = false;
    o.use_environment = false;
    return o;
  }
};

TEST(WiimotePlugin, DescribesItsConfigKeys) {
  DEIXIS_REQUIRE_PLUGIN("wiimote");
  Host h;
  const std::vector<dx::PluginRecord> plugins = h.host.plugins();
  const dx::PluginRecord* record = nullptr;
  for (const dx::PluginRecord& r : plugins) {
    if (r.name == "wiimote") record = &r;
  }
  ASSERT_NE(record, nullptr);
  ASSERT_EQ(record->config_keys.size(), 2u);
  EXPECT_EQ(record->config_keys[0].name, "path");
  EXPECT_EQ(record->config_keys[0].type, "path");
  EXPECT_EQ(record->config_keys[0].default_value, "");
  EXPECT_FALSE(record->config_keys[0].description.empty());
  EXPECT_EQ(record->config_keys[1].name, "realtime");  // the kit's, docs/devices.md "Reader threads"
  EXPECT_EQ(record->config_keys[1].type, "auto|on|off");
  EXPECT_EQ(record->config_keys[1].default_value, "auto");
}

TEST(WiimotePlugin, UnknownConfigKeyIsRefusedNamingIt) {
  DEIXIS_REQUIRE_PLUGIN("wiimote");
  Host h;
  bool config_error = false;
  auto device = h.host.open_device("wiimote", "addr=00:1F:32:AA:BB:CC", &config_error);
  ASSERT_FALSE(device);
  EXPECT_TRUE(config_error) << "DX_INVALID_ARGUMENT: the host does not retry";
  EXPECT_NE(device.error().message.find("addr"), std::string::npos) << device.error().message;
  EXPECT_EQ(h.host.device_present("wiimote", "addr=1"), -1);
}

TEST(WiimotePlugin, NoRemoteIsARetryableNotFound) {
  DEIXIS_REQUIRE_PLUGIN("wiimote");
  SKIP_IF_A_REMOTE_IS_ATTACHED();
  Host h;
  bool config_error = true;
  auto device = h.host.open_device("wiimote", "", &config_error);
  ASSERT_FALSE(device);
  EXPECT_FALSE(config_error) << "hardware absent: the host retries";
  EXPECT_NE(device.error().message.find(kNotFound), std::string::npos) << device.error().message;
  EXPECT_EQ(h.host.device_present("wiimote", ""), 0);
}

TEST(WiimotePlugin, MissingPathIsNamed) {
  DEIXIS_REQUIRE_PLUGIN("wiimote");
  Host h;
  auto device = h.host.open_device("wiimote", "path=/dev/hidraw-deixis-none");
  ASSERT_FALSE(device);
  EXPECT_NE(device.error().message.find("cannot open HID device /dev/hidraw-deixis-none"), std::string::npos)
      << device.error().message;
  EXPECT_EQ(h.host.device_present("wiimote", "path=/dev/hidraw-deixis-none"), 0);
}

}  // namespace

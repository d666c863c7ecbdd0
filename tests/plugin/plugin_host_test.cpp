// PluginHost against the fixture plugins: each broken case, the operation registry, devices,
// unload and reload.
#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deixis/plugin/plugin_host.hpp"
#include "fixtures/fixture.hpp"

namespace {

const std::string kFixtures = DEIXIS_PLUGIN_FIXTURE_DIR;
std::string fixture(const std::string& name) { return kFixtures + "/fixture_" + name + ".so"; }

// A host that searches nothing by default and collects its error lines.
struct TestHost {
  std::vector<std::string> lines;
  dx::PluginHost host;
  explicit TestHost(std::vector<std::string> extra = {}) : host(make_options(std::move(extra))) {}
  dx::PluginHostOptions make_options(std::vector<std::string> extra) {
    dx::PluginHostOptions options;
    options.extra_paths = std::move(extra);
    options.use_environment = false;
    options.use_default_dir = false;
    options.on_error = [this](const std::string& line) { lines.push_back(line); };
    return options;
  }
};

bool library_is_loaded(const std::string& path) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (handle == nullptr) return false;
  dlclose(handle);
  return true;
}

// The one error line a failed load reported must name the file and contain the reason.
void expect_failure(const std::string& name, const std::string& reason_part) {
  TestHost test;
  const dx::PluginRecord& record = test.host.load(fixture(name));
  EXPECT_EQ(record.status, dx::PluginStatus::Failed) << name;
  EXPECT_NE(record.reason.find(reason_part), std::string::npos) << name << ": " << record.reason;
  ASSERT_EQ(test.lines.size(), 1u) << name;
  EXPECT_EQ(test.lines[0].find("plugin " + std::filesystem::canonical(fixture(name)).string() + ": "), 0u)
      << test.lines[0];
  EXPECT_NE(test.lines[0].find(reason_part), std::string::npos) << test.lines[0];
  EXPECT_EQ(test.lines[0].find('\n'), std::string::npos) << "one line only";
  EXPECT_FALSE(library_is_loaded(fixture(name))) << name << " left loaded after failing";
}

TEST(PluginHost, NoEntryPoint) { expect_failure("no_entry", "no entry point dx_plugin_negotiate"); }
TEST(PluginHost, AbiVersionMismatch) {
  expect_failure("abi_mismatch", "ABI version mismatch: host speaks 1..2, plugin asks for 3");
}
TEST(PluginHost, AbiVersionOutsideOffer) { expect_failure("abi_liar", "plugin chose 9"); }
TEST(PluginHost, InitFails) { expect_failure("init_fails", "init failed: calibration table missing"); }
TEST(PluginHost, DeviceApiStructTooSmall) { expect_failure("small_struct", "dx_device_api struct_size 8 is smaller"); }
TEST(PluginHost, UnresolvedSymbol) { expect_failure("unresolved", "undefined symbol: dx_fixture_symbol_nobody_defines"); }
TEST(PluginHost, NotALibrary) { expect_failure("not_elf", "cannot load"); }

TEST(PluginHost, HostFunctionsCheckStructSizesAndNames) {
  TestHost test;
  const dx::PluginRecord& record = test.host.load(fixture("host_checks"));
  EXPECT_EQ(record.status, dx::PluginStatus::Ok) << record.reason;
  EXPECT_EQ(test.host.find_operation("fixture.small"), nullptr);
  EXPECT_EQ(test.host.operation_names(), (std::vector<std::string>{"fixture.probe"}));
}

TEST(PluginHost, FailedInitDropsOperationsItRegistered) {
  TestHost test;
  test.host.load(fixture("init_fails"));
  EXPECT_EQ(test.host.find_operation("fixture.half_registered"), nullptr);
}

TEST(PluginHost, DuplicateOperationFailsSecondPluginAndKeepsFirst) {
  TestHost test;
  EXPECT_EQ(test.host.load(fixture("dup_a")).status, dx::PluginStatus::Ok);
  const dx::PluginRecord& second = test.host.load(fixture("dup_b"));
  EXPECT_EQ(second.status, dx::PluginStatus::Failed);
  EXPECT_NE(second.reason.find("operation 'fixture.shared' is already registered by plugin 'fixture_dup_a'"),
            std::string::npos)
      << second.reason;
  ASSERT_EQ(test.lines.size(), 1u);
  EXPECT_NE(test.lines[0].find("fixture_dup_b.so"), std::string::npos);
  // The failed plugin's other operation is gone with it; the first plugin's stay.
  EXPECT_EQ(test.host.find_operation("fixture.only_b"), nullptr);
  EXPECT_NE(test.host.find_operation("fixture.only_a"), nullptr);
  EXPECT_NE(test.host.find_operation("fixture.shared"), nullptr);
  EXPECT_FALSE(library_is_loaded(fixture("dup_b")));
}

TEST(PluginHost, LoadAllGoesOnPastBrokenPlugins) {
  TestHost test({kFixtures});
  ASSERT_TRUE(test.host.load_all());
  const auto plugins = test.host.plugins();
  size_t ok = 0, failed = 0;
  for (const auto& record : plugins) (record.status == dx::PluginStatus::Ok ? ok : failed)++;
  EXPECT_EQ(ok, 7u);      // good_animation, good_device, host_checks, dup_a, v1_device, throws_in_open, garbage_read
  EXPECT_EQ(failed, 8u);  // abi_liar, abi_mismatch, dup_b, init_fails, no_entry, not_elf, small_struct, unresolved
  EXPECT_EQ(test.lines.size(), failed);
  EXPECT_NE(test.host.find_operation("fixture.scale"), nullptr);
  const dx::PluginRecord* good = test.host.find_plugin("fixture_good_animation");
  ASSERT_NE(good, nullptr);
  EXPECT_EQ(good->kind, "animation");
  EXPECT_EQ(good->version, "0.3.1");
  EXPECT_EQ(good->abi, 2u);
  EXPECT_EQ(good->operations, (std::vector<std::string>{"fixture.scale", "fixture.scale_twice"}));
}

TEST(PluginHost, LoadAllFailsForMissingExplicitFolderButLoadsTheRest) {
  TestHost test({"/nonexistent/plugins", fixture("good_animation")});
  const dx::Status status = test.host.load_all();
  EXPECT_FALSE(status);
  EXPECT_NE(status.message().find("/nonexistent/plugins"), std::string::npos) << status.message();
  EXPECT_NE(test.host.find_operation("fixture.scale"), nullptr);
}

TEST(PluginHost, SearchPathOrderAndEnvironment) {
  setenv("DEIXIS_PLUGIN_PATH", "/env/one::/env/two", 1);
  dx::PluginHostOptions options = dx::PluginHostOptions::from("/opt/deixis/bin", {"/cli/extra"});
  dx::PluginHost host(options);
  EXPECT_EQ(host.search_paths(),
            (std::vector<std::string>{"/cli/extra", "/env/one", "/env/two", "/opt/deixis/bin/plugins"}));
  unsetenv("DEIXIS_PLUGIN_PATH");
  EXPECT_EQ(host.search_paths(), (std::vector<std::string>{"/cli/extra", "/opt/deixis/bin/plugins"}));
}

TEST(PluginHost, SameFileTwiceLoadsOnce) {
  TestHost test({kFixtures, kFixtures});
  ASSERT_TRUE(test.host.load_all());
  size_t count = 0;
  for (const auto& record : test.host.plugins()) count += record.name == "fixture_good_animation";
  EXPECT_EQ(count, 1u);
}

TEST(PluginHost, InvokeOperationAndPropagateItsError) {
  TestHost test;
  ASSERT_EQ(test.host.load(fixture("good_animation")).status, dx::PluginStatus::Ok);
  const dx_operation_desc* op = test.host.find_operation("fixture.scale");
  ASSERT_NE(op, nullptr);
  EXPECT_STREQ(op->name, "fixture.scale");
  EXPECT_EQ(op->version, 1u);

  fixture::ScaleArgs args{sizeof(fixture::ScaleArgs), 3.0f, 2.5f};
  fixture::ScaleResults results{sizeof(fixture::ScaleResults), 0.0f};
  ASSERT_TRUE(test.host.invoke("fixture.scale", &args, &results));
  EXPECT_FLOAT_EQ(results.value, 7.5f);

  // scale_twice finds fixture.scale through the host function dx_find_operation.
  ASSERT_TRUE(test.host.invoke("fixture.scale_twice", &args, &results));
  EXPECT_FLOAT_EQ(results.value, 3.0f * 2.5f * 2.5f);

  args.factor = -1.0f;
  const dx::Status failed = test.host.invoke("fixture.scale", &args, &results);
  EXPECT_FALSE(failed);
  EXPECT_EQ(failed.message(), "operation 'fixture.scale': factor must be >= 0");

  const dx::Status missing = test.host.invoke("ik.nothing", &args, &results);
  EXPECT_FALSE(missing);
  EXPECT_NE(missing.message().find("ik.nothing"), std::string::npos);
}

std::string read_trace(const std::string& path) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

TEST(PluginHost, UnloadCallsShutdownAndUnmapsLibrary) {
  const std::string trace = std::string(DEIXIS_TEST_BINARY_DIR) + "/plugin_trace_unload.txt";
  std::filesystem::remove(trace);
  setenv("DX_FIXTURE_TRACE", trace.c_str(), 1);
  {
    TestHost test;
    ASSERT_EQ(test.host.load(fixture("good_animation")).status, dx::PluginStatus::Ok);
    EXPECT_TRUE(library_is_loaded(fixture("good_animation")));
    ASSERT_TRUE(test.host.unload("fixture_good_animation"));
    EXPECT_EQ(test.host.find_operation("fixture.scale"), nullptr);
    EXPECT_EQ(test.host.find_plugin("fixture_good_animation"), nullptr);
    EXPECT_FALSE(library_is_loaded(fixture("good_animation"))) << "dlclose did not unmap the plugin";
    EXPECT_FALSE(test.host.unload("fixture_good_animation")) << "second unload must fail";
  }
  unsetenv("DX_FIXTURE_TRACE");
  EXPECT_EQ(read_trace(trace), "good_animation init\ngood_animation shutdown\n");
}

TEST(PluginHost, ReloadRestoresOperations) {
  const std::string trace = std::string(DEIXIS_TEST_BINARY_DIR) + "/plugin_trace_reload.txt";
  std::filesystem::remove(trace);
  setenv("DX_FIXTURE_TRACE", trace.c_str(), 1);
  {
    TestHost test;
    ASSERT_EQ(test.host.load(fixture("good_animation")).status, dx::PluginStatus::Ok);
    ASSERT_TRUE(test.host.reload("fixture_good_animation"));
    ASSERT_TRUE(test.host.reload("fixture_good_animation"));
    fixture::ScaleArgs args{sizeof(fixture::ScaleArgs), 2.0f, 4.0f};
    fixture::ScaleResults results{sizeof(fixture::ScaleResults), 0.0f};
    ASSERT_TRUE(test.host.invoke("fixture.scale", &args, &results));
    EXPECT_FLOAT_EQ(results.value, 8.0f);
    EXPECT_EQ(test.host.plugins().size(), 1u);
  }
  unsetenv("DX_FIXTURE_TRACE");
  EXPECT_EQ(read_trace(trace),
            "good_animation init\ngood_animation shutdown\ngood_animation init\ngood_animation shutdown\n"
            "good_animation init\ngood_animation shutdown\n");
  EXPECT_FALSE(library_is_loaded(fixture("good_animation")));
}

TEST(PluginHost, DuplicatePluginNameIsRefused) {
  // Loading the same plugin through a copy of its file: same name, different path.
  const std::string copy = std::string(DEIXIS_TEST_BINARY_DIR) + "/fixture_good_animation_copy.so";
  std::filesystem::copy_file(fixture("good_animation"), copy, std::filesystem::copy_options::overwrite_existing);
  TestHost test;
  ASSERT_EQ(test.host.load(fixture("good_animation")).status, dx::PluginStatus::Ok);
  const dx::PluginRecord& second = test.host.load(copy);
  EXPECT_EQ(second.status, dx::PluginStatus::Failed);
  EXPECT_NE(second.reason.find("plugin name 'fixture_good_animation' is already loaded"), std::string::npos)
      << second.reason;
  EXPECT_NE(test.host.find_operation("fixture.scale"), nullptr);
}

TEST(PluginHost, DeviceOpenReadAndClose) {
  TestHost test;
  ASSERT_EQ(test.host.load(fixture("good_device")).status, dx::PluginStatus::Ok);
  auto device = test.host.open_device("fixture_good_device", "");
  ASSERT_TRUE(device) << device.error().message;
  EXPECT_EQ(device->status(), DX_DEVICE_STREAMING);
  ASSERT_EQ(device->channel_count(), 1u);
  auto info = device->channel_info(0);
  ASSERT_TRUE(info);
  EXPECT_STREQ(info->name, "wand");
  EXPECT_STREQ(info->frame, "enu");
  EXPECT_FALSE(device->channel_info(1));
  std::vector<dx_sample> samples(4);
  auto count = device->read(samples);
  ASSERT_TRUE(count);
  ASSERT_EQ(*count, 1u);
  EXPECT_EQ(samples[0].type, DX_CHANNEL_ORIENTATION);
  EXPECT_FLOAT_EQ(samples[0].data.orientation[3], 1.0f);
  device->close();
  EXPECT_FALSE(device->is_open());
  EXPECT_EQ(device->status(), DX_DEVICE_CLOSED);
  EXPECT_FALSE(device->read(samples));
}

TEST(PluginHost, DeviceOpenErrorNamesPluginConfigAndReason) {
  TestHost test;
  test.host.load(fixture("good_device"));
  auto refused = test.host.open_device("fixture_good_device", "refuse");
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().message,
            "device plugin 'fixture_good_device' (config \"refuse\"): no such port /dev/fixture0");
  EXPECT_FALSE(test.host.open_device("no_such_plugin", ""));
  test.host.load(fixture("good_animation"));
  auto wrong_kind = test.host.open_device("fixture_good_animation", "");
  ASSERT_FALSE(wrong_kind);
  EXPECT_NE(wrong_kind.error().message.find("not a device plugin"), std::string::npos);
}

TEST(PluginHost, OpenDeviceKeepsLibraryUntilClosed) {
  TestHost test;
  test.host.load(fixture("good_device"));
  auto device = test.host.open_device("fixture_good_device", "");
  ASSERT_TRUE(device);
  ASSERT_TRUE(test.host.unload("fixture_good_device"));
  EXPECT_TRUE(library_is_loaded(fixture("good_device"))) << "unloaded under an open device";
  std::vector<dx_sample> samples(2);
  EXPECT_TRUE(device->read(samples));  // still callable: the code is still mapped
  device->close();
  EXPECT_FALSE(library_is_loaded(fixture("good_device")));
}

TEST(PluginHost, AbiOneDevicePluginLoadsAndItsSamplesAreConverted) {
  TestHost test;
  const dx::PluginRecord& record = test.host.load(fixture("v1_device"));
  ASSERT_EQ(record.status, dx::PluginStatus::Ok) << record.reason;
  EXPECT_EQ(record.abi, 1u);
  auto device = test.host.open_device("fixture_v1_device", "");
  ASSERT_TRUE(device) << device.error().message;
  ASSERT_EQ(device->channels().size(), 2u);
  EXPECT_EQ(device->channels()[1].analog_count, 3u);
  std::vector<dx_sample> samples(8);
  for (uint64_t frame = 0; frame < 3; ++frame) {
    const dx::ReadReport report = device->read_batch(samples);
    ASSERT_EQ(report.outcome, dx::ReadReport::Ok) << report.reason;
    ASSERT_EQ(report.count, 2u);
    for (uint32_t i = 0; i < 2; ++i) {
      EXPECT_EQ(samples[i].channel, i);
      EXPECT_EQ(samples[i].timestamp_ns, frame * 20000000ull);
      EXPECT_EQ(samples[i].sequence, frame);
      EXPECT_EQ(samples[i].quality, DX_QUALITY_UNKNOWN);
    }
    EXPECT_FLOAT_EQ(samples[1].data.analog.values[2], 0.5f) << "the v1 160-byte stride was honoured";
  }
  const dx::CommandReply reply = device->command("tare");
  EXPECT_EQ(reply.result, DX_NOT_SUPPORTED);
}

TEST(PluginHost, OpenThatThrowsIsReportedNotFatal) {
  TestHost test;
  ASSERT_EQ(test.host.load(fixture("throws_in_open")).status, dx::PluginStatus::Ok);
  auto device = test.host.open_device("fixture_throws_in_open", "port=1");
  ASSERT_FALSE(device);
  EXPECT_EQ(device.error().message, "device plugin 'fixture_throws_in_open' (config \"port=1\"): open threw an exception");
  EXPECT_EQ(test.host.open_device_count("fixture_throws_in_open"), 0);
}

TEST(PluginHost, GarbageReadsAreRejectedWithTheReason) {
  TestHost test;
  ASSERT_EQ(test.host.load(fixture("garbage_read")).status, dx::PluginStatus::Ok);
  struct Case {
    const char* config;
    const char* reason;
  };
  for (const Case& c : {Case{"mode=overflow", "read returned 108 samples into a buffer of 8"},
                        Case{"mode=channel", "sample 0: channel 42 out of range (the device has 1 channel)"},
                        Case{"mode=type", "sample 0: type 2 on channel 0 'wand' of type orientation"},
                        Case{"mode=analog", "sample 0: type 2 on channel 0 'wand' of type orientation"}}) {
    auto device = test.host.open_device("fixture_garbage_read", c.config);
    ASSERT_TRUE(device) << c.config;
    std::vector<dx_sample> samples(8);
    const dx::ReadReport report = device->read_batch(samples);
    EXPECT_EQ(report.outcome, dx::ReadReport::Rejected) << c.config;
    EXPECT_EQ(report.count, 0u);
    EXPECT_EQ(report.reason, c.reason) << c.config;
    auto as_result = device->read(samples);
    ASSERT_FALSE(as_result);
    EXPECT_NE(as_result.error().message.find("device 'fixture_garbage_read'"), std::string::npos);
  }
  auto good = test.host.open_device("fixture_garbage_read", "mode=good");
  std::vector<dx_sample> samples(8);
  EXPECT_EQ(good->read_batch(samples).count, 1u);
}

TEST(PluginHost, ReloadIsRefusedWhileADeviceIsOpen) {
  TestHost test;
  test.host.load(fixture("good_device"));
  {
    auto device = test.host.open_device("fixture_good_device", "");
    ASSERT_TRUE(device);
    EXPECT_EQ(test.host.open_device_count("fixture_good_device"), 1);
    const dx::Status refused = test.host.reload("fixture_good_device");
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.message(), "plugin 'fixture_good_device': cannot reload while 1 device of it is open (close it first)");
  }
  EXPECT_EQ(test.host.open_device_count("fixture_good_device"), 0);
  EXPECT_TRUE(test.host.reload("fixture_good_device"));
}

}  // namespace

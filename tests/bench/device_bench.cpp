// Input cost per 60 Hz frame: DeviceManager::poll over sim_device at 1 kHz (virtual clock, 16
// frames per read, so ~16 device frames per app frame) with 5 orientation channels, a 15-value
// glove and buttons; the IMU variant adds raw accelerometer, gyroscope and magnetometer.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "deixis/device/device_manager.hpp"

namespace {

constexpr uint64_t kFrameNs = 16666667;  // one 60 Hz app frame

void poll_rig(benchmark::State& state, const std::string& spec_text, int device_count) {
  dx::PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  dx::PluginHost host(options);
  if (host.load(std::string(DEIXIS_PLUGIN_DIR) + "/sim_device.so").status != dx::PluginStatus::Ok) {
    state.SkipWithError("sim_device.so did not load");
    return;
  }
  dx::DeviceManager devices(host, dx::WatchdogOptions{}, [](dx_log_level, const std::string&) {});
  uint64_t now = 0;
  for (int i = 0; i < device_count; ++i) devices.open(*dx::DeviceSpec::parse(spec_text), now);
  std::vector<dx::DeviceSample> samples;
  samples.reserve(4096);
  for (int i = 0; i < 4; ++i) devices.poll(now += kFrameNs, samples);  // past the handshake
  size_t delivered = 0;
  for (auto _ : state) {
    samples.clear();
    devices.poll(now += kFrameNs, samples);
    delivered += samples.size();
    benchmark::DoNotOptimize(samples.data());
  }
  state.counters["samples_per_frame"] = static_cast<double>(delivered) / static_cast<double>(state.iterations());
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(delivered), benchmark::Counter::kIsRate);
}

void BM_DevicePoll_Rig1kHz(benchmark::State& state) { poll_rig(state, "sim_device rate=1000 clock=virtual frames=16", 1); }
void BM_DevicePoll_Rig1kHzImu(benchmark::State& state) {
  poll_rig(state, "sim_device rate=1000 clock=virtual frames=16 imu=1", 1);
}
void BM_DevicePoll_FourRigs1kHz(benchmark::State& state) {
  poll_rig(state, "sim_device rate=1000 clock=virtual frames=16", 4);
}

BENCHMARK(BM_DevicePoll_Rig1kHz)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DevicePoll_Rig1kHzImu)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DevicePoll_FourRigs1kHz)->Unit(benchmark::kMicrosecond);

}  // namespace

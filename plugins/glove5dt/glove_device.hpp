// The plugin glue: a dx::kit::Device over a FrameSource. A reader thread polls the source,
// calibrates each frame and pushes samples into a SampleQueue; read() drains it. Channels:
//   0  "<hand>_glove"       analog, one flexion value in [0, 1] per sensor (layout.hpp order)
//   1  "<hand>_glove_tilt"  analog, pitch and roll in degrees (Data Glove 5 with a tilt sensor)
// Commands: roles, sensors, info, calibration, calibrate_open, calibrate_fist,
// auto_calibrate on|off, save_calibration [PATH], load_calibration [PATH], reset_calibration.
#ifndef DEIXIS_GLOVE5DT_GLOVE_DEVICE_HPP
#define DEIXIS_GLOVE5DT_GLOVE_DEVICE_HPP

#include <deixis/kit/device.hpp>
#include <deixis/kit/reader_thread.hpp>
#include <deixis/kit/sample_queue.hpp>

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "calibration.hpp"
#include "sources.hpp"

namespace dx::glove5dt {

struct CalibrationOptions {
  Calibration calibration;
  bool automatic = false;
  std::string path;  // the config's calibration=, the default of save/load_calibration
};

class GloveDevice final : public kit::Device {
 public:
  GloveDevice(std::unique_ptr<FrameSource> source, GloveIdentity identity, CalibrationOptions calibration,
              kit::Realtime realtime = kit::Realtime::kAuto);
  ~GloveDevice() override;

  dx_device_status status(std::string& reason) const override;
  std::vector<dx_channel_info> channels() const override;
  dx_result read(std::span<dx_sample> out, uint32_t& count, uint32_t timeout_ms) override;
  dx_result command(const std::string& name, const std::string& args, std::string& reply) override;

 private:
  void run(std::stop_token stop);
  void publish(const RawFrame& frame, uint64_t now_ns);
  dx_result calibrate_end(bool fist, std::string& reply);
  dx_result set_automatic(const std::string& args, std::string& reply);
  dx_result save_or_load(bool save, const std::string& args, std::string& reply);
  std::string calibration_text() const;  // mutex_ held
  float min_span() const;                // mutex_ held

  const std::unique_ptr<FrameSource> source_;
  const GloveIdentity identity_;
  kit::DeviceState state_;
  kit::SampleQueue queue_;
  std::atomic<bool> lost_{false};
  const kit::Realtime realtime_;
  uint64_t sequence_ = 0;  // reader thread only

  mutable std::mutex mutex_;  // guards what commands change: calibration and the latest frame
  CalibrationOptions calibration_;
  std::optional<RawFrame> latest_;

  std::jthread reader_;  // last: stopped and joined before the members above go
};

}  // namespace dx::glove5dt

#endif  // DEIXIS_GLOVE5DT_GLOVE_DEVICE_HPP

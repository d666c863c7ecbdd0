// The Wii remote as a dx::kit::Device: a reader thread runs the Protocol over a Transport
// (hidapi in the plugin, a scripted fake in tests), pushes samples into a SampleQueue and
// answers with the reports the protocol asks for; the host's thread drains the queue and sends
// commands ("leds", "rumble", "battery", "buttons", "calibration").
#ifndef DEIXIS_WIIMOTE_DEVICE_HPP
#define DEIXIS_WIIMOTE_DEVICE_HPP

#include <deixis/kit/device.hpp>
#include <deixis/kit/reader_thread.hpp>
#include <deixis/kit/sample_queue.hpp>

#include <atomic>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "protocol.hpp"

namespace dx::wiimote {

// Whole HID reports in and out (report id first), as dx::kit::HidPort moves them.
class Transport {
 public:
  virtual ~Transport() = default;
  enum class ReadResult { Data, Timeout, Lost };
  virtual ReadResult read(std::span<uint8_t> out, int timeout_ms, size_t& count, std::string& error) = 0;
  virtual bool write(std::span<const uint8_t> report, std::string& error) = 0;
};

class WiimoteDevice final : public dx::kit::Device {
 public:
  // `name` says which remote in messages (the HID path). The reader thread starts here.
  WiimoteDevice(std::unique_ptr<Transport> transport, std::string name, dx::kit::Host host = {},
                dx::kit::Realtime realtime = dx::kit::Realtime::kAuto);
  ~WiimoteDevice() override;

  dx_device_status status(std::string& reason) const override;
  std::vector<dx_channel_info> channels() const override;
  dx_result read(std::span<dx_sample> out, uint32_t& count, uint32_t timeout_ms) override;
  dx_result command(const std::string& name, const std::string& args, std::string& reply) override;

 private:
  void run(std::stop_token stop);
  void handle_report(std::span<const uint8_t> report);
  void stop_rumble_when_due();
  bool send_locked(const std::vector<uint8_t>& report, std::string& error);
  bool send_all_locked(const Outputs& reports);
  void lose(const std::string& reason);
  dx_result command_leds(const std::string& args, std::string& reply);
  dx_result command_rumble(const std::string& args, std::string& reply);
  dx_result send_command(const std::vector<uint8_t>& report, const std::string& done, std::string& reply);

  std::unique_ptr<Transport> transport_;
  std::string name_;
  dx::kit::Host host_;
  const dx::kit::Realtime realtime_;
  mutable std::mutex mutex_;  // the protocol, the rumble deadline and writes
  Protocol protocol_;
  uint64_t rumble_until_ns_ = 0;  // 0: no timed pulse
  std::string last_error_;
  dx::kit::SampleQueue queue_;
  dx::kit::DeviceState lost_state_;
  std::atomic<bool> lost_{false};
  std::jthread reader_;  // last: stopped and joined before the rest is destroyed
};

}  // namespace dx::wiimote

#endif  // DEIXIS_WIIMOTE_DEVICE_HPP

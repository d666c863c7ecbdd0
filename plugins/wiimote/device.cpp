#include "device.hpp"

#include <deixis/kit/config.hpp>

#include <sstream>

namespace dx::wiimote {
namespace {

constexpr int kReadTimeoutMs = 50;  // how soon the reader sees a stop request or a rumble deadline
constexpr double kMaxRumbleSeconds = 10.0;

std::vector<std::string> words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::string describe_calibration(const Calibration& c) {
  auto triple = [](const RawAccel& a) {
    return std::to_string(a.x) + "," + std::to_string(a.y) + "," + std::to_string(a.z);
  };
  return "zero=" + triple(c.zero) + " one_g=" + triple(c.one_g);
}

}  // namespace

WiimoteDevice::WiimoteDevice(std::unique_ptr<Transport> transport, std::string name, dx::kit::Host host,
                             dx::kit::Realtime realtime)
    : transport_(std::move(transport)), name_(std::move(name)), host_(host), realtime_(realtime), queue_(dropped) {
  reader_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

WiimoteDevice::~WiimoteDevice() {
  reader_.request_stop();
  if (reader_.joinable()) reader_.join();
}

void WiimoteDevice::run(std::stop_token stop) {
  std::string priority, refused;
  const bool prepared = dx::kit::prepare_reader_thread("wiimote", realtime_, priority, refused);
  set_reader_priority(priority);
  if (!prepared) return lose(refused);
  {
    std::lock_guard lock(mutex_);
    Outputs start;
    protocol_.start(start);
    if (!send_all_locked(start)) return;
  }
  std::vector<uint8_t> buffer(64);  // the longest Wii remote report is 22 bytes
  while (!stop.stop_requested()) {
    size_t count = 0;
    std::string error;
    const Transport::ReadResult r = transport_->read(buffer, kReadTimeoutMs, count, error);
    if (r == Transport::ReadResult::Lost) {
      lose(error.empty() ? "HID device " + name_ + " lost" : error);
      return;
    }
    if (r == Transport::ReadResult::Data) handle_report(std::span<const uint8_t>(buffer.data(), count));
    stop_rumble_when_due();
    if (lost_) return;
  }
}

void WiimoteDevice::handle_report(std::span<const uint8_t> report) {
  std::vector<dx_sample> samples;
  {
    std::lock_guard lock(mutex_);
    Outputs answers;
    std::string error;
    const Protocol::Handled h = protocol_.handle(report, dx::kit::monotonic_ns(), answers, samples, error);
    if (h != Protocol::Handled::Ok) {
      ++errors;
      last_error_ = error;
      host_.log(DX_LOG_WARN, "wiimote " + name_ + ": " + error);
    }
    if (!send_all_locked(answers)) return;
  }
  if (!samples.empty()) queue_.push(samples);
}

void WiimoteDevice::stop_rumble_when_due() {
  std::lock_guard lock(mutex_);
  if (rumble_until_ns_ == 0 || dx::kit::monotonic_ns() < rumble_until_ns_) return;
  rumble_until_ns_ = 0;
  std::string error;
  if (!send_locked(protocol_.set_rumble(false), error)) lose(error);
}

bool WiimoteDevice::send_locked(const std::vector<uint8_t>& report, std::string& error) {
  return transport_->write(report, error);
}

bool WiimoteDevice::send_all_locked(const Outputs& reports) {
  for (const auto& report : reports) {
    std::string error;
    if (!send_locked(report, error)) {
      lose(error);
      return false;
    }
  }
  return true;
}

void WiimoteDevice::lose(const std::string& reason) {
  lost_state_.set(DX_DEVICE_FAILED, reason);
  lost_ = true;
  queue_.wake();
}

dx_device_status WiimoteDevice::status(std::string& reason) const {
  if (lost_) return lost_state_.get(reason);
  std::lock_guard lock(mutex_);
  if (protocol_.valid_reports() == 0) {
    reason = "waiting for the first report from HID device " + name_;
    return DX_DEVICE_CONNECTING;
  }
  reason = protocol_.describe();
  if (!last_error_.empty()) reason += "; last error: " + last_error_;
  return DX_DEVICE_STREAMING;
}

std::vector<dx_channel_info> WiimoteDevice::channels() const {
  return {dx::kit::make_channel(DX_CHANNEL_BUTTON, "buttons", "", 0.0f),
          dx::kit::make_channel(DX_CHANNEL_ACCELEROMETER, "accelerometer", "wiimote", kReportRateHz, 0, "m/s^2")};
}

dx_result WiimoteDevice::read(std::span<dx_sample> out, uint32_t& count, uint32_t timeout_ms) {
  count = 0;
  if (lost_ && queue_.size() == 0) return DX_DEVICE_LOST;
  count = queue_.drain(out, timeout_ms);
  return (count == 0 && lost_) ? DX_DEVICE_LOST : DX_OK;
}

dx_result WiimoteDevice::command(const std::string& name, const std::string& args, std::string& reply) {
  if (name == "leds") return command_leds(args, reply);
  if (name == "rumble") return command_rumble(args, reply);
  if (name == "buttons") {
    reply = describe_buttons();
    return DX_OK;
  }
  std::lock_guard lock(mutex_);
  if (name == "battery") {
    reply = protocol_.describe_battery();
    std::string error;
    transport_->write(protocol_.request_status(), error);  // fresh for the next ask; a failure shows in read
    return DX_OK;
  }
  if (name == "calibration") {
    reply = std::string("calibrated=") + (protocol_.calibrated() ? "1" : "0") + " source=" +
            protocol_.calibration_source() + " " + describe_calibration(protocol_.calibration());
    return DX_OK;
  }
  reply = "command '" + name + "' not supported (wiimote knows leds, rumble, battery, buttons, calibration, stats)";
  return DX_NOT_SUPPORTED;
}

// "leds 1 0 0 1": LEDs 1..4 on or off.
dx_result WiimoteDevice::command_leds(const std::string& args, std::string& reply) {
  const std::vector<std::string> values = words(args);
  uint8_t leds = 0;
  bool ok = values.size() == 4;
  for (size_t i = 0; ok && i < 4; ++i) {
    ok = values[i] == "0" || values[i] == "1";
    if (values[i] == "1") leds = static_cast<uint8_t>(leds | (1u << i));
  }
  if (!ok) {
    reply = "leds: expected four 0/1 values for LEDs 1..4 (e.g. \"1 0 0 1\"), got \"" + args + "\"";
    return DX_INVALID_ARGUMENT;
  }
  std::lock_guard lock(mutex_);
  return send_command(protocol_.set_leds(leds), "leds " + args, reply);
}

// "rumble on", "rumble off", "rumble 0.3" (a pulse of 0.3 s; 0 is off).
dx_result WiimoteDevice::command_rumble(const std::string& args, std::string& reply) {
  const std::vector<std::string> values = words(args);
  double seconds = -1;
  const bool on = values.size() == 1 && values[0] == "on";
  const bool off = values.size() == 1 && values[0] == "off";
  if (!on && !off &&
      (values.size() != 1 || !dx::kit::parse_double(values[0], seconds) || !(seconds >= 0 && seconds <= kMaxRumbleSeconds))) {
    reply = "rumble: expected on, off or a pulse in seconds 0..10, got \"" + args + "\"";
    return DX_INVALID_ARGUMENT;
  }
  const bool motor = on || (!off && seconds > 0);
  std::lock_guard lock(mutex_);
  rumble_until_ns_ = (!on && motor) ? dx::kit::monotonic_ns() + static_cast<uint64_t>(seconds * 1e9) : 0;
  return send_command(protocol_.set_rumble(motor), motor ? "rumble on" : "rumble off", reply);
}

dx_result WiimoteDevice::send_command(const std::vector<uint8_t>& report, const std::string& done, std::string& reply) {
  std::string error;
  if (!send_locked(report, error)) {
    reply = error;
    return DX_ERROR;
  }
  reply = done;
  return DX_OK;
}

}  // namespace dx::wiimote

// The `wiimote` device plugin: the Wii remote through hidapi (docs/devices/wiimote.md).
// Glue only: config, the HidPort as a Transport, open and present; the protocol is in
// protocol.cpp, the reader thread and commands in device.cpp.
#include <deixis/kit/config.hpp>
#include <deixis/kit/device.hpp>
#include <deixis/kit/hid_port.hpp>
#include <deixis/kit/reader_thread.hpp>

#include <filesystem>
#include <memory>
#include <string>

#include "device.hpp"

namespace {

using dx::wiimote::Transport;

class HidTransport final : public Transport {
 public:
  explicit HidTransport(std::unique_ptr<dx::kit::HidPort> port) : port_(std::move(port)) {}
  ReadResult read(std::span<uint8_t> out, int timeout_ms, size_t& count, std::string& error) override {
    switch (port_->read(out, timeout_ms, count, error)) {
      case dx::kit::HidPort::ReadResult::Data: return ReadResult::Data;
      case dx::kit::HidPort::ReadResult::Timeout: return ReadResult::Timeout;
      case dx::kit::HidPort::ReadResult::Lost: break;
    }
    return ReadResult::Lost;
  }
  bool write(std::span<const uint8_t> report, std::string& error) override { return port_->write(report, error); }

 private:
  std::unique_ptr<dx::kit::HidPort> port_;
};

constexpr dx_config_key kKeys[] = {
    {sizeof(dx_config_key), "path", "path", "",
     "hidraw device (e.g. /dev/hidraw3); default: the first 057e:0306 or 057e:0330"},
    dx::kit::kRealtimeKey,
};

bool parse_settings(const char* config, std::string& path, dx::kit::Realtime& realtime, std::string& error) {
  dx::kit::Config parsed;
  if (!dx::kit::Config::parse(config, kKeys, parsed, error)) return false;
  path = parsed.text("path");
  return dx::kit::parse_realtime(parsed, realtime, error) && dx::kit::check_realtime(realtime, error);
}

dx_result open_wiimote(const dx::kit::Host& host, const char* config, std::unique_ptr<dx::kit::Device>& out,
                       std::string& error) {
  std::string path;
  dx::kit::Realtime realtime = dx::kit::Realtime::kAuto;
  if (!parse_settings(config, path, realtime, error)) return DX_INVALID_ARGUMENT;
  std::unique_ptr<dx::kit::HidPort> port =
      dx::kit::HidPort::open(dx::wiimote::kVendorId, dx::wiimote::kProductIds, path, error);
  if (port == nullptr) return DX_DEVICE_LOST;  // absent or busy: the host retries
  const std::string name = port->info().path;
  out = std::make_unique<dx::wiimote::WiimoteDevice>(std::make_unique<HidTransport>(std::move(port)), name, host,
                                                         realtime);
  return DX_OK;
}

int32_t wiimote_present(const char* config) {
  std::string path, error;
  dx::kit::Realtime realtime = dx::kit::Realtime::kAuto;
  if (!parse_settings(config, path, realtime, error)) return -1;
  if (!path.empty()) return std::filesystem::exists(path) ? 1 : 0;
  return dx::kit::find_hid_devices(dx::wiimote::kVendorId, dx::wiimote::kProductIds).empty() ? 0 : 1;
}

constexpr dx::kit::Driver kDriver{"wiimote", "1.0.0", kKeys, open_wiimote, wiimote_present};

}  // namespace

DX_KIT_DEVICE_PLUGIN(kDriver)

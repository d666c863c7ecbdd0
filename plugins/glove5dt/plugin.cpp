// glove5dt: 5DT data gloves (Data Glove 5 and 16 over serial, Data Glove 5/14 Ultra over USB
// HID) as a device plugin. Config: docs/devices/glove5dt.md.
#include <deixis/kit/config.hpp>
#include <deixis/kit/device.hpp>
#include <deixis/kit/reader_thread.hpp>
#include <deixis/kit/serial_port.hpp>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "glove_device.hpp"

namespace dx::glove5dt {
namespace {

constexpr dx_config_key kKeys[] = {
    {sizeof(dx_config_key), "port", "path", "", "serial port of a Data Glove 5 or 16 (this or usb)"},
    {sizeof(dx_config_key), "usb", "string", "",
     "a Data Glove 5/14 Ultra over USB HID: 'usb' or usb=any (any 5DT product id) or usb=VID:PID (hex)"},
    {sizeof(dx_config_key), "baud", "int", "19200", "serial baud rate"},
    {sizeof(dx_config_key), "model", "5|16", "5", "serial glove: Data Glove 5 or Data Glove 16"},
    {sizeof(dx_config_key), "hand", "left|right", "",
     "override the hand (default: what the glove says; the Data Glove 16 cannot tell: right)"},
    {sizeof(dx_config_key), "calibration", "path", "",
     "calibration file loaded at open (when it exists) and written by save_calibration"},
    {sizeof(dx_config_key), "auto_calibrate", "bool", "0", "widen the calibration to every reading seen"},
    kit::kRealtimeKey,
};

struct Settings {
  bool usb = false;
  SerialOptions serial;
  UsbOptions usb_options;
  std::optional<Hand> hand;
  bool auto_calibrate = false;
  std::string calibration_path;
  kit::Realtime realtime = kit::Realtime::kAuto;
};

// The kit's Config wants key=value: a bare "usb" is "usb=any".
std::string normalise(const char* config) {
  std::istringstream in(config != nullptr ? config : "");
  std::string out;
  for (std::string item; in >> item;) out += (out.empty() ? "" : " ") + (item == "usb" ? std::string("usb=any") : item);
  return out;
}

bool parse_vid_pid(const std::string& text, UsbOptions& usb, std::string& error) {
  if (text == "any") return true;
  unsigned vid = 0, pid = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%4x:%4x%c", &vid, &pid, &rest) != 2 || text.find(':') != 4 || text.size() != 9) {
    error = "usb=" + text + ": expected 'any' or VID:PID in hex, e.g. 5d70:0010";
    return false;
  }
  usb.vendor_id = static_cast<uint16_t>(vid);
  usb.product_id = static_cast<uint16_t>(pid);
  return true;
}

// Serial-only keys with usb, and neither or both transports, are errors.
bool check_transport(const kit::Config& c, Settings& s, std::string& error) {
  const bool port = c.has("port"), usb = c.has("usb");
  if (port == usb) {
    error = port ? "give port=PATH or usb, not both" : "give port=PATH (serial glove) or usb (USB HID glove)";
    return false;
  }
  s.usb = usb;
  for (const char* key : {"baud", "model"}) {
    if (usb && c.has(key)) {
      error = std::string(key) + "=" + c.text(key) + ": only for serial gloves (port=PATH)";
      return false;
    }
  }
  return true;
}

bool parse_settings(const char* text, Settings& s, std::string& error) {
  kit::Config c;
  if (!kit::Config::parse(normalise(text).c_str(), kKeys, c, error) || !check_transport(c, s, error)) return false;
  int64_t baud = 19200;
  std::string model = "5", hand;
  if (!c.integer("baud", 300, 1000000, baud, error) || !c.choice("model", {"5", "16"}, model, error) ||
      !c.choice("hand", {"left", "right"}, hand, error) || !c.flag("auto_calibrate", s.auto_calibrate, error) ||
      !kit::parse_realtime(c, s.realtime, error) || !kit::check_realtime(s.realtime, error)) {
    return false;
  }
  if (s.usb && !parse_vid_pid(c.text("usb"), s.usb_options, error)) return false;
  if (!s.usb && !c.require("port", s.serial.port, error)) return false;
  if (!hand.empty()) s.hand = hand == "left" ? Hand::Left : Hand::Right;
  s.serial.baud = static_cast<int>(baud);
  s.serial.model = model == "16" ? Model::DataGlove16 : Model::DataGlove5;
  s.serial.hand = s.usb_options.hand = s.hand;
  s.calibration_path = c.text("calibration");
  return true;
}

// The calibration= file when it exists (a broken one is a config error); else empty.
bool initial_calibration(const Settings& s, Model model, CalibrationOptions& out, std::string& error) {
  out.calibration = Calibration(model);
  out.automatic = s.auto_calibrate;
  out.path = s.calibration_path;
  if (s.calibration_path.empty() || !std::filesystem::exists(s.calibration_path)) return true;
  return out.calibration.load(s.calibration_path, error);
}

dx_result open_glove(const kit::Host& host, const char* config, std::unique_ptr<kit::Device>& out, std::string& error) {
  Settings s;
  if (!parse_settings(config, s, error)) return DX_INVALID_ARGUMENT;
  GloveIdentity identity;
  auto source = s.usb ? open_usb_glove(s.usb_options, identity, error) : open_serial_glove(s.serial, identity, error);
  if (!source) return DX_DEVICE_LOST;  // absent or not answering: the host retries
  CalibrationOptions calibration;
  if (!initial_calibration(s, identity.model, calibration, error)) return DX_INVALID_ARGUMENT;
  host.log(DX_LOG_INFO, "glove5dt: " + identity.description);
  out = std::make_unique<GloveDevice>(std::move(source), std::move(identity), std::move(calibration), s.realtime);
  return DX_OK;
}

int32_t glove_present(const char* config) {
  Settings s;
  std::string error;
  if (!parse_settings(config, s, error)) return -1;
  return s.usb ? usb_glove_present(s.usb_options) : (kit::serial_port_exists(s.serial.port) ? 1 : 0);
}

constexpr kit::Driver kDriver{"glove5dt", "1.0.0", kKeys, open_glove, glove_present};

}  // namespace
}  // namespace dx::glove5dt

DX_KIT_DEVICE_PLUGIN(dx::glove5dt::kDriver)

#pragma once
// The "Devices" ImGui panel of `deixis run`: device plugins found, each open device with its
// status, reason, channels, measured rate, samples, drops and the age of its last sample;
// open a device, close it, replace it with another plugin's, reload a plugin file.
#include <string>
#include <vector>

#include "deixis/device/device_manager.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::runtime {

class DevicesPanel {
 public:
  // `opened`: the app's device ids in opening order (replace keeps the position).
  void draw(PluginHost& host, DeviceManager& devices, std::vector<int>& opened, uint64_t now_ns);

 private:
  void draw_device(DeviceManager& devices, std::vector<int>& opened, const DeviceSnapshot& s,
                   const std::vector<std::string>& plugins, uint64_t now_ns);
  void draw_open_row(DeviceManager& devices, std::vector<int>& opened, const std::vector<std::string>& plugins,
                     uint64_t now_ns);

  int plugin_choice_ = 0;
  char config_[256] = "clock=monotonic rate=120";
  std::string message_;
};

}  // namespace dx::runtime

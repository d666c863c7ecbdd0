#include "deixis/runtime/devices_panel.hpp"

#include <algorithm>

#include <imgui.h>

namespace dx::runtime {
namespace {

std::vector<std::string> device_plugins(const PluginHost& host) {
  std::vector<std::string> names;
  for (const PluginRecord& r : host.plugins())
    if (r.kind == "device" && r.status == PluginStatus::Ok) names.push_back(r.name);
  return names;
}

bool plugin_combo(const char* label, const std::vector<std::string>& plugins, int& choice) {
  if (plugins.empty()) return false;
  choice = std::clamp(choice, 0, int(plugins.size()) - 1);
  if (ImGui::BeginCombo(label, plugins[size_t(choice)].c_str())) {
    for (size_t i = 0; i < plugins.size(); ++i)
      if (ImGui::Selectable(plugins[i].c_str(), int(i) == choice)) choice = int(i);
    ImGui::EndCombo();
  }
  return true;
}

}  // namespace

void DevicesPanel::draw(PluginHost& host, DeviceManager& devices, std::vector<int>& opened, uint64_t now_ns) {
  // Bottom left, under the "Scene" panel.
  ImGui::SetNextWindowPos(ImVec2(10, std::max(10.0f, ImGui::GetIO().DisplaySize.y - 310.0f)), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(420, 300), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Devices")) {
    ImGui::End();
    return;
  }
  const std::vector<std::string> plugins = device_plugins(host);
  ImGui::TextDisabled("plugins: %zu device plugin(s)", plugins.size());
  for (const std::string& name : plugins) {
    ImGui::PushID(name.c_str());
    ImGui::BulletText("%s", name.c_str());
    ImGui::SameLine();
    if (ImGui::SmallButton("reload")) {
      const Status s = devices.reload_plugin(name);
      message_ = s ? "reloaded " + name : s.message();
    }
    ImGui::PopID();
  }
  ImGui::Separator();
  for (const DeviceSnapshot& s : devices.snapshot(now_ns)) draw_device(devices, opened, s, plugins, now_ns);
  draw_open_row(devices, opened, plugins, now_ns);
  if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
  ImGui::End();
}

void DevicesPanel::draw_device(DeviceManager& devices, std::vector<int>& opened, const DeviceSnapshot& s,
                               const std::vector<std::string>& plugins, uint64_t now_ns) {
  ImGui::PushID(s.id);
  if (ImGui::TreeNodeEx("device", ImGuiTreeNodeFlags_DefaultOpen, "%s  [%s]", s.name.c_str(), to_string(s.status))) {
    if (!s.reason.empty()) ImGui::TextWrapped("%s", s.reason.c_str());
    ImGui::Text("%.1f Hz  samples %llu  dropped %llu  errors %llu  reopens %llu", s.rate_hz,
                (unsigned long long)s.samples, (unsigned long long)s.dropped, (unsigned long long)s.errors,
                (unsigned long long)s.reopens);
    if (s.last_sample_age_s >= 0) ImGui::Text("last sample %.0f ms ago", s.last_sample_age_s * 1000.0);
    for (const dx_channel_info& c : s.channels) ImGui::BulletText("%u %s (%.0f Hz)", c.index, c.name, c.rate_hz);
    if (ImGui::SmallButton("close")) {
      const Status st = devices.close(s.id);
      message_ = st ? "closed " + s.name : st.message();
    }
    ImGui::SameLine();
    if (!plugins.empty() && ImGui::SmallButton("replace")) {
      const DeviceSpec spec{plugins[size_t(std::clamp(plugin_choice_, 0, int(plugins.size()) - 1))], config_};
      const int id = devices.replace(s.id, spec, now_ns);
      std::replace(opened.begin(), opened.end(), s.id, id);
      message_ = "replaced " + s.name + " with " + spec.plugin;
    }
    ImGui::TreePop();
  }
  ImGui::PopID();
}

void DevicesPanel::draw_open_row(DeviceManager& devices, std::vector<int>& opened,
                                 const std::vector<std::string>& plugins, uint64_t now_ns) {
  ImGui::Separator();
  if (!plugin_combo("plugin", plugins, plugin_choice_)) {
    ImGui::TextDisabled("no device plugin on the search path");
    return;
  }
  ImGui::InputText("config", config_, sizeof(config_));
  if (ImGui::Button("open")) {
    const DeviceSpec spec{plugins[size_t(plugin_choice_)], config_};
    opened.push_back(devices.open(spec, now_ns));
    message_ = "opened " + spec.plugin;
  }
}

}  // namespace dx::runtime

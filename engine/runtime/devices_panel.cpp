#include "deixis/runtime/devices_panel.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include <imgui.h>

#include "ui_trace.hpp"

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

// out/recordings/20261216-172233.dxrec, or ...-2.dxrec when that exists.
std::string recording_path(const std::string& dir) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &local);
  std::filesystem::path path = std::filesystem::path(dir) / (std::string(stamp) + ".dxrec");
  for (int n = 2; std::filesystem::exists(path); ++n)
    path = std::filesystem::path(dir) / (std::string(stamp) + "-" + std::to_string(n) + ".dxrec");
  return path.string();
}

}  // namespace

Status DevicesPanel::start_recording(const DeviceManager& devices, uint64_t now_ns) {
  if (recorder_) return {};
  std::error_code ec;
  std::filesystem::create_directories(record_dir_, ec);
  if (ec) return make_error("{}: cannot create the recording folder: {}", record_dir_, ec.message());
  auto recorder = recording::DeviceRecorder::start(recording_path(record_dir_));
  if (!recorder) return recorder.error();
  recorder_ = std::move(*recorder);
  record(devices, {}, now_ns);  // the devices open now are described at once
  message_ = "recording to " + recorder_->path();
  return {};
}

Status DevicesPanel::stop_recording() {
  if (!recorder_) return {};
  std::unique_ptr<recording::DeviceRecorder> recorder = std::move(recorder_);
  const Status s = recorder->stop();
  message_ = s ? "recorded " + std::to_string(recorder->samples()) + " samples to " + recorder->path() : s.message();
  return s;
}

void DevicesPanel::record(const DeviceManager& devices, const std::vector<DeviceSample>& batch, uint64_t now_ns) {
  if (!recorder_) return;
  if (Status s = recorder_->record(devices, batch, now_ns); !s) {
    std::fprintf(stderr, "deixis: recording stopped: %s\n", s.message().c_str());
    (void)stop_recording();
    message_ = "recording stopped: " + s.message();
  }
}

void DevicesPanel::draw_record_row(const DeviceManager& devices, uint64_t now_ns) {
  // R toggles too, unless a text field has the keyboard (ImGui 1.86: native GLFW key codes, 'R').
  const bool key = !ImGui::GetIO().WantTextInput && ImGui::IsKeyPressed('R', false);
  ui_trace::state("key_R", ImGui::IsKeyDown('R') ? "down" : "up");
  const bool clicked = ImGui::Button(recorder_ ? "Stop recording" : "Record");
  ui_trace::item_rect("record_button");
  if (clicked || key) {
    ui_trace::event(std::string(recorder_ ? "record stop " : "record start ") + (clicked ? "button" : "key"));
    const Status s = recorder_ ? stop_recording() : start_recording(devices, now_ns);
    if (!s) message_ = s.message();
  }
  ImGui::SameLine();
  if (recorder_) ImGui::Text("recording: %llu samples  %s", (unsigned long long)recorder_->samples(), recorder_->path().c_str());
  else ImGui::TextDisabled("not recording (R)");
}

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
  draw_record_row(devices, now_ns);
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

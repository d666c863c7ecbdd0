#include "deixis/runtime/vest_panel.hpp"

#include <algorithm>
#include <cmath>

#include <imgui.h>

#include "deixis/runtime/systems.hpp"
#include "ui_trace.hpp"

namespace dx::runtime {
namespace {

ImVec4 state_colour(DeviceDrive::State state) {
  switch (state) {
    case DeviceDrive::State::Calibrated: return ImVec4(0.4f, 0.9f, 0.4f, 1.0f);
    case DeviceDrive::State::Countdown: return ImVec4(1.0f, 0.85f, 0.3f, 1.0f);
    case DeviceDrive::State::Failed: return ImVec4(1.0f, 0.4f, 0.4f, 1.0f);
    case DeviceDrive::State::Uncalibrated: break;
  }
  return ImVec4(0.8f, 0.8f, 0.8f, 1.0f);
}

void draw_sites(ecs::World& world, const DeviceDrive& drive) {
  if (!ImGui::BeginTable("sites", 4, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp)) return;
  ImGui::TableSetupColumn("site");
  ImGui::TableSetupColumn("channel");
  ImGui::TableSetupColumn("frame");
  ImGui::TableSetupColumn("reading");
  ImGui::TableHeadersRow();
  for (const DeviceDrive::Binding& b : drive.bindings) {
    const DeviceInput* input = world.get<DeviceInput>(b.device);
    const bool valid = input && b.channel < input->channels.size() && input->channels[b.channel].valid;
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(drive.sites[b.site].site.c_str());
    ImGui::TableNextColumn();
    ImGui::Text("%s/%s", input ? input->name.c_str() : "?", input && b.channel < input->channels.size() ? input->channels[b.channel].info.name : "?");
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(drive.sites[b.site].frame.name.c_str());
    ImGui::TableNextColumn();
    ImGui::TextColored(valid ? ImVec4(0.4f, 0.9f, 0.4f, 1.0f) : ImVec4(1.0f, 0.4f, 0.4f, 1.0f), valid ? "ok" : "silent");
  }
  ImGui::EndTable();
}

}  // namespace

void draw_vest_panel(ecs::World& world) {
  VestSettings* settings = world.resource<VestSettings>();
  if (!settings) return;
  ImGui::SetNextWindowPos(ImVec2(440, std::max(10.0f, ImGui::GetIO().DisplaySize.y - 230.0f)), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(380, 220), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Vest")) {
    ImGui::End();
    return;
  }
  ImGui::Text("vest '%s', heading %s", settings->vest.name.c_str(), vest::to_string(settings->vest.heading));
  const double now = world.clock().time_seconds();
  bool any = false;
  world.each<DeviceDrive>([&](const DeviceDrive& drive) {
    if (any) return;
    any = true;
    ImGui::TextColored(state_colour(drive.state), "%s", to_string(drive.state));
    ui_trace::state("vest", to_string(drive.state));
    if (drive.state == DeviceDrive::State::Countdown) {
      ImGui::SameLine();
      ImGui::Text("in %.0f s: hold the T-pose", std::ceil(std::max(0.0, drive.countdown_end_s - now)));
    } else if (!drive.message.empty()) {
      ImGui::TextWrapped("%s", drive.message.c_str());
    }
    draw_sites(world, drive);
    for (const std::string& site : drive.missing) ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.3f, 1.0f), "unfed: %s", site.c_str());
  });
  if (!any) ImGui::TextUnformatted("no device feeds the vest's sites");
  // C does the same unless a text field has the keyboard (ImGui 1.86: native GLFW key codes).
  const bool key = !ImGui::GetIO().WantTextInput && ImGui::IsKeyPressed('C', false);
  ui_trace::state("key_C", ImGui::IsKeyDown('C') ? "down" : "up");
  const bool clicked = ImGui::Button("Calibrate (C)");
  ui_trace::item_rect("calibrate_button");
  if (clicked || key) {
    ui_trace::event(clicked ? "calibrate button" : "calibrate key");
    settings->calibrate_requested = true;
  }
  ImGui::End();
}

}  // namespace dx::runtime

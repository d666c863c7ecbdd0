#include "deixis/render/ui_panels.hpp"

#include <imgui.h>

namespace dx::render {

void draw_panels(Scene& scene, UiState& state) {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(220, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("Scene");
  if (!state.device.empty()) ImGui::TextUnformatted(state.device.c_str());
  if (state.frame_ms > 0.0f) ImGui::Text("%.2f ms/frame", state.frame_ms);
  ImGui::Checkbox("Play animation", &state.playing);
  ImGui::SameLine();
  ImGui::Text("%.2f s", state.time_s);
  if (ImGui::CollapsingHeader("Objects", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (scene.objects.empty()) ImGui::TextDisabled("(no objects)");
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      if (!scene.objects[i].selectable) continue;
      const bool selected = int(i) == scene.selected;
      const std::string label = scene.objects[i].name.empty() ? "object " + std::to_string(i) : scene.objects[i].name;
      if (ImGui::Selectable(label.c_str(), selected)) {
        const int pick = selected ? -1 : int(i);
        if (state.on_select) state.on_select(pick);
        else scene.selected = pick;
      }
    }
  }
  if (ImGui::CollapsingHeader("Debug drawing", ImGuiTreeNodeFlags_DefaultOpen)) {
    for (size_t layer = 0; layer < DebugDraw::kLayers; ++layer) {
      ImGui::Checkbox(debug_layer_name(DebugLayer(layer)), &scene.debug.enabled[layer]);
      const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
      state.layer_checkbox_rects[layer] = glm::vec4(lo.x, lo.y, hi.x, hi.y);
    }
    ImGui::Checkbox("Ground", &scene.ground);
  }
  ImGui::End();
  for (auto& panel : state.extra_panels)
    if (panel) panel();
}

}  // namespace dx::render

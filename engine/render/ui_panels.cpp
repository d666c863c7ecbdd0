#include "deixis/render/ui_panels.hpp"

#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>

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

float caption_pixels(float view_height) { return std::max(13.0f, std::round(view_height / 24.0f)); }

void add_ui_fonts(float view_height) {
  ImFontAtlas& fonts = *ImGui::GetIO().Fonts;
  fonts.AddFontDefault();  // the first font is the panels' font
  const char* dejavu[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"};
  for (const char* path : dejavu) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(path, ec) && fonts.AddFontFromFileTTF(path, caption_pixels(view_height))) return;
  }
  ImFontConfig config;
  config.SizePixels = caption_pixels(view_height);
  fonts.AddFontDefault(&config);
}

void draw_caption(const std::string& text) {
  if (text.empty()) return;
  ImDrawList* draw = ImGui::GetForegroundDrawList();
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const ImVector<ImFont*>& fonts = ImGui::GetIO().Fonts->Fonts;
  ImFont* font = fonts.Size > 1 ? fonts[1] : ImGui::GetFont();  // add_ui_fonts' caption font
  const float size = caption_pixels(display.y);
  const float margin = 0.5f * size;
  const ImVec2 extent = font->CalcTextSizeA(size, FLT_MAX, display.x - 4.0f * margin, text.c_str());
  const ImVec2 at(std::round(0.5f * (display.x - extent.x)), std::round(display.y - extent.y - 2.0f * margin));
  draw->AddRectFilled(ImVec2(at.x - margin, at.y - 0.5f * margin), ImVec2(at.x + extent.x + margin, at.y + extent.y + 0.5f * margin),
                      IM_COL32(0, 0, 0, 170), 0.4f * margin);
  draw->AddText(font, size, at, IM_COL32(255, 255, 255, 255), text.c_str(), nullptr, display.x - 4.0f * margin);
}

}  // namespace dx::render

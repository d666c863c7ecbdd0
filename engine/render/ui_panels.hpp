#pragma once
// The standard ImGui panels: object list (click to select), debug-layer toggles, frame info.
// Used by `deixis run` in the window and by `deixis render --ui` offscreen.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "deixis/render/scene.hpp"

namespace dx::render {

struct UiState {
  std::string device;          // shown in the info panel
  float frame_ms = 0.0f;       // shown when > 0
  bool playing = true;         // animation play/pause (viewer)
  double time_s = 0.0;         // animation time (viewer shows it)
  // Called when the user picks an object in the list (or -1 to clear); the viewer routes
  // clicks in the view here too.
  std::function<void(int object)> on_select;
  // Extra panels from features (pointing, gestures): each is called inside the ImGui frame
  // and may open its own ImGui::Begin/End window.
  std::vector<std::function<void()>> extra_panels;
  // Filled by draw_panels: screen rectangles (min x, min y, max x, max y) of the debug-layer
  // checkboxes, so scripts and tests can click them.
  std::array<glm::vec4, DebugDraw::kLayers> layer_checkbox_rects{};
};

// Draws the panels; edits scene.selected (through on_select when set) and scene.debug.enabled.
void draw_panels(Scene& scene, UiState& state);

// Training-sequence captions (`deixis render sequence`, the Sequence panel of `deixis run`):
// white text on a translucent box at the bottom centre of the view, wrapped to its width,
// 1/24 of the view's height tall (at least 13 px).
float caption_pixels(float view_height);
// Adds the UI's default font and a caption font rasterized at caption_pixels(view_height) (so
// captions are sharp, not a scaled 13-px bitmap): DejaVu Sans when its file is installed
// (Debian's fonts-dejavu-core), else ImGui's built-in font at that size. Called by the renderer
// between ImGui::CreateContext and building the font atlas.
void add_ui_fonts(float view_height);
// Draws `text` ("" draws nothing) on ImGui's foreground draw list; inside an ImGui frame.
void draw_caption(const std::string& text);

}  // namespace dx::render

#pragma once
// The interactive application behind `deixis run`: a window with the stage, orbit/pan/zoom
// (left drag, right or middle drag, wheel), click-to-select, the standard panels. Without a
// display it plays the stage offscreen and writes numbered PNG frames instead.
//
// Hooks for features (the pointing plugin, gesture tools):
//   on_update(stage, time)  every frame before drawing: set stage.scene.characters[i].joint_model,
//                           fill stage.scene.debug (cleared before each call);
//   on_select(stage, index) when the user selects an object (-1: cleared);
//   panels                  extra ImGui panels.
#include <functional>
#include <string>
#include <vector>

#include "deixis/core/error.hpp"
#include "deixis/render/renderer.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/render/window.hpp"

namespace dx::render {

struct ViewerOptions {
  StageOptions stage;
  RendererOptions renderer;   // width/height: the window's initial size
  bool vsync = true;
  int frames = 0;             // stop after this many frames (0: until the window closes)
  std::string screenshot;     // write the last frame here (PNG)
  std::string resize_to;      // "WxH": resize the window halfway through `frames` (tests)
  bool minimise = false;      // minimise after a third of `frames`, restore a second later (tests)
  std::string select;         // object selected at start
  // Without a display: frames written here (empty: a new folder under the temp directory).
  std::string offscreen_dir;
  int offscreen_frames = 30;  // at 10 frames per second of scenario time
};

struct ViewerHooks {
  std::function<void(Stage& stage, double time_s)> on_update;
  std::function<void(Stage& stage, int object)> on_select;
  std::vector<std::function<void()>> panels;
};

struct ViewerResult {
  bool windowed = false;
  int frames_drawn = 0;
  int minimised_waits = 0;    // loop turns that skipped drawing because the window was minimised
  std::string frames_dir;     // offscreen fallback: where the frames went
  int selected = -1;
  ValidationCounts validation;
};

// Runs until closed (or `frames`); messages for the user go to stderr.
Result<ViewerResult> run_viewer(const ViewerOptions& options, const ViewerHooks& hooks = {});

}  // namespace dx::render

#pragma once
// Where the runtime's frames go: a GLFW window with Dear ImGui panels, or offscreen images
// (PNG files). Internal to engine/runtime; the App picks one.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "deixis/core/error.hpp"
#include "deixis/render/renderer.hpp"
#include "deixis/render/scene.hpp"
#include "deixis/runtime/components.hpp"

namespace dx::runtime {

struct FrontendOptions {
  uint32_t width = 1280, height = 720;
  bool vsync = true;
  std::string offscreen_dir;  // "-": write no frames
  std::string resize_to;      // window: "WxH" halfway through `frames`
  bool minimise = false;
  int frames = 0;
  bool overlays = false;      // offscreen: the renderer gets Dear ImGui for the overlays (captions)
};

class Frontend {
 public:
  virtual ~Frontend() = default;
  virtual bool windowed() const = 0;
  // The renderer options this frontend needs (surface extensions, UI).
  virtual void adapt(render::RendererOptions& options) const = 0;
  // After the renderer exists: attach the swapchain (window) or create the frames folder.
  virtual Status attach(render::Renderer& renderer) = 0;
  // This frame's input; false when the user asked to quit.
  virtual bool collect(FrameInput& input) = 0;
  // Draws `scene` (with `ui` in a window); `drawn` false while minimised.
  virtual Status present(render::Renderer& renderer, const render::Scene& scene, const render::UiCallback* ui,
                         bool& drawn) = 0;
  // Called after each frame with the number of frames drawn so far (scripted resize, minimise).
  virtual void after_frame(int frames_drawn, bool drawn) = 0;
  virtual int minimised_waits() const = 0;
  virtual std::string frames_dir() const = 0;
  virtual void detach() = 0;
  // Asked in every collect() whether to close now, with whether the user asked to (Escape, the
  // window's close button): the editor keeps the window open for its unsaved-changes prompt,
  // and closes it after the prompt's answer. Without a guard a request closes at once.
  void set_close_guard(std::function<bool(bool close_requested)> guard) { close_guard_ = std::move(guard); }

 protected:
  std::function<bool(bool close_requested)> close_guard_;
};

// The window when a display is reachable and `offscreen` is false; else offscreen, with
// `why` telling the user which and why.
Result<std::unique_ptr<Frontend>> make_frontend(const FrontendOptions& options, bool offscreen, std::string& why);

}  // namespace dx::runtime

#pragma once
// Window target: a GLFW window with a swapchain. The renderer draws into its own colour
// target at the window's framebuffer size; each frame is blitted to the swapchain image.
// Survives resize (swapchain and target recreated), minimise (frames skipped) and close.
//
//   auto window = Window::open({});                       // before the renderer
//   options.gpu.surface_extensions = window->instance_extensions();
//   auto renderer = Renderer::create(options);
//   window->attach(*renderer);                            // surface, swapchain, ImGui input
//   while (!window->should_close()) { window->poll(); window->present(*renderer, scene, &ui); }
//   window->detach();                                     // before the renderer goes
#include <memory>
#include <string>
#include <vector>

#include "deixis/core/error.hpp"
#include "deixis/render/renderer.hpp"

struct GLFWwindow;

namespace dx::render {

struct WindowOptions {
  uint32_t width = 1280;
  uint32_t height = 720;
  bool vsync = true;  // FIFO; off: MAILBOX or IMMEDIATE where the surface has them
  std::string title = "Deixis";
};

class Window {
 public:
  // Fails with "no display" when GLFW cannot connect to X11/Wayland (check has_display()).
  static Result<std::unique_ptr<Window>> open(const WindowOptions& options);
  // True when a display server is reachable ($DISPLAY or $WAYLAND_DISPLAY set and GLFW starts).
  static bool has_display();
  ~Window();

  std::vector<std::string> instance_extensions() const;
  Status attach(Renderer& renderer);
  void detach();

  bool should_close() const;
  void request_close();
  void poll();
  // Resizes the window (framebuffer follows once the window system agrees).
  void set_size(uint32_t width, uint32_t height);
  void minimise();
  void restore();
  // Minimised (iconified): present() skips drawing. On X11 the framebuffer keeps its size.
  bool minimised() const;
  // Draws and presents one frame; returns without drawing while minimised. `drawn` (optional)
  // tells whether a frame was presented.
  Status present(Renderer& renderer, const Scene& scene, const UiCallback* ui, bool* drawn = nullptr);

  GLFWwindow* handle() const { return window_; }
  uint32_t swapchain_width() const { return extent_w_; }
  uint32_t swapchain_height() const { return extent_h_; }
  int swapchain_recreations() const { return recreations_; }

 private:
  Window() = default;
  Status create_swapchain();
  void destroy_swapchain();

  WindowOptions options_;
  GLFWwindow* window_ = nullptr;
  Renderer* renderer_ = nullptr;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  std::vector<VkImage> images_;
  std::vector<VkSemaphore> render_done_;  // one per swapchain image
  VkSemaphore acquired_ = VK_NULL_HANDLE;
  uint32_t extent_w_ = 0, extent_h_ = 0;
  bool stale_ = false;
  bool imgui_glfw_ = false;
  int recreations_ = 0;
};

}  // namespace dx::render

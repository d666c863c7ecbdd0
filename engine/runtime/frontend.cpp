#include "deixis/runtime/frontend.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <GLFW/glfw3.h>
#include <imgui.h>

#include "deixis/render/image.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/render/window.hpp"

namespace dx::runtime {
namespace {

namespace fs = std::filesystem;

// PNG frames into a folder: what `deixis run` shows without a display.
class OffscreenFrontend final : public Frontend {
 public:
  explicit OffscreenFrontend(FrontendOptions options) : options_(std::move(options)) {}
  bool windowed() const override { return false; }
  void adapt(render::RendererOptions& options) const override { options.ui = options_.overlays; }
  Status attach(render::Renderer&) override {
    if (options_.offscreen_dir == "-") return {};
    dir_ = options_.offscreen_dir.empty()
               ? (fs::temp_directory_path() / ("deixis-run-" + std::to_string(getpid()))).string()
               : options_.offscreen_dir;
    std::error_code error;
    fs::create_directories(dir_, error);
    if (error) return make_error("{}: cannot create the frames folder: {}", dir_, error.message());
    return {};
  }
  bool collect(FrameInput&) override { return true; }
  Status present(render::Renderer& renderer, const render::Scene& scene, const render::UiCallback* overlays,
                 bool& drawn) override {
    drawn = false;
    if (Status s = renderer.draw(scene, overlays); !s) return s;
    drawn = true;
    if (dir_.empty()) return {};
    auto image = renderer.read_back();
    if (!image) return image.error();
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%04d.png", frame_++);
    return render::write_png((fs::path(dir_) / name).string(), *image);
  }
  void after_frame(int, bool) override {}
  int minimised_waits() const override { return 0; }
  std::string frames_dir() const override { return dir_; }
  void detach() override {}

 private:
  FrontendOptions options_;
  std::string dir_;
  int frame_ = 0;
};

struct Scroll {
  float steps = 0.0f;
};

void on_scroll(GLFWwindow* window, double, double y) {
  if (auto* scroll = static_cast<Scroll*>(glfwGetWindowUserPointer(window))) scroll->steps += float(y);
}

// A GLFW window: mouse drags orbit (left) or pan (right/middle), a click selects, the wheel
// zooms, Escape closes. ImGui gets the mouse first.
class WindowFrontend final : public Frontend {
 public:
  WindowFrontend(FrontendOptions options, std::unique_ptr<render::Window> window)
      : options_(std::move(options)), window_(std::move(window)) {
    glfwSetWindowUserPointer(window_->handle(), &scroll_);
    glfwSetScrollCallback(window_->handle(), on_scroll);  // before ImGui, which chains to it
  }
  ~WindowFrontend() override { detach(); }
  bool windowed() const override { return true; }
  void adapt(render::RendererOptions& options) const override {
    options.gpu.surface_extensions = window_->instance_extensions();
    options.ui = true;
  }
  Status attach(render::Renderer& renderer) override {
    attached_ = true;
    if (!options_.resize_to.empty()) {
      auto size = render::parse_size(options_.resize_to);
      if (!size) return size.error();
      resize_ = *size;
    }
    return window_->attach(renderer);
  }
  bool collect(FrameInput& input) override;
  Status present(render::Renderer& renderer, const render::Scene& scene, const render::UiCallback* ui,
                 bool& drawn) override {
    if (Status s = window_->present(renderer, scene, ui, &drawn); !s) return s;
    if (!drawn) {
      glfwWaitEventsTimeout(0.05);  // minimised: do not spin
      ++minimised_waits_;
    }
    return {};
  }
  void after_frame(int frames_drawn, bool drawn) override;
  int minimised_waits() const override { return minimised_waits_; }
  std::string frames_dir() const override { return ""; }
  void detach() override {
    if (attached_) window_->detach();  // the window's Vulkan objects go before the device
    attached_ = false;
  }

 private:
  void track_button(GLFWwindow* handle, int button, double x, double y, bool ui_wants, FrameInput& input);

  FrontendOptions options_;
  std::unique_ptr<render::Window> window_;
  bool attached_ = false;
  Scroll scroll_;
  int pressed_button_ = -1;
  bool dragging_ = false;
  double press_x_ = 0, press_y_ = 0, last_x_ = 0, last_y_ = 0;
  int minimised_waits_ = 0;
  std::optional<glm::uvec2> resize_;
  std::optional<std::chrono::steady_clock::time_point> minimised_at_;
};

void WindowFrontend::track_button(GLFWwindow* handle, int button, double x, double y, bool ui_wants,
                                  FrameInput& input) {
  const bool down = glfwGetMouseButton(handle, button) == GLFW_PRESS;
  if (down && pressed_button_ < 0 && !ui_wants) {
    pressed_button_ = button;
    press_x_ = last_x_ = x;
    press_y_ = last_y_ = y;
    dragging_ = false;
  } else if (!down && pressed_button_ == button) {
    if (!dragging_ && button == GLFW_MOUSE_BUTTON_LEFT) input.clicks.push_back({float(x), float(y)});
    pressed_button_ = -1;
  }
}

bool WindowFrontend::collect(FrameInput& input) {
  window_->poll();
  GLFWwindow* handle = window_->handle();
  int ww = 1, wh = 1;
  glfwGetWindowSize(handle, &ww, &wh);
  input.window_size = {float(std::max(ww, 1)), float(std::max(wh, 1))};
  input.viewport_height = float(std::max<uint32_t>(window_->swapchain_height(), 1));
  const bool ui_wants = ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse;
  double x = 0, y = 0;
  glfwGetCursorPos(handle, &x, &y);
  for (int button : {GLFW_MOUSE_BUTTON_LEFT, GLFW_MOUSE_BUTTON_RIGHT, GLFW_MOUSE_BUTTON_MIDDLE})
    track_button(handle, button, x, y, ui_wants, input);
  if (pressed_button_ >= 0) {
    if (std::abs(x - press_x_) + std::abs(y - press_y_) > 4.0) dragging_ = true;
    if (dragging_) {
      const glm::vec2 delta(float(x - last_x_), float(y - last_y_));
      if (pressed_button_ == GLFW_MOUSE_BUTTON_LEFT) input.orbit += delta;
      else input.pan += delta;
    }
    last_x_ = x;
    last_y_ = y;
  }
  if (scroll_.steps != 0.0f && !ui_wants) input.zoom += scroll_.steps;
  scroll_.steps = 0.0f;
  if (glfwGetKey(handle, GLFW_KEY_ESCAPE) == GLFW_PRESS) window_->request_close();
  if (!close_guard_) return !window_->should_close();
  const bool close = close_guard_(window_->should_close());
  if (!close) glfwSetWindowShouldClose(handle, GLFW_FALSE);  // the guard keeps it open (a prompt)
  return !close;
}

void WindowFrontend::after_frame(int frames_drawn, bool drawn) {
  if (resize_ && drawn && frames_drawn == options_.frames / 2) window_->set_size(resize_->x, resize_->y);
  if (options_.minimise && drawn && frames_drawn == std::max(options_.frames / 3, 1)) {
    window_->minimise();
    minimised_at_ = std::chrono::steady_clock::now();
  }
  if (minimised_at_ && std::chrono::steady_clock::now() - *minimised_at_ > std::chrono::seconds(1)) {
    window_->restore();
    minimised_at_.reset();
  }
}

}  // namespace

Result<std::unique_ptr<Frontend>> make_frontend(const FrontendOptions& options, bool offscreen, std::string& why) {
  if (offscreen) {
    why = "offscreen";
    return std::unique_ptr<Frontend>(std::make_unique<OffscreenFrontend>(options));
  }
  if (!render::Window::has_display()) {
    why = "no display (DISPLAY is not set)";
    return std::unique_ptr<Frontend>(std::make_unique<OffscreenFrontend>(options));
  }
  render::WindowOptions window_options;
  window_options.width = options.width;
  window_options.height = options.height;
  window_options.vsync = options.vsync;
  auto window = render::Window::open(window_options);
  if (!window) {
    why = window.error().message;
    return std::unique_ptr<Frontend>(std::make_unique<OffscreenFrontend>(options));
  }
  return std::unique_ptr<Frontend>(std::make_unique<WindowFrontend>(options, std::move(*window)));
}

}  // namespace dx::runtime

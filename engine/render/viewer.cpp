#include "deixis/render/viewer.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include <GLFW/glfw3.h>
#include <imgui.h>

#include "deixis/render/picking.hpp"
#include "deixis/render/ui_panels.hpp"

namespace dx::render {
namespace {

struct Input {
  float scroll = 0.0f;
};

void on_scroll(GLFWwindow* window, double, double y) {
  if (auto* input = static_cast<Input*>(glfwGetWindowUserPointer(window))) input->scroll += float(y);
}

Status prepare_stage(Renderer& renderer, const ViewerOptions& options, Stage& stage) {
  auto loaded = load_stage(renderer, options.stage);
  if (!loaded) return loaded.error();
  stage = std::move(*loaded);
  for (const auto& warning : stage.warnings) std::fprintf(stderr, "deixis: warning: %s\n", warning.c_str());
  if (!options.select.empty()) {
    stage.scene.selected = stage.find_object(options.select);
    if (stage.scene.selected < 0) return make_error("--select {}: no object of that name", options.select);
  }
  return {};
}

Result<ViewerResult> run_offscreen(const ViewerOptions& options, const ViewerHooks& hooks, const std::string& why) {
  namespace fs = std::filesystem;
  ViewerResult result;
  result.frames_dir = options.offscreen_dir;
  if (result.frames_dir.empty())
    result.frames_dir = (fs::temp_directory_path() / ("deixis-run-" + std::to_string(getpid()))).string();
  std::error_code error;
  fs::create_directories(result.frames_dir, error);
  if (error) return make_error("{}: cannot create the frames folder: {}", result.frames_dir, error.message());
  const int frames = options.frames > 0 ? options.frames : options.offscreen_frames;
  std::fprintf(stderr, "deixis: %s; playing the scenario offscreen, writing %d frames to %s\n", why.c_str(), frames,
               result.frames_dir.c_str());
  RendererOptions renderer_options = options.renderer;
  renderer_options.ui = false;
  auto renderer = Renderer::create(renderer_options);
  if (!renderer) return renderer.error();
  Stage stage;
  if (Status s = prepare_stage(**renderer, options, stage); !s) return s.error();
  for (int frame = 0; frame < frames; ++frame) {
    const double time_s = frame / 10.0;
    stage.update(**renderer, time_s);
    stage.scene.debug.clear();
    if (hooks.on_update) hooks.on_update(stage, time_s);
    if (Status s = (*renderer)->draw(stage.scene); !s) return s.error();
    auto image = (*renderer)->read_back();
    if (!image) return image.error();
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%04d.png", frame);
    if (Status s = write_png((fs::path(result.frames_dir) / name).string(), *image); !s) return s.error();
    ++result.frames_drawn;
  }
  if (!options.screenshot.empty()) {
    auto image = (*renderer)->read_back();
    if (!image) return image.error();
    if (Status s = write_png(options.screenshot, *image); !s) return s.error();
  }
  result.selected = stage.scene.selected;
  result.validation = (*renderer)->gpu().validation_counts();
  return result;
}

}  // namespace

Result<ViewerResult> run_viewer(const ViewerOptions& options, const ViewerHooks& hooks) {
  if (!Window::has_display()) return run_offscreen(options, hooks, "no display (DISPLAY is not set)");
  WindowOptions window_options;
  window_options.width = options.renderer.width;
  window_options.height = options.renderer.height;
  window_options.vsync = options.vsync;
  auto window = Window::open(window_options);
  if (!window) return run_offscreen(options, hooks, window.error().message);

  Input input;
  glfwSetWindowUserPointer((*window)->handle(), &input);
  glfwSetScrollCallback((*window)->handle(), on_scroll);  // before ImGui, which chains to it

  RendererOptions renderer_options = options.renderer;
  renderer_options.gpu.surface_extensions = (*window)->instance_extensions();
  renderer_options.ui = true;
  auto renderer = Renderer::create(renderer_options);
  if (!renderer) return renderer.error();
  // The window's Vulkan objects must go before the renderer's device.
  struct Detach {
    Window* window;
    ~Detach() { window->detach(); }
  };
  if (Status s = (*window)->attach(**renderer); !s) {
    (*window)->detach();
    return s.error();
  }
  Detach detach{window->get()};
  Window& win = **window;
  Renderer& r = **renderer;

  Stage stage;
  if (Status s = prepare_stage(r, options, stage); !s) return s.error();
  OrbitCamera orbit = OrbitCamera::from(stage.scene.camera);

  ViewerResult result;
  result.windowed = true;
  UiState ui;
  ui.device = r.device_name();
  auto select = [&](int object) {
    stage.scene.selected = object;
    if (hooks.on_select) hooks.on_select(stage, object);
  };
  ui.on_select = select;
  ui.extra_panels = hooks.panels;
  const UiCallback panels = [&] { draw_panels(stage.scene, ui); };

  std::optional<glm::uvec2> resize;
  std::optional<std::chrono::steady_clock::time_point> minimised_at;
  if (!options.resize_to.empty()) {
    auto size = parse_size(options.resize_to);
    if (!size) return size.error();
    resize = *size;
  }
  bool dragging = false;
  double press_x = 0, press_y = 0, last_x = 0, last_y = 0;
  int pressed_button = -1;
  auto last = std::chrono::steady_clock::now();
  while (!win.should_close()) {
    win.poll();
    const auto now = std::chrono::steady_clock::now();
    const float dt = std::chrono::duration<float>(now - last).count();
    last = now;
    ui.frame_ms = dt * 1000.0f;
    if (ui.playing) ui.time_s += options.frames > 0 ? 1.0 / 30.0 : dt;  // fixed steps in scripted runs

    // Mouse: drag to orbit (left) or pan (right/middle), click to pick, wheel to zoom.
    GLFWwindow* handle = win.handle();
    const bool ui_wants = ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse;
    double x = 0, y = 0;
    glfwGetCursorPos(handle, &x, &y);
    for (int button : {GLFW_MOUSE_BUTTON_LEFT, GLFW_MOUSE_BUTTON_RIGHT, GLFW_MOUSE_BUTTON_MIDDLE}) {
      const bool down = glfwGetMouseButton(handle, button) == GLFW_PRESS;
      if (down && pressed_button < 0 && !ui_wants) {
        pressed_button = button;
        press_x = last_x = x;
        press_y = last_y = y;
        dragging = false;
      } else if (!down && pressed_button == button) {
        if (!dragging && button == GLFW_MOUSE_BUTTON_LEFT) {
          int ww = 1, wh = 1;
          glfwGetWindowSize(handle, &ww, &wh);
          select(pick_object(stage.scene, camera_ray(stage.scene.camera, float(ww), float(wh), float(x), float(y))));
        }
        pressed_button = -1;
      }
    }
    if (pressed_button >= 0) {
      if (std::abs(x - press_x) + std::abs(y - press_y) > 4.0) dragging = true;
      if (dragging) {
        if (pressed_button == GLFW_MOUSE_BUTTON_LEFT) orbit.orbit(float(x - last_x), float(y - last_y));
        else orbit.pan(float(x - last_x), float(y - last_y), float(r.height()));
      }
      last_x = x;
      last_y = y;
    }
    if (input.scroll != 0.0f && !ui_wants) orbit.zoom(input.scroll);
    input.scroll = 0.0f;
    if (glfwGetKey(handle, GLFW_KEY_ESCAPE) == GLFW_PRESS) win.request_close();
    orbit.apply(stage.scene.camera);

    stage.update(r, ui.time_s);
    stage.scene.debug.clear();
    if (hooks.on_update) hooks.on_update(stage, ui.time_s);
    bool drawn = false;
    if (Status s = win.present(r, stage.scene, &panels, &drawn); !s) return s.error();
    if (!drawn) {
      glfwWaitEventsTimeout(0.05);  // minimised: do not spin
      ++result.minimised_waits;
    }
    if (drawn) ++result.frames_drawn;
    if (resize && result.frames_drawn == options.frames / 2 && drawn) win.set_size(resize->x, resize->y);
    if (options.minimise && drawn && result.frames_drawn == std::max(options.frames / 3, 1)) {
      win.minimise();
      minimised_at = std::chrono::steady_clock::now();
    }
    if (minimised_at && std::chrono::steady_clock::now() - *minimised_at > std::chrono::seconds(1)) {
      win.restore();
      minimised_at.reset();
    }
    if (options.frames > 0 && result.frames_drawn >= options.frames) break;
  }
  if (!options.screenshot.empty()) {
    auto image = r.read_back();
    if (!image) return image.error();
    if (Status s = write_png(options.screenshot, *image); !s) return s.error();
  }
  result.selected = stage.scene.selected;
  result.validation = r.gpu().validation_counts();
  return result;
}

}  // namespace dx::render

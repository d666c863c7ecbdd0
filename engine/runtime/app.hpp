#pragma once
// The live runtime behind `deixis run`: an ECS World whose phases run every frame, fed by
// device plugins and drawn by the renderer, in a window or offscreen.
//
//   dx::PluginHost host(...); host.load_all();
//   auto app = dx::runtime::App::create(options, host);   // stage -> entities, devices opened
//   (*app)->world().add_system(Phase::Animate, "pointing", ...);  // features add systems
//   Status s = (*app)->run();                               // the loop: frame() until done
//
// One frame: the window's events (or nothing, offscreen) become the FrameInput resource;
// world.progress(frame seconds) runs every due fixed step (input -> animate -> constrain at
// input_hz) and then the present phase, whose last system draws. In virtual time every frame
// lasts exactly 1/frame_hz seconds and devices see the world's clock, so a headless run with
// clock=virtual devices repeats bit for bit.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "deixis/core/error.hpp"
#include "deixis/device/device_manager.hpp"
#include "deixis/ecs/world.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "deixis/render/renderer.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/runtime/components.hpp"
#include "deixis/runtime/devices_panel.hpp"

namespace dx::runtime {

// A device change scripted for a frame (tests, CI): open, close or replace.
struct DeviceAction {
  enum Kind { Open, Close, Replace } kind = Open;
  int frame = 0;               // before this frame (0-based)
  int device_index = 0;        // Close/Replace: the n-th device opened (0: the first)
  DeviceSpec spec;     // Open/Replace
};

struct AppOptions {
  render::StageOptions stage;
  render::RendererOptions renderer;  // width/height: the window's initial size
  bool vsync = true;
  int frames = 0;                    // stop after this many frames (0: until closed; offscreen: offscreen_frames)
  int offscreen_frames = 30;
  bool offscreen = false;            // never open a window
  std::string offscreen_dir;         // offscreen: PNG frames here (empty: a temp folder; "-": none)
  std::string screenshot;            // write the last frame here (PNG)
  std::string resize_to;             // "WxH": resize the window halfway through `frames` (tests)
  bool minimise = false;             // minimise after a third of `frames`, restore a second later
  std::string select;                // object selected at start
  bool virtual_time = false;         // fixed frame durations, devices on the world clock
  double frame_hz = 10.0;            // scenario time per frame offscreen and in virtual time (1 / frame_hz s)
  double input_hz = 1000.0;          // fixed steps per second (device input, animation, IK)
  std::vector<DeviceSpec> devices;  // opened at start
  std::vector<DeviceAction> device_actions;
  WatchdogOptions watchdog;
  std::string vest_file;             // the vest the character follows ("": the built-in default_vest())
  double calibrate_at_s = -1;        // scripted T-pose calibration request at this scenario time (< 0: none)
  std::string record_dir;            // the Devices panel's recordings ("": out/recordings)
  bool record = false;               // start recording at the first frame
  bool overlays = false;             // offscreen frames show the overlays (add_overlay) too
};

struct AppResult {
  bool windowed = false;
  int frames_drawn = 0;
  int minimised_waits = 0;
  std::string frames_dir;
  double frame_ms_max = 0.0;     // longest frame (after the first), wall clock
  double frame_ms_median = 0.0;
  double device_action_ms_max = 0.0;  // longest scripted open/close/replace (the hitch it adds to its frame)
  render::ValidationCounts validation;
};

class App {
 public:
  static Result<std::unique_ptr<App>> create(const AppOptions& options, PluginHost& host);
  ~App();

  ecs::World& world();
  DeviceManager& devices();
  DevicesPanel& devices_panel();  // also the recorder of --record and the Record button
  render::Renderer& renderer();
  const render::Stage& stage() const;
  PluginHost& host();
  bool windowed() const;
  // Extra ImGui panels (features): drawn in the window after the standard ones.
  void add_panel(std::function<void()> panel);
  // ImGui drawing over the view itself (a caption): in the window after the panels, and in
  // offscreen frames when options.overlays is set.
  void add_overlay(std::function<void()> overlay);
  // Decides, every frame, whether the window closes (Frontend::set_close_guard).
  void set_close_guard(std::function<bool(bool close_requested)> guard);

  // Frames until the window closes or options.frames are drawn.
  Status run();
  // One frame; false when the app should stop.
  Result<bool> frame();
  // Opens a device now (a DeviceManager slot and, from the next step, its entity).
  int open_device(const DeviceSpec& spec);

  const AppResult& result() const;
  // {"devices": [{name, status, reason, samples, dropped}], "systems": [{phase, name, ms_median}],
  //  "frames", "steps", "frame_ms_max", "device_action_ms_max"}; with timings=false the measured fields are null, so
  // reports of virtual-time runs compare byte for byte.
  nlohmann::ordered_json report(bool timings) const;

  struct Impl;

 private:
  explicit App(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dx::runtime

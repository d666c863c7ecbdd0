#include "deixis/runtime/app.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "deixis/anim/humanoid.hpp"
#include "deixis/render/image.hpp"
#include "deixis/render/ui_panels.hpp"
#include "deixis/runtime/devices_panel.hpp"
#include "deixis/runtime/frontend.hpp"
#include "deixis/runtime/systems.hpp"
#include "deixis/runtime/vest_panel.hpp"

namespace dx::runtime {
namespace {

// A character whose roles come from its VRM extension or a humanoid mapping file is seen by
// the runtime with each role's joint named by the role (the joint order kept: poses and
// skinning are by index), so the vest binding, the glove and the demonstration find the roles
// by name as on the trainer. nullptr: the model's own joint names are what its roles are found by.
std::unique_ptr<Skeleton> role_named_for_runtime(const Model& model, const std::string& mapping_file) {
  HumanoidOptions humanoid = humanoid_options_from_extras(model.extras);
  humanoid.mapping_file = mapping_file;
  if (humanoid.vrm_extension_json.empty() && mapping_file.empty()) return nullptr;
  auto mapping = map_humanoid(model.skeleton, humanoid);
  if (!mapping) {
    std::fprintf(stderr, "deixis: warning: %s; the vest binds by the file's joint names\n", mapping.error().message.c_str());
    return nullptr;
  }
  if (mapping->source == "names") return nullptr;
  Skeleton named = role_named_skeleton(model.skeleton, *mapping);
  if (Status s = check_names_keep_roles(named, *mapping, "character"); !s) {
    std::fprintf(stderr, "deixis: warning: %s; the vest binds by the file's joint names\n", s.message().c_str());
    return nullptr;
  }
  return std::make_unique<Skeleton>(std::move(named));
}

}  // namespace

struct App::Impl {
  Impl(const AppOptions& o, PluginHost& h)
      : options(o), host(h), world(clock_config(o)), devices(h, watchdog_options(o)) {}
  // Also when create() fails after the window attached (a scenario the loader refuses): the
  // window's Vulkan objects go before the renderer's device (was a crash at exit).
  ~Impl() {
    if (frontend) frontend->detach();
  }

  // In virtual time a reopen runs inside the poll: a worker thread would make when the device
  // comes back depend on the machine, not on the world clock.
  static WatchdogOptions watchdog_options(const AppOptions& o) {
    WatchdogOptions watchdog = o.watchdog;
    if (o.virtual_time) watchdog.background_reopen = false;
    return watchdog;
  }

  static ecs::ClockConfig clock_config(const AppOptions& o) {
    ecs::ClockConfig clock;
    clock.step_hz = o.input_hz;
    // Down to 10 frames a second every step still runs; below that time is dropped (counted).
    clock.max_steps_per_frame = std::max<uint32_t>(8, uint32_t(std::ceil(o.input_hz / 10.0)));
    clock.deterministic = o.virtual_time;
    clock.steps_per_frame = std::max<uint32_t>(1, uint32_t(std::lround(o.input_hz / o.frame_hz)));
    return clock;
  }

  Status build_world();
  // The host time devices are opened at: the world clock in virtual time, else monotonic.
  uint64_t now_ns() const {
    if (options.virtual_time) return world.clock().time_ns();
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return uint64_t(now.tv_sec) * 1000000000ull + uint64_t(now.tv_nsec);
  }
  void add_draw_system();
  void apply_device_actions(int frame);
  double frame_seconds(std::chrono::steady_clock::time_point now);
  void draw_ui();

  AppOptions options;
  PluginHost& host;
  std::vector<std::unique_ptr<Skeleton>> role_named_skeletons;  // the characters' (role_named_for_runtime)
  std::unique_ptr<Frontend> frontend;
  std::unique_ptr<render::Renderer> renderer;
  render::Stage stage;
  ecs::World world;
  DeviceManager devices;
  std::vector<int> opened;                    // device ids in the order they were opened
  std::vector<std::function<void()>> panels;  // features' ImGui panels
  std::vector<std::function<void()>> overlays;  // drawn over the view, offscreen too (options.overlays)
  render::UiCallback overlay_callback = [this] {
    for (const auto& overlay : overlays) overlay();
  };
  render::UiState ui;
  DevicesPanel devices_panel;
  render::UiCallback ui_callback;
  bool draw_system_added = false;
  bool drawn = false;
  int frame_index = 0;
  std::optional<std::chrono::steady_clock::time_point> last_frame;
  std::vector<double> frame_ms;
  AppResult result;
};

App::App(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

App::~App() {
  if (impl_ && impl_->frontend) impl_->frontend->detach();
}

Result<std::unique_ptr<App>> App::create(const AppOptions& options, PluginHost& host) {
  if (!(options.input_hz >= 1.0 && options.input_hz <= 1000.0))
    return make_error("--input-hz {}: expected 1..1000 steps per second", options.input_hz);
  if (!(options.frame_hz >= 1.0 && options.frame_hz <= options.input_hz))
    return make_error("--frame-hz {}: expected 1..{} (at most the input rate)", options.frame_hz, options.input_hz);
  auto impl = std::make_unique<Impl>(options, host);
  FrontendOptions frontend_options{options.renderer.width, options.renderer.height, options.vsync,
                                   options.offscreen_dir, options.resize_to, options.minimise, options.frames,
                                   options.overlays};
  std::string why;
  auto frontend = make_frontend(frontend_options, options.offscreen, why);
  if (!frontend) return frontend.error();
  impl->frontend = std::move(*frontend);
  render::RendererOptions renderer_options = options.renderer;
  impl->frontend->adapt(renderer_options);
  auto renderer = render::Renderer::create(renderer_options);
  if (!renderer) return renderer.error();
  impl->renderer = std::move(*renderer);
  if (Status s = impl->frontend->attach(*impl->renderer); !s) return s.error();
  if (!impl->frontend->windowed() && why != "offscreen")
    std::fprintf(stderr, "deixis: %s; running offscreen\n", why.c_str());
  if (Status s = impl->build_world(); !s) return s.error();
  for (const DeviceSpec& spec : options.devices) impl->opened.push_back(impl->devices.open(spec, impl->now_ns()));
  if (options.record) {
    if (Status s = impl->devices_panel.start_recording(impl->devices, impl->now_ns()); !s) return s.error();
  }
  return std::unique_ptr<App>(new App(std::move(impl)));
}

Status App::Impl::build_world() {
  auto loaded = render::load_stage(*renderer, options.stage);
  if (!loaded) return loaded.error();
  stage = std::move(*loaded);
  for (const auto& warning : stage.warnings) std::fprintf(stderr, "deixis: warning: %s\n", warning.c_str());
  Selection selection;
  if (!options.select.empty()) {
    selection.object = stage.find_object(options.select);
    if (selection.object < 0) return make_error("--select {}: no object of that name", options.select);
    selection.changed = true;
  }
  world.set_resource<Selection>(selection);
  world.set_resource<render::Scene>(stage.scene);
  world.set_resource<FrameInput>();
  world.set_resource<Devices>(Devices{&devices, {}, {}, options.virtual_time});
  VestSettings vest{default_vest(), false, options.calibrate_at_s};
  if (!options.vest_file.empty()) {
    auto loaded = vest::load_vest(options.vest_file);
    if (!loaded) return loaded.error();
    vest.vest = std::move(*loaded);
  }
  world.set_resource<VestSettings>(std::move(vest));
  world.resource<Devices>()->on_samples = [this](const std::vector<DeviceSample>& batch, uint64_t now) {
    devices_panel.record(devices, batch, now);
  };
  if (!options.record_dir.empty()) devices_panel.set_record_dir(options.record_dir);
  for (const render::CharacterDraw& draw : stage.scene.characters) {
    const ecs::Entity e = world.create();
    const render::ModelInfo& info = renderer->model_info(draw.model);
    const int animation = render::default_animation(info.model);
    const Motion* motion = animation >= 0 ? &info.model.animations[size_t(animation)] : nullptr;
    if (motion && (motion->joint_count != info.model.skeleton.size() || motion->frame_count() == 0)) motion = nullptr;
    world.add(e, Name{"character"});
    const Skeleton* skeleton = &info.model.skeleton;
    if (auto named = role_named_for_runtime(info.model, stage.character_mapping)) {
      role_named_skeletons.push_back(std::move(named));
      skeleton = role_named_skeletons.back().get();
    }
    world.add(e, Character{draw.model, draw.transform, skeleton, motion});
    world.add(e, CharacterPose{});
    world.add(e, AnimationPlayback{});
  }
  for (size_t i = 0; i < stage.scene.objects.size(); ++i) {
    const ecs::Entity e = world.create();
    world.add(e, Name{stage.scene.objects[i].name});
    world.add(e, SceneObject{int(i), stage.scene.objects[i]});
  }
  const ecs::Entity camera = world.create();
  world.add(camera, Name{"camera"});
  world.add(camera, CameraView{stage.scene.camera, true});
  register_core_systems(world);
  ui.device = renderer->device_name();
  ui.on_select = [this](int object) {
    Selection* s = world.resource<Selection>();
    s->object = object;
    s->changed = true;
  };
  ui_callback = [this] { draw_ui(); };
  return {};
}

void App::Impl::draw_ui() {
  render::Scene& scene = *world.resource<render::Scene>();
  ui.extra_panels = panels;
  ui.extra_panels.insert(ui.extra_panels.end(), overlays.begin(), overlays.end());
  ui.extra_panels.push_back([this] { devices_panel.draw(host, devices, opened, now_ns()); });
  ui.extra_panels.push_back([this] { draw_vest_panel(world); });
  render::draw_panels(scene, ui);
}

// The system that draws is the last of the Present phase, after every feature's systems.
void App::Impl::add_draw_system() {
  world.add_system(ecs::Phase::Present, "draw", [this](ecs::World& w, const ecs::Tick&) {
    const render::UiCallback* callback =
        frontend->windowed() ? &ui_callback : options.overlays && !overlays.empty() ? &overlay_callback : nullptr;
    if (Status s = frontend->present(*renderer, *w.resource<render::Scene>(), callback, drawn); !s)
      throw std::runtime_error(s.message());
  });
  draw_system_added = true;
}

void App::Impl::apply_device_actions(int frame) {
  for (const DeviceAction& action : options.device_actions) {
    if (action.frame != frame) continue;
    const auto start = std::chrono::steady_clock::now();
    struct Timer {  // records the action's duration however it ends
      std::chrono::steady_clock::time_point start;
      double& max_ms;
      ~Timer() {
        max_ms = std::max(max_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      }
    } timer{start, result.device_action_ms_max};
    if (action.kind == DeviceAction::Open) {
      opened.push_back(devices.open(action.spec, now_ns()));
      continue;
    }
    if (action.device_index < 0 || size_t(action.device_index) >= opened.size()) {
      std::fprintf(stderr, "deixis: frame %d: no device #%d to %s\n", frame, action.device_index,
                   action.kind == DeviceAction::Close ? "close" : "replace");
      continue;
    }
    int& id = opened[size_t(action.device_index)];
    if (action.kind == DeviceAction::Close) (void)devices.close(id);
    else id = devices.replace(id, action.spec, now_ns());
  }
}

double App::Impl::frame_seconds(std::chrono::steady_clock::time_point now) {
  // Virtual time, and offscreen playback (slower than real time on a CPU renderer), advance
  // by whole frames; a scripted window run (--frames) by 1/30 s; otherwise the wall clock.
  if (options.virtual_time || !frontend->windowed()) return 1.0 / options.frame_hz;
  if (options.frames > 0 || !last_frame) return 1.0 / 30.0;
  return std::chrono::duration<double>(now - *last_frame).count();
}

ecs::World& App::world() { return impl_->world; }
DeviceManager& App::devices() { return impl_->devices; }
DevicesPanel& App::devices_panel() { return impl_->devices_panel; }
render::Renderer& App::renderer() { return *impl_->renderer; }
const render::Stage& App::stage() const { return impl_->stage; }
PluginHost& App::host() { return impl_->host; }
bool App::windowed() const { return impl_->frontend->windowed(); }
void App::add_panel(std::function<void()> panel) { impl_->panels.push_back(std::move(panel)); }
void App::add_overlay(std::function<void()> overlay) { impl_->overlays.push_back(std::move(overlay)); }
void App::set_close_guard(std::function<bool(bool)> guard) { impl_->frontend->set_close_guard(std::move(guard)); }
const AppResult& App::result() const { return impl_->result; }

int App::open_device(const DeviceSpec& spec) {
  const int id = impl_->devices.open(spec, impl_->now_ns());
  impl_->opened.push_back(id);
  return id;
}

Result<bool> App::frame() {
  Impl& d = *impl_;
  if (!d.draw_system_added) d.add_draw_system();
  d.apply_device_actions(d.frame_index);
  if (!d.frontend->collect(*d.world.resource<FrameInput>())) return false;
  const auto now = std::chrono::steady_clock::now();
  const double seconds = d.frame_seconds(now);
  if (d.last_frame && d.frame_index > 1) d.frame_ms.push_back(std::chrono::duration<double, std::milli>(now - *d.last_frame).count());
  d.last_frame = now;
  d.ui.frame_ms = float(seconds * 1000.0);
  d.world.each<AnimationPlayback>([&](AnimationPlayback& p) {
    p.playing = d.ui.playing;
    d.ui.time_s = p.time_s;
  });
  d.drawn = false;
  try {
    d.world.progress(seconds);
  } catch (const std::exception& error) {
    return make_error("{}", error.what());
  }
  if (d.drawn) ++d.result.frames_drawn;
  d.frontend->after_frame(d.result.frames_drawn, d.drawn);
  ++d.frame_index;
  const int limit = d.options.frames > 0 ? d.options.frames : (d.frontend->windowed() ? 0 : d.options.offscreen_frames);
  return limit == 0 || d.result.frames_drawn < limit;
}

Status App::run() {
  Impl& d = *impl_;
  for (;;) {
    auto more = frame();
    if (!more) return more.error();
    if (!*more) break;
  }
  if (!d.options.screenshot.empty()) {
    auto image = d.renderer->read_back();
    if (!image) return image.error();
    if (Status s = render::write_png(d.options.screenshot, *image); !s) return s;
  }
  d.result.windowed = d.frontend->windowed();
  d.result.minimised_waits = d.frontend->minimised_waits();
  d.result.frames_dir = d.frontend->frames_dir();
  d.result.validation = d.renderer->gpu().validation_counts();
  if (!d.frame_ms.empty()) {
    std::vector<double> sorted = d.frame_ms;
    std::sort(sorted.begin(), sorted.end());
    d.result.frame_ms_median = sorted[sorted.size() / 2];
    d.result.frame_ms_max = sorted.back();
  }
  return {};
}

// {"name", "state", "message", "sites": [{"site", "joint", "frame"}]} of the first driven
// character; null when no character follows a device.
nlohmann::ordered_json vest_report(ecs::World& world) {
  const VestSettings* settings = world.resource<VestSettings>();
  nlohmann::ordered_json out;
  world.each<DeviceDrive>([&](const DeviceDrive& drive) {
    if (!out.is_null()) return;
    nlohmann::ordered_json sites = nlohmann::ordered_json::array();
    for (const vest::SiteBinding& s : drive.sites) sites.push_back({{"site", s.site}, {"joint", s.joint}, {"frame", s.frame.name}});
    out = {{"name", settings ? settings->vest.name : "default"}, {"state", to_string(drive.state)},
           {"message", drive.message}, {"sites", sites}, {"missing", drive.missing}};
  });
  return out;
}

nlohmann::ordered_json App::report(bool timings) const {
  const Impl& d = *impl_;
  nlohmann::ordered_json devices = nlohmann::ordered_json::array();
  for (const DeviceSnapshot& s : d.devices.snapshot(d.now_ns()))
    devices.push_back({{"name", s.name}, {"spec", s.spec}, {"status", to_string(s.status)},
                       {"reason", s.reason}, {"samples", s.samples}, {"dropped", s.dropped}, {"errors", s.errors},
                       {"reopens", s.reopens}, {"channels", s.channels.size()}});
  nlohmann::ordered_json systems = nlohmann::ordered_json::array();
  for (const ecs::SystemTiming& t : d.world.system_timings()) {
    nlohmann::ordered_json entry{{"phase", ecs::to_string(t.phase)}, {"name", t.name}, {"runs", t.runs}};
    entry["ms_median"] = timings ? nlohmann::ordered_json(t.ms_median) : nlohmann::ordered_json();
    systems.push_back(std::move(entry));
  }
  nlohmann::ordered_json out{{"frames", d.result.frames_drawn},
                             {"steps", d.world.clock().steps()},
                             {"input_hz", d.options.input_hz},
                             {"devices", devices},
                             {"systems", systems}};
  out["vest"] = vest_report(impl_->world);
  out["frame_ms_max"] = timings ? nlohmann::ordered_json(d.result.frame_ms_max) : nlohmann::ordered_json();
  out["device_action_ms_max"] = timings ? nlohmann::ordered_json(d.result.device_action_ms_max) : nlohmann::ordered_json();
  return out;
}

}  // namespace dx::runtime

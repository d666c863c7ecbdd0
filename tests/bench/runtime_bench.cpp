// The runtime's per-frame cost (60 Hz frames):
//   EcsFrame_100Entities  ECS overhead: 100 entities with three small components, one system
//                         per phase, 120 Hz fixed steps (two per frame);
//   InputToPose_Rig1kHz   sim_device at 1 kHz (5 orientation channels, a 15-value glove,
//                         buttons) through the core systems device_poll, device_lifecycle,
//                         animation_playback, device_drive and forward_kinematics on the
//                         trainer: 16 steps a frame, each consuming one device frame and
//                         producing the pose the next frame renders. `step_s` is the time
//                         from a sample's arrival (poll) to its pose (FK done).
#include <benchmark/benchmark.h>

#include <string>

#include "deixis/asset/gltf_import.hpp"
#include "deixis/runtime/systems.hpp"

namespace {

using namespace dx;

struct Position {
  glm::vec3 value{0.0f};
};
struct Velocity {
  glm::vec3 value{0.1f};
};
struct Tag {
  int id = 0;
};

void BM_EcsFrame_100Entities(benchmark::State& state) {
  ecs::World world;
  for (int i = 0; i < 100; ++i) {
    const ecs::Entity e = world.create();
    world.add(e, Position{});
    world.add(e, Velocity{});
    world.add(e, Tag{i});
  }
  world.add_system(ecs::Phase::Input, "input", [](ecs::World& w, const ecs::Tick&) {
    w.each<Velocity>([](Velocity& v) { v.value.y += 0.001f; });
  });
  world.add_system(ecs::Phase::Animate, "integrate", [](ecs::World& w, const ecs::Tick& t) {
    w.each<Position, Velocity>([&](Position& p, Velocity& v) { p.value += v.value * float(t.dt); });
  });
  world.add_system(ecs::Phase::Constrain, "clamp", [](ecs::World& w, const ecs::Tick&) {
    w.each<Position>([](Position& p) { p.value = glm::min(p.value, glm::vec3(100.0f)); });
  });
  float sum = 0.0f;
  world.add_system(ecs::Phase::Present, "gather", [&](ecs::World& w, const ecs::Tick&) {
    w.each<Position, Tag>([&](Position& p, Tag&) { sum += p.value.x; });
  });
  for (auto _ : state) {
    world.progress(1.0 / 60.0);
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_EcsFrame_100Entities)->Unit(benchmark::kMicrosecond);

void BM_InputToPose_Rig1kHz(benchmark::State& state) {
  PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  PluginHost host(options);
  if (host.load(std::string(DEIXIS_PLUGIN_DIR) + "/sim_device.so").status != PluginStatus::Ok) {
    state.SkipWithError("sim_device.so did not load (plugins not built?)");
    return;
  }
  auto model = load_gltf(std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb");
  if (!model) {
    state.SkipWithError(model.error().message.c_str());
    return;
  }
  DeviceManager devices(host, WatchdogOptions{}, [](dx_log_level, const std::string&) {});
  ecs::ClockConfig clock;
  clock.step_hz = 1000.0;
  clock.deterministic = true;
  clock.steps_per_frame = 16;
  ecs::World world(clock);
  world.set_resource<runtime::Devices>(runtime::Devices{&devices, {}, {}, true});
  const ecs::Entity character = world.create();
  world.add(character, runtime::Character{0, glm::mat4(1.0f), &model->skeleton, nullptr});
  world.add(character, runtime::CharacterPose{});
  world.add(character, runtime::AnimationPlayback{});
  world.add_system(ecs::Phase::Input, "device_poll", runtime::device_poll);
  world.add_system(ecs::Phase::Input, "device_lifecycle", runtime::device_lifecycle);
  world.add_system(ecs::Phase::Animate, "animation_playback", runtime::animation_playback);
  world.add_system(ecs::Phase::Animate, "device_drive", runtime::device_drive);
  world.add_system(ecs::Phase::Constrain, "forward_kinematics", runtime::forward_kinematics);
  devices.open(*DeviceSpec::parse("sim_device rate=1000 clock=virtual frames=1"), 0);
  for (int i = 0; i < 4; ++i) world.progress(0.0);  // past the handshake; the drive is bound
  if (!world.has<runtime::DeviceDrive>(character)) {
    state.SkipWithError("the trainer was not bound to the device");
    return;
  }
  const uint64_t before = world.resource<runtime::Devices>()->samples_total;
  for (auto _ : state) {
    world.progress(0.0);
    benchmark::DoNotOptimize(world.get<runtime::CharacterPose>(character)->joint_model.data());
  }
  const double frames = double(state.iterations());
  state.counters["samples_per_frame"] = double(world.resource<runtime::Devices>()->samples_total - before) / frames;
  // Seconds per fixed step (printed with an SI prefix, e.g. 30u = 30 microseconds).
  state.counters["step_s"] = benchmark::Counter(16.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_InputToPose_Rig1kHz)->Unit(benchmark::kMicrosecond);

}  // namespace

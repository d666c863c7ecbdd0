// Systems in ordered phases, and progress() driving them from the fixed-step clock.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "deixis/ecs/world.hpp"

namespace {
using dx::ecs::ClockConfig;
using dx::ecs::Phase;
using dx::ecs::Tick;
using dx::ecs::World;

struct Log {
  std::vector<std::string> lines;
};

dx::ecs::SystemFn record(std::string name) {
  return [name](World& world, const Tick&) { world.resource<Log>()->lines.push_back(name); };
}

TEST(Systems, PhaseOrderThenRegistrationOrder) {
  World world(ClockConfig{.step_hz = 100, .deterministic = true, .steps_per_frame = 1});
  world.set_resource<Log>();
  // Registered out of phase order on purpose.
  world.add_system(Phase::Present, "present", record("present"));
  world.add_system(Phase::Constrain, "ik", record("ik"));
  world.add_system(Phase::Animate, "sample", record("sample"));
  world.add_system(Phase::Input, "devices", record("devices"));
  world.add_system(Phase::Animate, "blend", record("blend"));
  EXPECT_EQ(world.progress(0.0), 1u);
  EXPECT_EQ(world.resource<Log>()->lines,
            (std::vector<std::string>{"devices", "sample", "blend", "ik", "present"}));
  const auto systems = world.systems();
  ASSERT_EQ(systems.size(), 5u);
  EXPECT_EQ(systems[0].name, "devices");
  EXPECT_EQ(systems[0].phase, Phase::Input);
  EXPECT_EQ(systems[4].phase, Phase::Present);
}

TEST(Systems, FixedStepsRunPerStepAndPresentOncePerFrame) {
  World world(ClockConfig{.step_hz = 120});
  std::vector<uint64_t> steps;
  std::vector<double> step_times;
  int presents = 0;
  double present_alpha = -1;
  world.add_system(Phase::Input, "input", [&](World&, const Tick& tick) {
    steps.push_back(tick.step);
    step_times.push_back(tick.time);
    EXPECT_DOUBLE_EQ(tick.dt, 1.0 / 120.0);
  });
  world.add_system(Phase::Present, "draw", [&](World&, const Tick& tick) {
    ++presents;
    present_alpha = tick.alpha;
  });
  EXPECT_EQ(world.progress(1.0 / 30.0), 4u);  // 30 fps frame: four 120 Hz steps
  EXPECT_EQ(presents, 1);
  EXPECT_EQ(steps, (std::vector<uint64_t>{0, 1, 2, 3}));
  EXPECT_DOUBLE_EQ(step_times.back(), 4.0 / 120.0);
  EXPECT_NEAR(present_alpha, 0.0, 1e-6);
  EXPECT_EQ(world.progress(0.5 / 120.0), 0u);  // half a step: nothing due, still drawn
  EXPECT_EQ(presents, 2);
  EXPECT_NEAR(present_alpha, 0.5, 1e-6);
}

TEST(Systems, SystemAddedWhileRunningStartsNextTime) {
  World world(ClockConfig{.deterministic = true});
  world.set_resource<Log>();
  bool added = false;
  world.add_system(Phase::Animate, "spawner", [&](World& w, const Tick&) {
    w.resource<Log>()->lines.push_back("spawner");
    if (!added) {
      added = true;
      w.add_system(Phase::Animate, "late", record("late"));
      w.add_system(Phase::Input, "late_input", record("late_input"));
    }
  });
  world.progress(0);
  EXPECT_EQ(world.resource<Log>()->lines, (std::vector<std::string>{"spawner"}));
  world.progress(0);
  EXPECT_EQ(world.resource<Log>()->lines,
            (std::vector<std::string>{"spawner", "late_input", "spawner", "late"}));
}

TEST(Systems, SystemsQueryAndChangeTheWorld) {
  struct Velocity {
    float v;
  };
  struct Position {
    float x;
  };
  World world(ClockConfig{.step_hz = 10, .deterministic = true, .steps_per_frame = 5});
  const auto e = world.create();
  world.add(e, Position{0});
  world.add(e, Velocity{2});
  world.add_system(Phase::Animate, "integrate", [](World& w, const Tick& tick) {
    w.each<Position, Velocity>([&](Position& p, Velocity& v) { p.x += v.v * float(tick.dt); });
  });
  world.add_system(Phase::Constrain, "floor", [](World& w, const Tick&) {
    w.each<Position>([&](dx::ecs::Entity entity, Position& p) {
      if (p.x > 1.5f) w.remove<Velocity>(entity);  // deferred, safe inside the query
    });
  });
  EXPECT_EQ(world.progress(123.0), 5u);  // deterministic: frame time ignored
  // 0.2 per step: 0.2, 0.4, ..., after 8 steps 1.6 > 1.5 and the velocity goes.
  EXPECT_EQ(world.progress(0.0), 5u);
  EXPECT_NEAR(world.get<Position>(e)->x, 1.6f, 1e-5);
  EXPECT_FALSE(world.has<Velocity>(e));
}

TEST(Systems, RunPhaseDirectly) {
  World world;
  world.set_resource<Log>();
  world.add_system(Phase::Constrain, "ik", record("ik"));
  world.add_system(Phase::Input, "in", record("in"));
  world.run_phase(Phase::Constrain, Tick{});
  EXPECT_EQ(world.resource<Log>()->lines, (std::vector<std::string>{"ik"}));
  EXPECT_STREQ(dx::ecs::to_string(Phase::Constrain), "constrain");
}

TEST(Systems, TimingsCountRunsAndMeasureEachSystem) {
  World world;
  world.add_system(Phase::Animate, "busy", [](World&, const Tick&) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(2);
    while (std::chrono::steady_clock::now() < until) {
    }
  });
  world.add_system(Phase::Present, "idle", [](World&, const Tick&) {});
  for (int i = 0; i < 3; ++i) world.progress(1.0 / 120.0);
  const auto timings = world.system_timings();
  ASSERT_EQ(timings.size(), 2u);
  EXPECT_EQ(timings[0].name, "busy");
  EXPECT_EQ(timings[0].phase, Phase::Animate);
  EXPECT_EQ(timings[0].runs, world.clock().steps());
  EXPECT_GE(timings[0].ms_median, 2.0);  // it spins for 2 ms
  EXPECT_GE(timings[0].ms_max, timings[0].ms_median);
  EXPECT_EQ(timings[1].runs, 3u);        // Present: once per frame
  EXPECT_LT(timings[1].ms_median, timings[0].ms_median);
}

}  // namespace

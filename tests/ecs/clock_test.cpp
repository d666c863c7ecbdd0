// The fixed-step clock: accumulator, clamp against the spiral of death, deterministic mode.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "deixis/ecs/clock.hpp"

namespace {
using dx::ecs::ClockConfig;
using dx::ecs::FixedClock;

TEST(Clock, SixtyFpsGivesTwoStepsEveryFrame) {
  FixedClock clock(ClockConfig{.step_hz = 120});
  for (int frame = 0; frame < 600; ++frame) ASSERT_EQ(clock.advance(1.0 / 60.0), 2u) << frame;
  EXPECT_EQ(clock.steps(), 1200u);
  EXPECT_DOUBLE_EQ(clock.time_seconds(), 10.0);
  EXPECT_EQ(clock.time_ns(), 10'000'000'000ull);
}

TEST(Clock, OddFrameRatesAccumulateWithoutDrift) {
  FixedClock clock(ClockConfig{.step_hz = 120});
  uint64_t steps = 0;
  for (int frame = 0; frame < 144 * 20; ++frame) {
    const uint32_t due = clock.advance(1.0 / 144.0);
    EXPECT_LE(due, 1u);  // 144 Hz frames are shorter than a 120 Hz step
    steps += due;
  }
  // 20 s of frames are 2400 steps, give or take the partial step still in the accumulator.
  EXPECT_GE(steps, 2399u);
  EXPECT_LE(steps, 2400u);
  EXPECT_EQ(steps, clock.steps());
  EXPECT_GE(clock.alpha(), 0.0);
  EXPECT_LT(clock.alpha(), 1.0);
}

TEST(Clock, ClampsLongFramesAndCountsDroppedTime) {
  FixedClock clock(ClockConfig{.step_hz = 100, .max_steps_per_frame = 5});
  EXPECT_EQ(clock.advance(1.0), 5u);  // a 1 s stall: 100 steps due, only 5 run
  EXPECT_EQ(clock.steps(), 5u);
  EXPECT_EQ(clock.dropped_ns(), 950'000'000ull);
  EXPECT_DOUBLE_EQ(clock.alpha(), 0.0);
  EXPECT_EQ(clock.advance(0.01), 1u) << "back to normal right after the stall";
}

TEST(Clock, PartialStepsCarryOver) {
  FixedClock clock(ClockConfig{.step_hz = 100});
  EXPECT_EQ(clock.advance(0.004), 0u);
  EXPECT_NEAR(clock.alpha(), 0.4, 1e-9);
  EXPECT_EQ(clock.advance(0.004), 0u);
  EXPECT_EQ(clock.advance(0.004), 1u);
  EXPECT_NEAR(clock.alpha(), 0.2, 1e-9);
}

TEST(Clock, BadFrameDurationsCountAsZero) {
  FixedClock clock;
  EXPECT_EQ(clock.advance(-1.0), 0u);
  EXPECT_EQ(clock.advance(std::numeric_limits<double>::quiet_NaN()), 0u);
  EXPECT_EQ(clock.advance(std::numeric_limits<double>::infinity()), clock.config().max_steps_per_frame);
  EXPECT_EQ(clock.steps(), clock.config().max_steps_per_frame);
}

TEST(Clock, DeterministicModeIgnoresFrameTime) {
  FixedClock a(ClockConfig{.step_hz = 120, .deterministic = true, .steps_per_frame = 4});
  FixedClock b(ClockConfig{.step_hz = 120, .deterministic = true, .steps_per_frame = 4});
  const double frames_a[] = {0.001, 0.5, 0.0, 1.0 / 30.0};
  const double frames_b[] = {10.0, 0.0, 0.3, -1.0};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.advance(frames_a[i]), 4u);
    EXPECT_EQ(b.advance(frames_b[i]), 4u);
    EXPECT_EQ(a.time_ns(), b.time_ns());
    EXPECT_EQ(a.alpha(), 0.0);
  }
  EXPECT_EQ(a.steps(), 16u);
  EXPECT_EQ(a.step_time_ns(120), 1'000'000'000ull);
  EXPECT_EQ(a.dropped_ns(), 0u);
}

TEST(Clock, InvalidConfigFallsBackToDefaults) {
  FixedClock clock(ClockConfig{.step_hz = 0});
  EXPECT_DOUBLE_EQ(clock.config().step_hz, 120.0);
  EXPECT_FALSE((ClockConfig{.max_steps_per_frame = 0}).Validate());
}

TEST(Clock, ResetStartsOver) {
  FixedClock clock;
  clock.advance(0.1);
  clock.reset();
  EXPECT_EQ(clock.steps(), 0u);
  EXPECT_EQ(clock.time_ns(), 0u);
  EXPECT_DOUBLE_EQ(clock.alpha(), 0.0);
}

}  // namespace

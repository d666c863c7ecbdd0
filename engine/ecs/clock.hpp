#pragma once
// Fixed-step clock ("fix your timestep"): the app hands in the wall-clock duration of each
// frame; the clock says how many fixed steps (e.g. 120 Hz device input) are due. Time is
// counted in whole steps and nanoseconds, so long runs do not drift, and a frame never runs
// more than max_steps_per_frame steps: after a stall the excess is dropped (and counted)
// instead of spiralling. In deterministic mode the frame duration is ignored and every frame
// runs exactly steps_per_frame steps: headless runs and tests repeat bit for bit.
#include <cstdint>

namespace dx::ecs {

struct ClockConfig {
  double step_hz = 120.0;            // fixed steps per second (> 0)
  uint32_t max_steps_per_frame = 8;  // clamp against the spiral of death (>= 1)
  bool deterministic = false;        // ignore frame durations
  uint32_t steps_per_frame = 1;      // deterministic mode: steps per advance()

  bool Validate() const { return step_hz > 0 && step_hz <= 1e6 && max_steps_per_frame >= 1; }
};

class FixedClock {
 public:
  // An invalid config falls back to the defaults (see ClockConfig::Validate).
  explicit FixedClock(ClockConfig config = {});

  // Adds one frame's duration (seconds; negative or NaN counts as 0) and returns the number of
  // fixed steps now due. The steps count as done once advance() returns.
  uint32_t advance(double frame_seconds);

  const ClockConfig& config() const { return config_; }
  double step_seconds() const { return 1.0 / config_.step_hz; }
  uint64_t steps() const { return steps_; }          // fixed steps done so far
  double time_seconds() const;                        // simulated time at the last step
  uint64_t time_ns() const { return boundary_ns(steps_); }
  uint64_t step_time_ns(uint64_t step) const { return boundary_ns(step); }
  // How far the frame time is between the last step and the next one, in [0, 1): for
  // interpolating what Present draws. Always 0 in deterministic mode.
  double alpha() const;
  uint64_t dropped_ns() const { return dropped_ns_; }  // time discarded by the clamp
  void reset();

 private:
  uint64_t boundary_ns(uint64_t step) const;  // time of step `step`, rounded to ns

  ClockConfig config_;
  uint64_t elapsed_ns_ = 0;  // frame time accumulated (minus dropped time)
  uint64_t steps_ = 0;
  uint64_t dropped_ns_ = 0;
};

}  // namespace dx::ecs

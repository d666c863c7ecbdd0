#include "deixis/ecs/clock.hpp"

#include <cmath>

namespace dx::ecs {

FixedClock::FixedClock(ClockConfig config) : config_(config.Validate() ? config : ClockConfig{}) {}

uint64_t FixedClock::boundary_ns(uint64_t step) const {
  // Each boundary is rounded on its own, so the rounding error never accumulates.
  return static_cast<uint64_t>(std::llround(static_cast<double>(step) * 1e9 / config_.step_hz));
}

uint32_t FixedClock::advance(double frame_seconds) {
  if (config_.deterministic) {
    steps_ += config_.steps_per_frame;
    elapsed_ns_ = boundary_ns(steps_);
    return config_.steps_per_frame;
  }
  if (!(frame_seconds > 0)) frame_seconds = 0;  // negative and NaN
  // Clamp absurd frames (hours) before converting; the step clamp below drops them anyway.
  frame_seconds = std::fmin(frame_seconds, 3600.0);
  elapsed_ns_ += static_cast<uint64_t>(std::llround(frame_seconds * 1e9));
  uint32_t due = 0;
  while (boundary_ns(steps_ + 1) <= elapsed_ns_) {
    if (due == config_.max_steps_per_frame) {
      // Spiral of death guard: drop what is left beyond the last step run.
      const uint64_t kept = boundary_ns(steps_);
      dropped_ns_ += elapsed_ns_ - kept;
      elapsed_ns_ = kept;
      break;
    }
    ++steps_;
    ++due;
  }
  return due;
}

double FixedClock::time_seconds() const { return static_cast<double>(steps_) / config_.step_hz; }

double FixedClock::alpha() const {
  const uint64_t last = boundary_ns(steps_);
  const uint64_t next = boundary_ns(steps_ + 1);
  if (next <= last || elapsed_ns_ <= last) return 0.0;
  return static_cast<double>(elapsed_ns_ - last) / static_cast<double>(next - last);
}

void FixedClock::reset() {
  elapsed_ns_ = 0;
  steps_ = 0;
  dropped_ns_ = 0;
}

}  // namespace dx::ecs

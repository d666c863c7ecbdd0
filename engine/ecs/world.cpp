#include "deixis/ecs/world.hpp"

#include <algorithm>
#include <chrono>

namespace dx::ecs {

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::Input: return "input";
    case Phase::Animate: return "animate";
    case Phase::Constrain: return "constrain";
    case Phase::Present: return "present";
  }
  return "unknown";
}

World::World(ClockConfig clock) : clock_(clock) {}

World::~World() = default;

Entity World::create() {
  uint32_t index = 0;
  if (!free_.empty()) {
    index = free_.back();
    free_.pop_back();
  } else {
    index = static_cast<uint32_t>(generations_.size());
    generations_.push_back(0);
    states_.push_back(SlotState::Free);
  }
  states_[index] = SlotState::Alive;
  ++alive_count_;
  return Entity{index, generations_[index]};
}

bool World::alive(Entity entity) const {
  return entity.index < states_.size() && states_[entity.index] == SlotState::Alive &&
         generations_[entity.index] == entity.generation;
}

bool World::destroy(Entity entity) {
  if (!alive(entity)) return false;
  --alive_count_;
  if (iterating()) {
    // Dead to everyone now; its storage goes when the query ends (no swap under a query).
    states_[entity.index] = SlotState::Dying;
    deferred_.push_back([index = entity.index](World& world) { world.destroy_now(index); });
    return true;
  }
  destroy_now(entity.index);
  return true;
}

void World::destroy_now(uint32_t index) {
  for (auto& [type, set] : pools_) set->remove(index);
  ++generations_[index];  // every handle to this slot is stale from now on
  states_[index] = SlotState::Free;
  free_.push_back(index);
}

void World::flush() {
  while (!deferred_.empty()) {
    std::vector<std::function<void(World&)>> commands;
    commands.swap(deferred_);
    for (auto& command : commands) command(*this);
  }
}

void World::add_system(Phase phase, std::string name, SystemFn fn) {
  System system{std::move(name), std::move(fn)};
  if (running_systems_ > 0) {
    // Growing the vector under a running system would move the std::function it runs in.
    pending_systems_.emplace_back(phase, std::move(system));
    return;
  }
  systems_[static_cast<size_t>(phase)].push_back(std::move(system));
}

std::vector<SystemInfo> World::systems() const {
  std::vector<SystemInfo> list;
  for (size_t p = 0; p < kPhaseCount; ++p) {
    for (const auto& system : systems_[p]) list.push_back({system.name, static_cast<Phase>(p)});
  }
  for (const auto& [phase, system] : pending_systems_) list.push_back({system.name, phase});
  return list;
}

std::vector<SystemTiming> World::system_timings() const {
  std::vector<SystemTiming> list;
  for (size_t p = 0; p < kPhaseCount; ++p) {
    for (const auto& system : systems_[p]) {
      SystemTiming timing{system.name, static_cast<Phase>(p), system.runs};
      if (!system.recent_ms.empty()) {
        std::vector<float> sorted = system.recent_ms;
        std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
        timing.ms_median = sorted[sorted.size() / 2];
        timing.ms_max = *std::max_element(system.recent_ms.begin(), system.recent_ms.end());
      }
      list.push_back(std::move(timing));
    }
  }
  return list;
}

void World::run_phase(Phase phase, const Tick& tick) {
  ++running_systems_;
  auto& list = systems_[static_cast<size_t>(phase)];
  for (auto& system : list) {
    const auto start = std::chrono::steady_clock::now();
    system.fn(*this, tick);
    const float ms = std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (system.recent_ms.size() < kTimingWindow) system.recent_ms.push_back(ms);
    else system.recent_ms[system.runs % kTimingWindow] = ms;
    ++system.runs;
  }
  if (--running_systems_ == 0) {
    for (auto& [pending_phase, system] : pending_systems_) {
      systems_[static_cast<size_t>(pending_phase)].push_back(std::move(system));
    }
    pending_systems_.clear();
  }
}

void World::run_step(const Tick& tick) {
  run_phase(Phase::Input, tick);
  run_phase(Phase::Animate, tick);
  run_phase(Phase::Constrain, tick);
}

uint32_t World::progress(double frame_seconds) {
  const uint64_t first_step = clock_.steps();
  const uint32_t due = clock_.advance(frame_seconds);
  const double step_seconds = clock_.step_seconds();
  for (uint32_t i = 0; i < due; ++i) {
    const uint64_t step = first_step + i;
    Tick tick;
    tick.dt = step_seconds;
    tick.step = step;
    tick.time = static_cast<double>(step + 1) / clock_.config().step_hz;
    run_step(tick);
  }
  Tick present;
  present.dt = clock_.config().deterministic ? step_seconds * due : (frame_seconds > 0 ? frame_seconds : 0.0);
  present.time = clock_.time_seconds();
  present.step = clock_.steps();
  present.alpha = clock_.alpha();
  run_phase(Phase::Present, present);
  return due;
}

}  // namespace dx::ecs

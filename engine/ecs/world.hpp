#pragma once
// A minimal ECS in the spirit of EnTT/flecs: entities with generation counters, one sparse set
// per component type, queries over several component types, typed singleton resources kept
// in the World (no globals), and systems in ordered phases driven by a fixed-step clock.
//
//   dx::ecs::World world;
//   dx::ecs::Entity e = world.create();
//   world.add(e, Position{...});
//   world.each<Position, Velocity>([](dx::ecs::Entity e, Position& p, Velocity& v) { ... });
//   world.add_system(dx::ecs::Phase::Animate, "integrate", [](dx::ecs::World& w, const dx::ecs::Tick& t) {...});
//   world.progress(frame_seconds);   // the app owns the loop and measures frame_seconds
//
// Structural changes during a query (destroy, add of a component the entity lacks, remove)
// are deferred until the outermost query returns, so iteration is always safe. A destroyed
// entity is dead at once (alive() false, skipped by the rest of the query); its storage goes
// when the query ends. Replacing a component the entity already has is immediate.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <typeindex>
#include <unordered_map>
#include <utility>
#include <vector>

#include "deixis/ecs/clock.hpp"
#include "deixis/ecs/entity.hpp"
#include "deixis/ecs/sparse_set.hpp"

namespace dx::ecs {

// Phases run in this order. Input, Animate and Constrain run once per fixed step (device
// input at the clock rate, animation and IK on the same steps); Present runs once per frame.
enum class Phase : uint8_t { Input = 0, Animate = 1, Constrain = 2, Present = 3 };
inline constexpr size_t kPhaseCount = 4;
const char* to_string(Phase phase);

// What a system is told about the current step (or frame, for Present).
struct Tick {
  double dt = 0;         // seconds: the fixed step, or the frame duration for Present
  double time = 0;       // simulated seconds at the end of this step (Present: of the last step)
  uint64_t step = 0;     // index of this fixed step, from 0 (Present: steps done so far)
  double alpha = 0;      // Present only: interpolation between the last and next step
};

class World;
using SystemFn = std::function<void(World&, const Tick&)>;

struct SystemInfo {
  std::string name;
  Phase phase;
};

// How long a system took, over its last runs (wall clock, measured around each call).
struct SystemTiming {
  std::string name;
  Phase phase;
  uint64_t runs = 0;       // calls so far
  double ms_median = 0;    // median of the last kTimingWindow calls
  double ms_max = 0;       // largest of those
};
inline constexpr size_t kTimingWindow = 256;

class World {
 public:
  explicit World(ClockConfig clock = {});
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  ~World();

  // ---- entities ---------------------------------------------------------------------------
  Entity create();
  // Destroys the entity and its components; false for a stale or null handle.
  bool destroy(Entity entity);
  bool alive(Entity entity) const;
  size_t entity_count() const { return alive_count_; }

  // ---- components -------------------------------------------------------------------------
  // Adds (or replaces) a component. False when the entity is not alive. While a query runs,
  // adding a new component is deferred (replacing an existing one is not).
  template <class T>
  bool add(Entity entity, T value);
  // The entity's component, or nullptr (also for stale handles).
  template <class T>
  T* get(Entity entity);
  template <class T>
  const T* get(Entity entity) const;
  template <class T>
  bool has(Entity entity) const { return get<T>(entity) != nullptr; }
  // Removes a component; false when the entity is not alive or lacks it. Deferred while a
  // query runs (the component stays visible until the query ends).
  template <class T>
  bool remove(Entity entity);
  template <class T>
  size_t component_count() const;

  // ---- queries ----------------------------------------------------------------------------
  // Calls fn(Entity, Ts&...) or fn(Ts&...) for every live entity that has all of Ts.
  template <class... Ts, class Fn>
  void each(Fn&& fn);
  template <class... Ts>
  size_t count();
  bool iterating() const { return iteration_depth_ > 0; }

  // ---- resources (one value per type, owned by the world) ---------------------------------
  template <class T, class... Args>
  T& set_resource(Args&&... args);
  template <class T>
  T* resource();
  template <class T>
  const T* resource() const;
  template <class T>
  bool remove_resource();

  // ---- systems and time -------------------------------------------------------------------
  // Systems run in phase order, and in registration order within a phase. A system added
  // while systems run takes part from the next run of its phase.
  void add_system(Phase phase, std::string name, SystemFn fn);
  std::vector<SystemInfo> systems() const;
  // Per-system timings, in phase and registration order.
  std::vector<SystemTiming> system_timings() const;
  // Runs one phase's systems with the given tick.
  void run_phase(Phase phase, const Tick& tick);
  // Runs one fixed step: Input, Animate, Constrain. Does not touch the clock.
  void run_step(const Tick& tick);
  // One frame: advances the clock by frame_seconds, runs every due fixed step, then Present
  // once. Returns the number of fixed steps run. No loop and no wall clock in here.
  uint32_t progress(double frame_seconds);
  FixedClock& clock() { return clock_; }
  const FixedClock& clock() const { return clock_; }

 private:
  enum class SlotState : uint8_t { Free, Alive, Dying };
  struct ResourceBase {
    virtual ~ResourceBase() = default;
  };
  template <class T>
  struct ResourceHolder final : ResourceBase {
    template <class... Args>
    explicit ResourceHolder(Args&&... args) : value(std::forward<Args>(args)...) {}
    T value;
  };
  struct System {
    std::string name;
    SystemFn fn;
    uint64_t runs = 0;
    std::vector<float> recent_ms;  // ring of the last kTimingWindow durations
  };
  // Keeps the deferred commands until the outermost query ends, also when fn throws.
  struct IterationScope {
    explicit IterationScope(World& world) : world(world) { ++world.iteration_depth_; }
    ~IterationScope() {
      if (--world.iteration_depth_ == 0) world.flush();
    }
    World& world;
  };

  template <class T>
  SparseSet<T>* pool();
  template <class T>
  const SparseSet<T>* pool() const;
  template <class T>
  SparseSet<T>& pool_or_create();
  void destroy_now(uint32_t index);
  void flush();

  std::vector<uint32_t> generations_;
  std::vector<SlotState> states_;
  std::vector<uint32_t> free_;
  size_t alive_count_ = 0;
  std::unordered_map<std::type_index, std::unique_ptr<PoolBase>> pools_;
  std::unordered_map<std::type_index, std::unique_ptr<ResourceBase>> resources_;
  std::vector<std::function<void(World&)>> deferred_;
  int iteration_depth_ = 0;
  std::vector<System> systems_[kPhaseCount];
  std::vector<std::pair<Phase, System>> pending_systems_;
  int running_systems_ = 0;
  FixedClock clock_;
};

// ---- template definitions ---------------------------------------------------------------------

template <class T>
SparseSet<T>* World::pool() {
  auto it = pools_.find(std::type_index(typeid(T)));
  return it == pools_.end() ? nullptr : static_cast<SparseSet<T>*>(it->second.get());
}

template <class T>
const SparseSet<T>* World::pool() const {
  auto it = pools_.find(std::type_index(typeid(T)));
  return it == pools_.end() ? nullptr : static_cast<const SparseSet<T>*>(it->second.get());
}

template <class T>
SparseSet<T>& World::pool_or_create() {
  auto& slot = pools_[std::type_index(typeid(T))];
  if (!slot) slot = std::make_unique<SparseSet<T>>();
  return *static_cast<SparseSet<T>*>(slot.get());
}

template <class T>
bool World::add(Entity entity, T value) {
  static_assert(std::is_move_constructible_v<T> && std::is_move_assignable_v<T>);
  if (!alive(entity)) return false;
  SparseSet<T>& set = pool_or_create<T>();
  if (T* existing = set.get(entity.index)) {
    *existing = std::move(value);
    return true;
  }
  if (iterating()) {
    // The handle is checked again when applied: it may be destroyed later in the same query.
    deferred_.push_back([entity, moved = std::make_shared<T>(std::move(value))](World& world) {
      if (world.alive(entity)) world.pool_or_create<T>().emplace(entity.index, std::move(*moved));
    });
    return true;
  }
  set.emplace(entity.index, std::move(value));
  return true;
}

template <class T>
T* World::get(Entity entity) {
  if (!alive(entity)) return nullptr;
  SparseSet<T>* set = pool<T>();
  return set ? set->get(entity.index) : nullptr;
}

template <class T>
const T* World::get(Entity entity) const {
  if (!alive(entity)) return nullptr;
  const SparseSet<T>* set = pool<T>();
  return set ? set->get(entity.index) : nullptr;
}

template <class T>
bool World::remove(Entity entity) {
  if (!has<T>(entity)) return false;
  if (iterating()) {
    deferred_.push_back([entity](World& world) {
      if (world.alive(entity)) world.pool_or_create<T>().remove(entity.index);
    });
    return true;
  }
  return pool<T>()->remove(entity.index);
}

template <class T>
size_t World::component_count() const {
  const SparseSet<T>* set = pool<T>();
  return set ? set->size() : 0;
}

template <class... Ts, class Fn>
void World::each(Fn&& fn) {
  static_assert(sizeof...(Ts) > 0, "a query names at least one component type");
  std::tuple<SparseSet<Ts>*...> sets{pool<Ts>()...};
  bool all_present = true;
  const PoolBase* smallest = nullptr;
  std::apply(
      [&](auto*... set) {
        ((set == nullptr ? void(all_present = false)
                         : void(smallest = (smallest == nullptr || set->size() < smallest->size()) ? set : smallest)),
         ...);
      },
      sets);
  if (!all_present) return;
  IterationScope scope(*this);
  // The driving pool's order cannot change during the query: removals and additions wait.
  const std::span<const uint32_t> indices = smallest->indices();
  for (size_t i = 0; i < indices.size(); ++i) {
    const uint32_t index = indices[i];
    if (states_[index] != SlotState::Alive) continue;  // destroyed earlier in this query
    std::tuple<Ts*...> components{std::get<SparseSet<Ts>*>(sets)->get(index)...};
    const bool complete = std::apply([](auto*... c) { return ((c != nullptr) && ...); }, components);
    if (!complete) continue;
    const Entity entity{index, generations_[index]};
    if constexpr (std::is_invocable_v<Fn&, Entity, Ts&...>) {
      std::apply([&](auto*... c) { fn(entity, *c...); }, components);
    } else {
      std::apply([&](auto*... c) { fn(*c...); }, components);
    }
  }
}

template <class... Ts>
size_t World::count() {
  size_t n = 0;
  each<Ts...>([&n](Ts&...) { ++n; });
  return n;
}

template <class T, class... Args>
T& World::set_resource(Args&&... args) {
  auto holder = std::make_unique<ResourceHolder<T>>(std::forward<Args>(args)...);
  T& value = holder->value;
  resources_[std::type_index(typeid(T))] = std::move(holder);
  return value;
}

template <class T>
T* World::resource() {
  auto it = resources_.find(std::type_index(typeid(T)));
  return it == resources_.end() ? nullptr : &static_cast<ResourceHolder<T>*>(it->second.get())->value;
}

template <class T>
const T* World::resource() const {
  auto it = resources_.find(std::type_index(typeid(T)));
  return it == resources_.end() ? nullptr : &static_cast<const ResourceHolder<T>*>(it->second.get())->value;
}

template <class T>
bool World::remove_resource() {
  return resources_.erase(std::type_index(typeid(T))) > 0;
}

}  // namespace dx::ecs

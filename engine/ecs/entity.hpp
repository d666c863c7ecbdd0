#pragma once
// Entity handles: an index into the world's slots plus the slot's generation when the handle
// was made. Destroying an entity bumps its slot's generation, so old handles to a reused slot
// are detected as stale instead of silently naming the new entity.
#include <cstdint>
#include <functional>

namespace dx::ecs {

struct Entity {
  static constexpr uint32_t kInvalidIndex = UINT32_MAX;

  uint32_t index = kInvalidIndex;
  uint32_t generation = 0;

  // False for the null handle; a non-null handle may still be stale (World::alive says).
  constexpr bool is_null() const { return index == kInvalidIndex; }
  constexpr uint64_t id() const { return (uint64_t(generation) << 32) | index; }
  friend constexpr bool operator==(Entity a, Entity b) = default;
};

inline constexpr Entity kNullEntity{};

}  // namespace dx::ecs

template <>
struct std::hash<dx::ecs::Entity> {
  size_t operator()(dx::ecs::Entity e) const noexcept { return std::hash<uint64_t>{}(e.id()); }
};

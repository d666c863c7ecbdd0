// Entity handles: creation, destruction, generation counters and stale handles.
#include <gtest/gtest.h>

#include <unordered_set>

#include "deixis/ecs/world.hpp"

namespace {
using dx::ecs::Entity;
using dx::ecs::World;

struct Health {
  int value = 0;
};

TEST(Entity, CreateGivesDistinctLiveHandles) {
  World world;
  std::unordered_set<Entity> seen;
  for (int i = 0; i < 100; ++i) {
    const Entity e = world.create();
    EXPECT_FALSE(e.is_null());
    EXPECT_TRUE(world.alive(e));
    EXPECT_TRUE(seen.insert(e).second);
  }
  EXPECT_EQ(world.entity_count(), 100u);
}

TEST(Entity, NullHandleIsNeverAlive) {
  World world;
  EXPECT_TRUE(dx::ecs::kNullEntity.is_null());
  EXPECT_FALSE(world.alive(dx::ecs::kNullEntity));
  EXPECT_FALSE(world.destroy(dx::ecs::kNullEntity));
  EXPECT_FALSE(world.add(dx::ecs::kNullEntity, Health{1}));
}

TEST(Entity, StaleHandleAfterSlotReuseIsDetected) {
  World world;
  const Entity old = world.create();
  ASSERT_TRUE(world.add(old, Health{7}));
  ASSERT_TRUE(world.destroy(old));
  EXPECT_FALSE(world.alive(old));

  const Entity reused = world.create();
  ASSERT_EQ(reused.index, old.index) << "the freed slot is reused";
  EXPECT_NE(reused.generation, old.generation);
  EXPECT_NE(reused, old);
  EXPECT_TRUE(world.alive(reused));

  // Every operation through the stale handle fails and leaves the new entity alone.
  EXPECT_FALSE(world.alive(old));
  EXPECT_EQ(world.get<Health>(old), nullptr);
  EXPECT_FALSE(world.has<Health>(old));
  EXPECT_FALSE(world.add(old, Health{99}));
  EXPECT_FALSE(world.remove<Health>(old));
  EXPECT_FALSE(world.destroy(old));
  EXPECT_TRUE(world.alive(reused));
  EXPECT_EQ(world.get<Health>(reused), nullptr) << "the new entity does not inherit components";
}

TEST(Entity, DoubleDestroyFailsAndCountStaysRight) {
  World world;
  const Entity a = world.create();
  const Entity b = world.create();
  EXPECT_TRUE(world.destroy(a));
  EXPECT_FALSE(world.destroy(a));
  EXPECT_EQ(world.entity_count(), 1u);
  EXPECT_TRUE(world.alive(b));
}

TEST(Entity, GenerationsKeepGrowingOverManyReuses) {
  World world;
  Entity e = world.create();
  const uint32_t index = e.index;
  std::vector<Entity> history{e};
  for (int i = 0; i < 50; ++i) {
    world.destroy(e);
    e = world.create();
    ASSERT_EQ(e.index, index);
    history.push_back(e);
  }
  for (size_t i = 0; i + 1 < history.size(); ++i) EXPECT_FALSE(world.alive(history[i])) << i;
  EXPECT_TRUE(world.alive(history.back()));
}

}  // namespace

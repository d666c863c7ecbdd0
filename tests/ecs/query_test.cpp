// Queries over several component types, and structural changes while they run.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "deixis/ecs/world.hpp"

namespace {
using dx::ecs::Entity;
using dx::ecs::World;

struct A {
  int value = 0;
};
struct B {
  int value = 0;
};
struct C {
  int value = 0;
};

// 30 entities: A on all, B on even ones, C on multiples of 3.
struct Fixture {
  World world;
  std::vector<Entity> entities;
  Fixture() {
    for (int i = 0; i < 30; ++i) {
      const Entity e = world.create();
      entities.push_back(e);
      world.add(e, A{i});
      if (i % 2 == 0) world.add(e, B{i});
      if (i % 3 == 0) world.add(e, C{i});
    }
  }
};

TEST(Query, VisitsExactlyEntitiesWithAllTypes) {
  Fixture f;
  std::set<int> visited;
  f.world.each<A, B, C>([&](Entity e, A& a, B& b, C& c) {
    EXPECT_TRUE(f.world.alive(e));
    EXPECT_EQ(a.value, b.value);
    EXPECT_EQ(a.value, c.value);
    visited.insert(a.value);
  });
  EXPECT_EQ(visited, (std::set<int>{0, 6, 12, 18, 24}));
  EXPECT_EQ(f.world.count<A>(), 30u);
  EXPECT_EQ((f.world.count<A, B>()), 15u);
  EXPECT_EQ((f.world.count<B, C>()), 5u);
}

TEST(Query, WritesThroughReferences) {
  Fixture f;
  f.world.each<A, B>([](A& a, B& b) { b.value = a.value * 10; });
  EXPECT_EQ(f.world.get<B>(f.entities[4])->value, 40);
}

TEST(Query, MissingTypeVisitsNothing) {
  Fixture f;
  struct Unused {};
  int calls = 0;
  f.world.each<A, Unused>([&](A&, Unused&) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(Query, DestroyingCurrentAndLaterEntitiesDuringIterationIsSafe) {
  Fixture f;
  std::vector<int> visited;
  f.world.each<A>([&](Entity e, A& a) {
    visited.push_back(a.value);
    // Destroy this entity and the next one in creation order.
    f.world.destroy(e);
    if (a.value + 1 < 30) f.world.destroy(f.entities[a.value + 1]);
    EXPECT_FALSE(f.world.alive(e)) << "dead at once";
  });
  // Each visited entity destroyed its successor before the query reached it.
  for (size_t i = 1; i < visited.size(); ++i) EXPECT_GT(visited[i] - visited[i - 1], 1);
  EXPECT_EQ(f.world.entity_count(), 0u);
  EXPECT_EQ(f.world.component_count<A>(), 0u) << "storage freed when the query ended";
  EXPECT_EQ(f.world.component_count<B>(), 0u);
}

TEST(Query, RemovingComponentsDuringIterationIsDeferred) {
  Fixture f;
  int visited = 0;
  f.world.each<A, B>([&](Entity e, A&, B&) {
    ++visited;
    EXPECT_TRUE(f.world.remove<B>(e));
    EXPECT_TRUE(f.world.has<B>(e)) << "still visible until the query ends";
  });
  EXPECT_EQ(visited, 15) << "swap-and-pop must not skip entities under the query";
  EXPECT_EQ(f.world.component_count<B>(), 0u);
  EXPECT_EQ(f.world.count<A>(), 30u);
}

TEST(Query, AddingComponentsDuringIterationAppliesAfterwards) {
  Fixture f;
  int visited = 0;
  f.world.each<A>([&](Entity e, A& a) {
    ++visited;
    if (!f.world.has<B>(e)) f.world.add(e, B{-a.value});  // odd ones get B
    const Entity spawned = f.world.create();             // creating is fine too
    f.world.add(spawned, A{1000});
  });
  EXPECT_EQ(visited, 30) << "entities created during the query are not visited by it";
  EXPECT_EQ((f.world.count<A, B>()), 30u);
  EXPECT_EQ(f.world.get<B>(f.entities[3])->value, -3);
  EXPECT_EQ(f.world.count<A>(), 60u);
}

TEST(Query, DeferredAddToEntityDestroyedLaterIsDropped) {
  Fixture f;
  f.world.each<A>([&](Entity e, A&) {
    f.world.add(e, C{1});
    f.world.destroy(e);
  });
  EXPECT_EQ(f.world.component_count<C>(), 0u);
  EXPECT_EQ(f.world.entity_count(), 0u);
}

TEST(Query, NestedQueriesFlushOnlyAtTheOutermost) {
  Fixture f;
  int inner_total = 0;
  f.world.each<C>([&](Entity outer, C&) {
    f.world.each<B>([&](B&) { ++inner_total; });
    f.world.destroy(outer);
    EXPECT_TRUE(f.world.iterating());
  });
  EXPECT_FALSE(f.world.iterating());
  EXPECT_EQ(f.world.component_count<C>(), 0u);
  EXPECT_GT(inner_total, 0);
  // Outer query destroyed the multiples of 3, so B's 0, 6, 12, 18, 24 are gone too.
  EXPECT_EQ(f.world.component_count<B>(), 10u);
}

TEST(Query, ExceptionInQueryStillAppliesDeferredChanges) {
  Fixture f;
  EXPECT_THROW(f.world.each<A>([&](Entity e, A&) {
    f.world.destroy(e);
    throw std::runtime_error("stop");
  }),
               std::runtime_error);
  EXPECT_FALSE(f.world.iterating());
  EXPECT_EQ(f.world.component_count<A>(), 29u);
}

}  // namespace

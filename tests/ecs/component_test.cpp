// Typed component storage (one sparse set per type).
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <string>

#include "deixis/ecs/world.hpp"

namespace {
using dx::ecs::Entity;
using dx::ecs::World;

struct Position {
  float x = 0, y = 0, z = 0;
};
struct Name {
  std::string text;
};

TEST(Component, AddGetReplaceRemove) {
  World world;
  const Entity e = world.create();
  EXPECT_EQ(world.get<Position>(e), nullptr);
  ASSERT_TRUE(world.add(e, Position{1, 2, 3}));
  ASSERT_NE(world.get<Position>(e), nullptr);
  EXPECT_FLOAT_EQ(world.get<Position>(e)->y, 2);
  ASSERT_TRUE(world.add(e, Position{4, 5, 6}));  // replaces
  EXPECT_FLOAT_EQ(world.get<Position>(e)->x, 4);
  EXPECT_EQ(world.component_count<Position>(), 1u);
  EXPECT_TRUE(world.remove<Position>(e));
  EXPECT_FALSE(world.has<Position>(e));
  EXPECT_FALSE(world.remove<Position>(e));
  EXPECT_TRUE(world.alive(e));
}

TEST(Component, TypesAreIndependent) {
  World world;
  const Entity e = world.create();
  world.add(e, Position{1, 0, 0});
  world.add(e, Name{"hand"});
  world.remove<Position>(e);
  ASSERT_NE(world.get<Name>(e), nullptr);
  EXPECT_EQ(world.get<Name>(e)->text, "hand");
}

TEST(Component, DestroyRemovesAllComponents) {
  World world;
  const Entity e = world.create();
  const Entity keep = world.create();
  world.add(e, Position{});
  world.add(e, Name{"x"});
  world.add(keep, Name{"keep"});
  world.destroy(e);
  EXPECT_EQ(world.component_count<Position>(), 0u);
  EXPECT_EQ(world.component_count<Name>(), 1u);
  EXPECT_EQ(world.get<Name>(keep)->text, "keep");
}

// Random adds and removes against a std::map model: the swap-and-pop removal must keep every
// other entity's value attached to the right entity.
TEST(Component, RandomOperationsMatchAModel) {
  World world;
  std::vector<Entity> entities;
  for (int i = 0; i < 64; ++i) entities.push_back(world.create());
  std::map<uint64_t, int> model;
  std::mt19937 random(12345);
  for (int round = 0; round < 5000; ++round) {
    const Entity e = entities[random() % entities.size()];
    if (random() % 3 == 0) {
      EXPECT_EQ(world.remove<Position>(e), model.erase(e.id()) == 1);
    } else {
      const int value = static_cast<int>(random() % 1000);
      world.add(e, Position{float(value), 0, 0});
      model[e.id()] = value;
    }
  }
  EXPECT_EQ(world.component_count<Position>(), model.size());
  for (const Entity e : entities) {
    auto it = model.find(e.id());
    const Position* p = world.get<Position>(e);
    if (it == model.end()) {
      EXPECT_EQ(p, nullptr);
    } else {
      ASSERT_NE(p, nullptr);
      EXPECT_FLOAT_EQ(p->x, float(it->second));
    }
  }
}

TEST(SparseSet, RemoveMovesLastIntoHole) {
  dx::ecs::SparseSet<int> set;
  set.emplace(3, 30);
  set.emplace(7, 70);
  set.emplace(1, 10);
  ASSERT_TRUE(set.remove(3));
  EXPECT_FALSE(set.contains(3));
  ASSERT_EQ(set.size(), 2u);
  EXPECT_EQ(*set.get(7), 70);
  EXPECT_EQ(*set.get(1), 10);
  EXPECT_EQ(set.indices()[0], 1u);  // the last one moved to the front hole
  EXPECT_FALSE(set.remove(3));
  EXPECT_FALSE(set.contains(1000));
}

}  // namespace

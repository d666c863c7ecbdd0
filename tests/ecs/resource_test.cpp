// Singleton resources live in the World: typed, replaceable, and per world (no globals).
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "deixis/ecs/world.hpp"

namespace {
using dx::ecs::World;

struct Settings {
  std::string scenario;
  int quality = 1;
};
struct Counter {
  int n = 0;
};

TEST(Resource, SetGetReplaceRemove) {
  World world;
  EXPECT_EQ(world.resource<Settings>(), nullptr);
  Settings& settings = world.set_resource<Settings>(Settings{"default", 2});
  EXPECT_EQ(&settings, world.resource<Settings>());
  EXPECT_EQ(world.resource<Settings>()->quality, 2);
  world.resource<Settings>()->quality = 3;
  EXPECT_EQ(world.resource<Settings>()->quality, 3);
  world.set_resource<Settings>(Settings{"room", 1});
  EXPECT_EQ(world.resource<Settings>()->scenario, "room");
  EXPECT_TRUE(world.remove_resource<Settings>());
  EXPECT_FALSE(world.remove_resource<Settings>());
  EXPECT_EQ(world.resource<Settings>(), nullptr);
}

TEST(Resource, EachWorldHasItsOwn) {
  World a, b;
  a.set_resource<Counter>().n = 5;
  EXPECT_EQ(b.resource<Counter>(), nullptr);
  b.set_resource<Counter>().n = 9;
  EXPECT_EQ(a.resource<Counter>()->n, 5);
  const World& const_a = a;
  EXPECT_EQ(const_a.resource<Counter>()->n, 5);
}

TEST(Resource, MoveOnlyTypesAndDestructionWithWorld) {
  auto tracker = std::make_shared<int>(0);
  std::weak_ptr<int> watch = tracker;
  {
    World world;
    world.set_resource<std::unique_ptr<int>>(std::make_unique<int>(4));
    world.set_resource<std::shared_ptr<int>>(std::move(tracker));
    EXPECT_EQ(**world.resource<std::unique_ptr<int>>(), 4);
    EXPECT_FALSE(watch.expired());
  }
  EXPECT_TRUE(watch.expired()) << "resources are destroyed with their world";
}

}  // namespace

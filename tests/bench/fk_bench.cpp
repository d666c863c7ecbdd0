// Forward kinematics of a 60-joint skeleton (target: <= 2 us per pose).
#include <benchmark/benchmark.h>

#include <random>

#include "deixis/anim/fk.hpp"

namespace {

// A humanoid-shaped 60-joint tree: spine chain, two arms with five 3-joint fingers, two legs.
dx::Skeleton sixty_joints() {
  dx::Skeleton s;
  auto add = [&](const std::string& name, int parent, glm::vec3 offset) {
    s.joint_names.push_back(name);
    s.parents.push_back(parent);
    dx::Transform t;
    t.translation = offset;
    s.rest_local.push_back(t);
    return static_cast<int>(s.size()) - 1;
  };
  const int hips = add("hips", -1, {0, 1, 0});
  int spine = hips;
  for (int i = 0; i < 4; ++i) spine = add("spine" + std::to_string(i), spine, {0, 0.1f, 0});
  add("head", add("neck", spine, {0, 0.1f, 0}), {0, 0.1f, 0});
  for (int side = 0; side < 2; ++side) {
    const float x = side ? -1.0f : 1.0f;
    int arm = add("clavicle" + std::to_string(side), spine, {0.05f * x, 0, 0});
    arm = add("upper" + std::to_string(side), arm, {0.1f * x, 0, 0});
    arm = add("lower" + std::to_string(side), arm, {0.25f * x, 0, 0});
    const int hand = add("hand" + std::to_string(side), arm, {0.25f * x, 0, 0});
    for (int f = 0; f < 5; ++f) {
      int joint = hand;
      for (int k = 0; k < 3; ++k)
        joint = add("finger" + std::to_string(side) + std::to_string(f) + std::to_string(k), joint, {0.03f * x, 0, 0.01f * f});
    }
    int leg = add("thigh" + std::to_string(side), hips, {0.1f * x, 0, 0});
    leg = add("shin" + std::to_string(side), leg, {0, -0.45f, 0});
    add("foot" + std::to_string(side), leg, {0, -0.45f, 0});
  }
  while (s.size() < 60) add("extra" + std::to_string(s.size()), spine, {0, 0.01f, 0});
  return s;
}

void BM_LocalToModel60Joints(benchmark::State& state) {
  const dx::Skeleton skeleton = sixty_joints();
  std::mt19937 random(7);
  std::uniform_real_distribution<float> angle(-1.0f, 1.0f);
  std::vector<glm::quat> rotations(skeleton.size());
  for (auto& q : rotations) q = glm::angleAxis(angle(random), glm::normalize(glm::vec3(angle(random), angle(random), 1.0f)));
  std::vector<glm::mat4> model(skeleton.size());
  dx::LocalToModelJob job{&skeleton, rotations, glm::vec3(0, 1, 0), nullptr, model};
  for (auto _ : state) {
    job.Run();
    benchmark::DoNotOptimize(model.data());
    benchmark::ClobberMemory();
  }
  state.counters["joints"] = double(skeleton.size());
}
BENCHMARK(BM_LocalToModel60Joints);

}  // namespace

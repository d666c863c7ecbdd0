// Arm IK benchmarks: one closed-form solve (target: at most 1 us), with the limits checked and
// met, without limits, when the limits force a swivel search, and swivel extraction.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "../ik/arm_fixtures.hpp"
#include "arm_ik.hpp"

namespace {

struct IkFixture {
  dx::Skeleton skeleton = dx::test::make_humanoid();
  dx::ArmChain chain;
  dx::Pose reference = dx::Pose::rest(skeleton);
  std::vector<glm::vec3> goals;
  std::vector<glm::quat> rotations;
  std::vector<float> swivels;

  IkFixture() {
    chain = *dx::ArmChain::build(skeleton, {*skeleton.find("upperArm_R"), *skeleton.find("lowerArm_R"),
                                            *skeleton.find("hand_R")});
    // Goals from random postures within the default limits (the solve's ordinary case).
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> flex(10.0f, 140.0f);
    const glm::vec3 hinge(chain.hinge);
    while (goals.size() < 256) {
      std::vector<glm::quat> pose = reference.local_rotations;
      pose[chain.joints.shoulder] = dx::test::random_rotation(rng);
      pose[chain.joints.elbow] = glm::angleAxis(dx::radians(flex(rng)), hinge);
      pose[chain.joints.wrist] = dx::test::random_rotation(rng);
      if (dx::measure_arm_limits(chain, dx::ArmLimits::humanoid(), pose).violation_deg > 0.0f) continue;
      const dx::test::JointWorld w = dx::test::joint_world(skeleton, pose, reference.root_translation, chain.joints.wrist);
      goals.push_back(w.position);
      rotations.push_back(w.rotation);
      swivels.push_back(dx::extract_swivel(chain, pose, reference.root_translation));
    }
  }
};

const IkFixture& fixture() {
  static const IkFixture f;
  return f;
}

void run_solves(benchmark::State& state, const dx::ArmLimits& limits, bool perturb_swivel) {
  const IkFixture& f = fixture();
  dx::ArmIkOutput out;
  dx::ArmIkJob job;
  job.chain = &f.chain;
  job.limits = limits;
  job.local_rotations = f.reference.local_rotations;
  job.root_translation = f.reference.root_translation;
  job.output = &out;
  size_t i = 0, adjusted = 0;
  for (auto _ : state) {
    const size_t k = i++ & 255;
    job.goal_position = f.goals[k];
    job.goal_rotation = f.rotations[k];
    job.swivel = f.swivels[k] + (perturb_swivel ? 2.5f : 0.0f);
    job.Run();
    adjusted += out.swivel_adjusted;
    benchmark::DoNotOptimize(out);
  }
  state.counters["swivel_adjusted"] = benchmark::Counter(double(adjusted) / double(std::max<size_t>(i, 1)));
}

void BM_ArmIkSolve(benchmark::State& state) { run_solves(state, dx::ArmLimits::humanoid(), false); }
void BM_ArmIkSolveNoLimits(benchmark::State& state) { run_solves(state, dx::ArmLimits::unlimited(), false); }
// A swivel far from the goal posture's: most solves search the swivel circle for valid limits.
void BM_ArmIkSolveSwivelSearch(benchmark::State& state) { run_solves(state, dx::ArmLimits::humanoid(), true); }

void BM_ArmIkExtractSwivel(benchmark::State& state) {
  const IkFixture& f = fixture();
  for (auto _ : state)
    benchmark::DoNotOptimize(dx::extract_swivel(f.chain, f.reference.local_rotations, f.reference.root_translation));
}

BENCHMARK(BM_ArmIkSolve);
BENCHMARK(BM_ArmIkSolveNoLimits);
BENCHMARK(BM_ArmIkSolveSwivelSearch);
BENCHMARK(BM_ArmIkExtractSwivel);

}  // namespace

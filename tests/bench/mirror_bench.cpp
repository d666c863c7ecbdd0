// Mirroring benchmarks: a 90-frame motion of the 19-joint test humanoid, by the swap formula
// (symmetric frames) and by the rest-delta method (random rest rotations).
#include <benchmark/benchmark.h>

#include <random>

#include "../ik/arm_fixtures.hpp"
#include "motion_mirror.hpp"

namespace {

dx::Motion make_motion(const dx::Skeleton& skeleton) {
  std::mt19937 rng(1);
  dx::Motion motion;
  motion.name = "bench";
  motion.resize(90, skeleton.size());
  for (glm::quat& q : motion.rotations) q = dx::test::random_rotation(rng);
  return motion;
}

void run(benchmark::State& state, bool random_rest) {
  dx::test::HumanoidSpec spec;
  spec.random_rest = random_rest;
  const dx::Skeleton skeleton = dx::test::make_humanoid(spec);
  const dx::Motion motion = make_motion(skeleton);
  const dx::JointPairing pairing = *dx::pair_joints(skeleton);
  dx::MirrorOptions options;
  options.pairing = &pairing;
  for (auto _ : state) {
    dx::Result<dx::Motion> out = dx::mirror_motion(skeleton, motion, options);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations() * int64_t(motion.frame_count()));
}

void BM_MirrorMotionSwap90Frames(benchmark::State& state) { run(state, false); }
void BM_MirrorMotionRestDelta90Frames(benchmark::State& state) { run(state, true); }

BENCHMARK(BM_MirrorMotionSwap90Frames);
BENCHMARK(BM_MirrorMotionRestDelta90Frames);

}  // namespace

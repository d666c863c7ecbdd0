// The cost of the ABI: one blend.inverse solve on the default database cluster, directly
// through the library (dx::blend::solve on a prepared cluster), through the plugin host the
// way the app calls it (dx::ops::BlendClient: the cluster prepared once with blend.prepare,
// each call passes the handle), and through the host with the views only (args.cluster NULL:
// the plugin copies the views and prepares the cluster on every call, as before blend.inverse
// version 3). Same targets, same solver. Run from the project root:
//   build/bin/deixis_benchmarks --benchmark_filter=BlendInverse --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <random>

#include "deixis/inverse_blending/inverse_blending.hpp"
#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/ops/views.hpp"
#include "ik_solver.hpp"  // tests/blend: deixis_ik called as blend.inverse calls ik.arm

namespace {

struct OpsFixture {
  std::unique_ptr<dx::PluginHost> host;
  std::unique_ptr<dx::ops::ClusterSource> source;
  std::vector<const dx::Motion*> pointers;
  dx::blend::PreparedCluster prepared;
  dx::blend::SolveOptions options;
  std::vector<glm::vec3> targets;
  std::string error;

  OpsFixture() {
    dx::PluginHostOptions o;
    o.extra_paths = {DEIXIS_PLUGIN_DIR};
    o.use_environment = false;
    o.use_default_dir = false;
    host = std::make_unique<dx::PluginHost>(o);
    (void)host->load_all();
    auto s = dx::ops::load_cluster_source(*host, "bench", std::string(DEIXIS_SOURCE_DIR) + "/content/gestures/default.db", "point");
    if (!s) {
      error = s.error().message;
      return;
    }
    source = std::move(*s);
    const dx::ops::BlendArm& a = source->joints;
    dx::blend::ArmJoints arm{a.clavicle, a.upper_arm, a.forearm, a.hand, a.pointer_base, a.pointer_tip, a.head};
    arm.hand_axis = a.hand_axis;
    for (const dx::Motion& m : source->motions) pointers.push_back(&m);
    auto p = dx::blend::prepare_cluster(source->skeleton(), arm, pointers, source->stroke_frame(), source->tip_offset);
    if (!p) {
      error = p.error().message;
      return;
    }
    prepared = std::move(*p);
    options.units_per_metre = source->units_per_metre;
    options.tip_offset = source->tip_offset;
    // As BlendClient's default request: ik.arm with the humanoid limits (widened to the blend),
    // no turn (the targets are in front), gaze on. Without an IK solve() is an error return.
    options.ik = dx::blend::test::arm_ik(/*limits=*/true);
    options.turn.enabled = false;
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> az(-60.0f, 10.0f), el(-20.0f, 30.0f), dist(1.0f, 3.0f);
    while (targets.size() < 64) {
      const float a_ = glm::radians(az(rng)), e = glm::radians(el(rng));
      const glm::vec3 dir(std::sin(a_) * std::cos(e), std::sin(e), std::cos(a_) * std::cos(e));
      targets.push_back(source->shoulder_at_stroke + dist(rng) * source->units_per_metre * dir);
    }
    // The benchmark times real solves: refuse to run when one fails.
    auto r = dx::blend::solve(prepared, targets[0], options);
    if (!r) error = "direct solve: " + r.error().message;
    else if (r->status != dx::blend::SolveStatus::Ok) error = "direct solve: " + r->reason;
  }
};

const OpsFixture& fixture() {
  static const OpsFixture f;
  return f;
}

void BM_BlendInverseDirect(benchmark::State& state) {
  const OpsFixture& f = fixture();
  if (!f.error.empty()) return state.SkipWithError(f.error.c_str());
  size_t i = 0;
  for (auto _ : state) {
    auto r = dx::blend::solve(f.prepared, f.targets[i++ % f.targets.size()], f.options);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_BlendInverseDirect)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_BlendInverseThroughHost(benchmark::State& state) {
  const OpsFixture& f = fixture();
  if (!f.error.empty()) return state.SkipWithError(f.error.c_str());
  if (!f.host->find_operation("blend.inverse")) return state.SkipWithError("blend.inverse not loaded from " DEIXIS_PLUGIN_DIR);
  const dx::ops::BlendClient client(*f.host, "bench", *f.source);
  if (!client.prepared()) return state.SkipWithError(client.unprepared_reason().c_str());
  dx::ops::BlendRequest request;
  size_t i = 0;
  for (auto _ : state) {
    request.target = f.targets[i++ % f.targets.size()];
    auto r = client.solve(request);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_BlendInverseThroughHost)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

// The copy path: blend.inverse with the views and no prepared cluster, as BlendClient::solve
// passes them (same buffers and fields), only `cluster` left NULL.
void BM_BlendInverseThroughHostViews(benchmark::State& state) {
  const OpsFixture& f = fixture();
  if (!f.error.empty()) return state.SkipWithError(f.error.c_str());
  if (!f.host->find_operation("blend.inverse")) return state.SkipWithError("blend.inverse not loaded from " DEIXIS_PLUGIN_DIR);
  const dx::ops::SkeletonData skeleton(f.source->skeleton());
  const dx::ops::MotionSet motions(f.source->motions);
  const dx::ops::BlendArm& a = f.source->joints;
  dx_blend_inverse_args args{};
  args.struct_size = sizeof(args);
  args.skeleton = skeleton.view();
  args.example_count = uint32_t(motions.views.size());
  args.examples = motions.views.data();
  args.stroke_frame = uint32_t(f.source->stroke_frame());
  args.clavicle = a.clavicle;
  args.upper_arm = a.upper_arm;
  args.forearm = a.forearm;
  args.hand = a.hand;
  args.pointer_base = a.pointer_base;
  args.pointer_tip = a.pointer_tip;
  args.head = a.head;
  args.hand_axis = dx::ops::to_dx(a.hand_axis);
  args.units_per_metre = f.source->units_per_metre;
  args.tip_offset = f.source->tip_offset;
  args.cone_half_angle_deg = 45.0f;
  args.max_iterations = 8;
  const size_t frames = f.source->cluster.frame_count, joints = f.source->skeleton().size();
  size_t i = 0;
  for (auto _ : state) {
    dx::ops::MotionBuffer motion(frames, joints);
    std::vector<float> weights(motions.views.size());
    std::vector<dx_blend_iteration> history(8);
    dx_blend_inverse_results results{};
    results.struct_size = sizeof(results);
    results.motion = motion.buffer();
    results.weights = weights.data();
    results.history = history.data();
    results.history_capacity = uint32_t(history.size());
    args.target = dx::ops::to_dx(f.targets[i++ % f.targets.size()]);
    auto s = f.host->invoke("blend.inverse", &args, &results);
    benchmark::DoNotOptimize(s);
    auto m = motion.to_motion("point");
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_BlendInverseThroughHostViews)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

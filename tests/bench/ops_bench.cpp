// The cost of the ABI: one blend.inverse solve on the default database cluster, directly
// through the library (dx::blend::solve on a prepared cluster) and through the plugin host
// (dx::ops::BlendClient -> PluginHost::invoke -> the plugin converts the views, prepares the
// cluster and solves). Same targets, same solver. Run from the project root.
#include <benchmark/benchmark.h>

#include <random>

#include "deixis/inverse_blending/inverse_blending.hpp"
#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"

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
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> az(-60.0f, 10.0f), el(-20.0f, 30.0f), dist(1.0f, 3.0f);
    while (targets.size() < 64) {
      const float a_ = glm::radians(az(rng)), e = glm::radians(el(rng));
      const glm::vec3 dir(std::sin(a_) * std::cos(e), std::sin(e), std::cos(a_) * std::cos(e));
      targets.push_back(source->shoulder_at_stroke + dist(rng) * source->units_per_metre * dir);
    }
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
  dx::ops::BlendRequest request;
  size_t i = 0;
  for (auto _ : state) {
    request.target = f.targets[i++ % f.targets.size()];
    auto r = client.solve(request);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_BlendInverseThroughHost)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

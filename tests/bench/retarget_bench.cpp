// Retargeting the default database's 24-example pointing cluster to another character through
// the plugin host, as `deixis point --character` and `deixis run` do (dx::ops: role mapping of
// both skeletons, marshalling, motion.retarget, the stroke metadata found again on the
// character), and a second request for the same pair answered by the cache. The character is
// the trainer with long legs, short arms, an A-pose rest and every joint frame turned. Run from
// the project root (the target of docs/retargeting.md: under 50 ms):
//   build/bin/deixis_benchmarks --benchmark_filter=Retarget
#include <benchmark/benchmark.h>

#include "deixis/gesture/database.hpp"
#include "deixis/ops/retarget.hpp"
#include "retarget/test_characters.hpp"

namespace {

struct RetargetFixture {
  std::unique_ptr<dx::PluginHost> host;
  dx::GestureCluster cluster;
  dx::ops::RetargetCharacter character;
  std::string error;

  RetargetFixture() {
    dx::PluginHostOptions o;
    o.extra_paths = {DEIXIS_PLUGIN_DIR};
    o.use_environment = false;
    o.use_default_dir = false;
    host = std::make_unique<dx::PluginHost>(o);
    (void)host->load_all();
    if (!host->find_operation("motion.retarget")) {
      error = "no plugin provides motion.retarget (DEIXIS_BUILD_PLUGINS=OFF?)";
      return;
    }
    auto db = dx::GestureDatabase::open(std::string(DEIXIS_SOURCE_DIR) + "/content/gestures/default.db",
                                        dx::DbOpenMode::kReadOnly);
    auto c = db ? db->load_cluster("point") : dx::Result<dx::GestureCluster>(db.error());
    if (!c) {
      error = c.error().message;
      return;
    }
    cluster = std::move(*c);
    character.file = "bench character";
    character.skeleton = dx::test::load_trainer().skeleton;
    dx::test::reproportion(character.skeleton, 1.2f);
    dx::test::a_pose(character.skeleton);
    dx::test::rotate_joint_frames(character.skeleton);
  }
};

RetargetFixture& fixture() {
  static RetargetFixture f;
  return f;
}

void BM_RetargetCluster24Examples(benchmark::State& state) {
  RetargetFixture& f = fixture();
  if (!f.error.empty()) return state.SkipWithError(f.error.c_str());
  for (auto _ : state) {
    auto out = dx::ops::retarget_cluster(*f.host, "bench", f.cluster, f.character);
    if (!out) return state.SkipWithError(out.error().message.c_str());
    benchmark::DoNotOptimize(out->examples.data());
  }
  state.counters["examples"] = double(f.cluster.examples.size());
  state.counters["frames"] = double(f.cluster.frame_count);
}
BENCHMARK(BM_RetargetCluster24Examples)->Unit(benchmark::kMillisecond);

// The second and later requests for one cluster and character: the content hash and a lookup.
void BM_RetargetClusterCached(benchmark::State& state) {
  RetargetFixture& f = fixture();
  if (!f.error.empty()) return state.SkipWithError(f.error.c_str());
  dx::ops::RetargetedClusters cache;
  if (auto first = cache.get(*f.host, "bench", f.cluster, f.character); !first)
    return state.SkipWithError(first.error().message.c_str());
  for (auto _ : state) benchmark::DoNotOptimize(cache.get(*f.host, "bench", f.cluster, f.character));
  state.counters["retargets"] = double(cache.retarget_count());
}
BENCHMARK(BM_RetargetClusterCached)->Unit(benchmark::kMillisecond);

}  // namespace

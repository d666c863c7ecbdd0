// The stream test through the command line: the shared Bandai captures (five
// raise-ups, three waves as distractors) joined with rest and transitions (`deixis convert
// --join`), played by the simulated vest with 1 deg noise, demonstrated with --auto create:
// every raise-up becomes one example, every wave is rejected with its reason, and `eval loo`
// on the demonstrated cluster is compared with importing the clips directly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "support/command.hpp"
#include "support/plugins.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;
using test::run_deixis;

// One folder per process: ctest runs each test in its own process, in parallel.
const fs::path kDir = fs::temp_directory_path() / ("deixis_demonstrate_loo_test_" + std::to_string(getpid()));
const fs::path kBandai = fs::path(DEIXIS_SHARED_DATA_DIR) / "bvh" / "bandai";

std::string clip(const char* kind, int n) {
  return "'" + (kBandai / ("dataset-2_" + std::string(kind) + "_normal_00" + std::to_string(n) + ".bvh")).string() + "'";
}

// Median rms (degrees) of every eval loo method on the cluster "raise" of `db`.
std::map<std::string, double> loo_medians(const fs::path& db) {
  const auto r = run_deixis("eval loo --db '" + db.string() + "' --cluster raise --json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output, nullptr, false);
  std::map<std::string, double> medians;
  if (!j.is_object() || !j.contains("methods")) return medians;
  for (const auto& [method, scores] : j["methods"].items()) medians[method] = scores["rms_deg"]["median"].get<double>();
  return medians;
}

TEST(DemonstrateStream, RaiseUpsBecomeExamplesWavesAreRejectedAndLooMatchesImport) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  if (!fs::exists(kBandai)) GTEST_SKIP() << "shared Bandai captures not found at " << kBandai;
  fs::remove_all(kDir);
  fs::create_directories(kDir);
  const std::string raise = "raise-up-right-hand", wave = "wave-right-hand";
  const std::string order = clip(raise.c_str(), 1) + " " + clip(wave.c_str(), 1) + " " + clip(raise.c_str(), 2) + " " +
                            clip(wave.c_str(), 2) + " " + clip(raise.c_str(), 3) + " " + clip(wave.c_str(), 3) + " " +
                            clip(raise.c_str(), 4) + " " + clip(raise.c_str(), 5);
  const fs::path stream = kDir / "stream.bvh";
  auto r = run_deixis("convert --join " + order + " --rest 2 --transition 1 --out '" + stream.string() + "'", true);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const fs::path demo_db = kDir / "demonstrated.db";
  r = run_deixis("demonstrate --device \"sim_device motion=" + stream.string() +
                 " clock=virtual noise_deg=1 seed=7 settle_s=3\" --character '" + stream.string() + "' --db '" +
                 demo_db.string() + "' --cluster raise --auto create --seconds 75 --clock virtual --countdown 0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto out = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_TRUE(out.is_object()) << r.output;
  int created = 0, two_strokes = 0;
  for (const auto& s : out["segments"]) {
    created += s["action"] == "create";
    two_strokes += !s["accepted"].get<bool>() && s["reason"].get<std::string>().rfind("two strokes", 0) == 0;
  }
  EXPECT_EQ(created, 5) << out["segments"].dump(1);
  EXPECT_EQ(two_strokes, 3) << "each wave is rejected as two strokes\n" << out["segments"].dump(1);
  EXPECT_EQ(out["examples_after"], 5);

  const fs::path direct_db = kDir / "direct.db";
  r = run_deixis("db import --db '" + direct_db.string() + "' --cluster raise " + clip(raise.c_str(), 1) + " " +
                     clip(raise.c_str(), 2) + " " + clip(raise.c_str(), 3) + " " + clip(raise.c_str(), 4) + " " +
                     clip(raise.c_str(), 5), true);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto direct = loo_medians(direct_db), demonstrated = loo_medians(demo_db);
  ASSERT_EQ(direct.size(), 5u);
  ASSERT_EQ(demonstrated.size(), 5u);
  for (const auto& [method, imported] : direct) {
    RecordProperty("loo_direct_" + method + "_rms_deg", std::to_string(imported));
    RecordProperty("loo_demonstrated_" + method + "_rms_deg", std::to_string(demonstrated.at(method)));
    std::printf("eval loo %-17s median rms: imported %.3f deg, demonstrated %.3f deg\n", method.c_str(), imported,
                demonstrated.at(method));
  }
  // The "within 0.5 deg", for the solver the trainer uses. Since the stroke moves
  // continuously with a plateau's length (DetectStrokeJob), 004's flat plateau no longer puts
  // the capture's stroke at the plateau's end and the demonstrated one at its start; with 1 deg
  // of sensor noise inverse_blending's median is within 0.43 deg of the import for seeds 1-5
  // and 7 (docs/demonstration.md). The baselines move more with the noise (nearest_ik, one
  // example, changes its pick) and are printed only.
  EXPECT_NEAR(demonstrated.at("inverse_blending"), direct.at("inverse_blending"), 0.5);
}

}  // namespace
}  // namespace dx

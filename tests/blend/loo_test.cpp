// Leave-one-out evaluation: on a synthetic cluster, and on the Bandai motion capture
// (raise-up-right-hand, no fingers: takes 013-025, the report set, for the comparison of the
// methods, 001-005 elsewhere) imported through the gesture database, in metres and in
// centimetres; and the operation blend.loo through the plugin host against the library's own results.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "deixis/asset/bvh_import.hpp"
#include "deixis/gesture/database.hpp"
#include "deixis/inverse_blending/evaluation.hpp"
#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/ops/summary.hpp"
#include "ik_solver.hpp"
#include "synthetic.hpp"

namespace dx::blend {
namespace {

using ops::ClusterSource;
using ops::summarize;

// A host with the built plugins (blend.loo, motion.mirror, ik.arm) and nothing else.
std::unique_ptr<PluginHost> built_plugins() {
  PluginHostOptions options;
  options.extra_paths = {DEIXIS_PLUGIN_DIR};
  options.use_environment = false;
  options.use_default_dir = false;
  auto host = std::make_unique<PluginHost>(options);
  EXPECT_TRUE(host->load_all().ok());
  return host;
}

ArmJoints library_arm(const ops::BlendArm& a) {
  ArmJoints arm{a.clavicle, a.upper_arm, a.forearm, a.hand, a.pointer_base, a.pointer_tip, a.head};
  arm.hand_axis = a.hand_axis;
  return arm;
}

TEST(LeaveOneOut, EveryMethodScoresEveryExample) {
  const auto data = test::make_cluster(8);
  LeaveOneOutJob job;
  job.skeleton = &data.skeleton;
  job.arm = data.arm;
  job.motions = data.pointers();
  job.stroke_frame = data.stroke_frame;
  job.compare_joints = {test::kClavicle, test::kUpperArm, test::kForearm, test::kHand, test::kSpine, test::kChest,
                        test::kNeck, test::kHead};
  job.distance = 2.0f;
  job.options = test::with_ik();
  std::map<std::string, MethodScores> scores;
  job.out = &scores;
  ASSERT_TRUE(job.Run().ok());
  for (const char* method : kLooMethods) {
    ASSERT_EQ(scores[method].rms_deg.size(), 8u) << method;
    for (double v : scores[method].rms_deg) EXPECT_TRUE(std::isfinite(v) && v >= 0.0);
  }
  // The IK methods point exactly; coordinate search (no IK) only as well as a blend can.
  EXPECT_LT(summarize(scores["inverse_blending"].final_error_mm).max, 0.1);
  EXPECT_LT(summarize(scores["nearest_ik"].final_error_mm).max, 0.1);
  EXPECT_GT(summarize(scores["coordinate_search"].final_error_mm).median,
            summarize(scores["inverse_blending"].final_error_mm).median);
}

TEST(LeaveOneOut, RmsOfAMotionWithItselfIsZeroAndGrowsWithAnOffset) {
  const auto data = test::make_cluster(1);
  Motion turned = data.motions[0];
  for (size_t f = 0; f < turned.frame_count(); ++f)
    turned.frame_rotations(f)[test::kHand] = turned.frame_rotations(f)[test::kHand] * glm::angleAxis(radians(10.0f), glm::vec3(1, 0, 0));
  const int joints[] = {test::kHand, test::kUpperArm};
  EXPECT_NEAR(rms_deg(data.motions[0], data.motions[0], joints), 0.0, 1e-3);
  // One of two joints off by 10 degrees everywhere: RMS = sqrt(100 / 2).
  EXPECT_NEAR(rms_deg(data.motions[0], turned, joints), std::sqrt(50.0), 1e-2);
  EXPECT_NEAR(frame_rms_deg(data.motions[0], turned, joints, 30), std::sqrt(50.0), 1e-2);
}

TEST(LeaveOneOut, JerkOfASteadyTurnIsZeroAndGrowsWithAWobble) {
  const auto data = test::make_cluster(1);
  Motion steady = data.motions[0];
  for (size_t f = 0; f < steady.frame_count(); ++f)  // constant angular velocity: no jerk
    steady.frame_rotations(f)[test::kHand] = glm::angleAxis(radians(0.5f * float(f)), glm::vec3(0, 0, 1));
  const int joints[] = {test::kHand};
  const double wobble_jerk = radians(2.0) * 0.125 * std::pow(double(steady.frame_rate), 3.0) / std::sqrt(2.0);
  EXPECT_LT(jerk_rms(steady, joints), 1e-4 * wobble_jerk);  // float rounding, amplified by fps^3
  Motion wobble = steady;
  for (size_t f = 0; f < wobble.frame_count(); ++f)
    wobble.frame_rotations(f)[test::kHand] =
        wobble.frame_rotations(f)[test::kHand] * glm::angleAxis(radians(2.0f * std::sin(0.5f * float(f))), glm::vec3(1, 0, 0));
  // A 2-degree wobble at 0.5 rad/frame: jerk amplitude 2 deg x 0.5^3 x fps^3, RMS / sqrt(2).
  const double fps = wobble.frame_rate;
  EXPECT_NEAR(jerk_rms(wobble, joints), radians(2.0) * 0.125 * fps * fps * fps / std::sqrt(2.0),
              0.1 * radians(2.0) * 0.125 * fps * fps * fps);
}

// Takes first..last of raise-up-right-hand (001-005 by default); 013-025 are the report set the
// solver's defaults were not tuned on (docs/inverse_blending.md).
std::vector<std::string> bandai_files(int first = 1, int last = 5) {
  const std::filesystem::path dir = std::filesystem::path(DEIXIS_SHARED_DATA_DIR) / "bvh" / "bandai";
  std::vector<std::string> files;
  for (int i = first; i <= last; ++i) {
    const auto p = dir / fmt::format("dataset-2_raise-up-right-hand_normal_{:03d}.bvh", i);
    if (std::filesystem::exists(p)) files.push_back(p.string());
  }
  return files;
}

// Imports the Bandai files into a fresh database with the BVH scale given (0.01: metres,
// 1: centimetres) and returns the cluster ready for the solver.
// `arm`: the arm the takes were demonstrated with; `use_arm` the arm to evaluate (the other: mirrored).
std::unique_ptr<ClusterSource> import_bandai(float scale, const std::string& db_name,
                                            const std::vector<std::string>& files = bandai_files(),
                                            Arm arm = Arm::kRight, std::optional<Arm> use_arm = std::nullopt) {
  const auto db_path = std::filesystem::path(DEIXIS_TEST_BINARY_DIR) / db_name;
  std::filesystem::remove(db_path);
  auto db = GestureDatabase::open(db_path.string(), DbOpenMode::kCreate);
  EXPECT_TRUE(db.ok()) << (db.ok() ? "" : db.error().message);
  if (!db) return nullptr;
  for (const std::string& file : files) {
    BvhImportOptions options;
    options.scale = scale;
    auto bvh = load_bvh(file, options);
    EXPECT_TRUE(bvh.ok()) << (bvh.ok() ? "" : bvh.error().message);
    if (!bvh) return nullptr;
    ExampleInput input;
    input.cluster = "raise";
    input.arm = arm;
    input.name = std::filesystem::path(file).stem().string();
    input.skeleton_name = "bandai";
    input.skeleton = &bvh->skeleton;
    input.motion = &bvh->motion;
    auto added = db->add_example(input);
    EXPECT_TRUE(added.ok()) << (added.ok() ? "" : added.error().message);
    if (!added) return nullptr;
  }
  auto cluster = db->load_cluster("raise");
  EXPECT_TRUE(cluster.ok()) << (cluster.ok() ? "" : cluster.error().message);
  if (!cluster) return nullptr;
  auto source = ops::make_cluster_source(*built_plugins(), "test", std::move(*cluster), use_arm);
  EXPECT_TRUE(source.ok()) << (source.ok() ? "" : source.error().message);
  return source ? std::move(*source) : nullptr;
}

std::map<std::string, MethodScores> run_loo(const ClusterSource& s) {
  LeaveOneOutJob job;
  job.skeleton = &s.cluster.skeleton;
  job.arm = library_arm(s.joints);
  for (const Motion& m : s.motions) job.motions.push_back(&m);
  job.stroke_frame = s.cluster.stroke_frame;
  job.compare_joints = s.compare_joints;
  job.distance = 2.0f * s.units_per_metre;
  job.options = test::with_ik();
  job.options.ik = test::arm_ik(/*limits=*/true);  // as blend.loo by default: ik.arm with the humanoid limits
  job.options.units_per_metre = s.units_per_metre;
  job.options.tip_offset = s.tip_offset;
  std::map<std::string, MethodScores> scores;
  job.out = &scores;
  const Status st = job.Run();
  EXPECT_TRUE(st.ok()) << st.message();
  return scores;
}

TEST(LeaveOneOutBandai, InverseBlendingBeatsIkOnlyAndNearestIk) {
  // The report set (takes 013-025): the solver's defaults were tuned on 001-012 only.
  const std::vector<std::string> report = bandai_files(13, 25);
  if (report.size() < 13) GTEST_SKIP() << "Bandai takes 013-025 not found under " << DEIXIS_SHARED_DATA_DIR << "/bvh/bandai";
  const auto source = import_bandai(0.01f, "blend_loo_m.db", report);
  ASSERT_TRUE(source);
  EXPECT_LT(source->joints.pointer_base, 0) << "no fingers";
  EXPECT_EQ(source->units_per_metre, 1.0f);
  EXPECT_GE(source->compare_joints.size(), 6u);
  auto scores = run_loo(*source);
  const double ib = summarize(scores["inverse_blending"].rms_deg).median;
  const double ik_only = summarize(scores["ik_only"].rms_deg).median;
  const double nearest = summarize(scores["nearest_ik"].rms_deg).median;
  std::printf("rms_deg medians: inverse_blending %.3f, ik_only %.3f, nearest_ik %.3f, knn_ik %.3f, coordinate_search %.3f\n",
              ib, ik_only, nearest, summarize(scores["knn_ik"].rms_deg).median,
              summarize(scores["coordinate_search"].rms_deg).median);
  EXPECT_LT(ib, ik_only);
  EXPECT_LT(ib, nearest);
  EXPECT_LT(summarize(scores["inverse_blending"].final_error_mm).max, 0.5);
  // The blend itself points, so the final IK turns the arm less than for the mean or the nearest.
  const double correction = summarize(scores["inverse_blending"].max_correction_deg).median;
  EXPECT_LT(correction, summarize(scores["ik_only"].max_correction_deg).median);
  EXPECT_LT(correction, summarize(scores["nearest_ik"].max_correction_deg).median);
  EXPECT_EQ(scores["inverse_blending"].failed_in_coverage, 0);
  for (double j : scores["inverse_blending"].jerk_ratio) EXPECT_TRUE(j > 0.0 && j < 3.0) << j;
}

TEST(LeaveOneOutBandai, CentimetresGiveTheSameAnglesAndMillimetres) {
  if (bandai_files().size() < 5) GTEST_SKIP() << "Bandai BVH files not found under " << DEIXIS_SHARED_DATA_DIR << "/bvh/bandai";
  const auto metres = import_bandai(0.01f, "blend_loo_m2.db");
  const auto centimetres = import_bandai(1.0f, "blend_loo_cm.db");
  ASSERT_TRUE(metres && centimetres);
  EXPECT_EQ(centimetres->units_per_metre, 100.0f);
  auto m = run_loo(*metres);
  auto cm = run_loo(*centimetres);
  for (const char* method : kLooMethods) {
    EXPECT_NEAR(summarize(m[method].rms_deg).median, summarize(cm[method].rms_deg).median, 0.05) << method;
    EXPECT_NEAR(summarize(m[method].final_error_mm).median, summarize(cm[method].final_error_mm).median,
                0.05 + 1e-3 * summarize(m[method].final_error_mm).median)
        << method;
  }
}

// The five raise-up-left-hand takes mirrored onto the right arm (motion.mirror through the host,
// as `eval loo --arm right` does) score as they do unmirrored: mirroring is exact, so every
// method's error is the same. (Session 7: 52-62 deg for every method, the neck's twist jumping.)
TEST(LeaveOneOutBandai, MirroredLeftTakesScoreAsTheUnmirrored) {
  const std::filesystem::path dir = std::filesystem::path(DEIXIS_SHARED_DATA_DIR) / "bvh" / "bandai";
  std::vector<std::string> files;
  for (int i = 1; i <= 5; ++i) {
    const auto p = dir / fmt::format("dataset-2_raise-up-left-hand_normal_{:03d}.bvh", i);
    if (std::filesystem::exists(p)) files.push_back(p.string());
  }
  if (files.size() < 5) GTEST_SKIP() << "Bandai raise-up-left-hand takes not found under " << dir;
  const auto left = import_bandai(0.01f, "blend_loo_left.db", files, Arm::kLeft);
  const auto mirrored = import_bandai(0.01f, "blend_loo_left_m.db", files, Arm::kLeft, Arm::kRight);
  ASSERT_TRUE(left && mirrored);
  ASSERT_TRUE(mirrored->mirrored);
  // Each mirrored take's stroke direction is the X-reflection of the original's.
  std::vector<const Motion*> a, b;
  for (size_t i = 0; i < left->motions.size(); ++i) a.push_back(&left->motions[i]), b.push_back(&mirrored->motions[i]);
  auto pa = prepare_cluster(left->cluster.skeleton, library_arm(left->joints), a, left->cluster.stroke_frame, left->tip_offset);
  auto pb = prepare_cluster(mirrored->cluster.skeleton, library_arm(mirrored->joints), b, mirrored->cluster.stroke_frame,
                            mirrored->tip_offset);
  ASSERT_TRUE(pa.ok() && pb.ok());
  for (size_t i = 0; i < a.size(); ++i) {
    const glm::vec3 d = pa->stroke_ray[i].direction, reflected(-d.x, d.y, d.z);
    const glm::vec3 e = pb->stroke_ray[i].direction;
    EXPECT_GT(glm::dot(reflected, e), 0.0f) << "take " << i;
    EXPECT_LT(degrees(std::asin(std::min(glm::length(glm::cross(reflected, e)), 1.0f))), 0.01f) << "take " << i;
  }
  auto original = run_loo(*left);
  auto scores = run_loo(*mirrored);
  for (const char* method : kLooMethods) {
    const double o = summarize(original[method].rms_deg).median, m = summarize(scores[method].rms_deg).median;
    std::printf("  %-18s rms_deg median: left %.3f, mirrored to the right arm %.3f\n", method, o, m);
    EXPECT_LT(m, 10.0) << method;
    EXPECT_NEAR(m, o, 0.05) << method;
  }
}

// The synthetic cluster as the host-side source blend.loo takes.
std::unique_ptr<ClusterSource> synthetic_source(const test::SyntheticCluster& data) {
  auto s = std::make_unique<ClusterSource>();
  s->cluster.skeleton = data.skeleton;
  s->cluster.stroke_frame = data.stroke_frame;
  s->cluster.frame_count = data.motions[0].frame_count();
  s->motions = data.motions;
  const ArmJoints& a = data.arm;
  s->joints = {a.clavicle, a.upper_arm, a.forearm, a.hand, a.pointer_base, a.pointer_tip, a.head, a.hand_axis};
  s->compare_joints = {test::kClavicle, test::kUpperArm, test::kForearm, test::kHand, test::kSpine, test::kHead};
  return s;
}

void expect_same_scores(const std::vector<ops::LooScores>& abi, std::map<std::string, MethodScores>& direct) {
  ASSERT_EQ(abi.size(), std::size(kLooMethods));
  for (size_t m = 0; m < abi.size(); ++m) {
    const ops::LooScores& a = abi[m];
    EXPECT_EQ(a.method, kLooMethods[m]);
    const MethodScores& d = direct[a.method];
    ASSERT_EQ(a.rms_deg.size(), d.rms_deg.size()) << a.method;
    for (size_t k = 0; k < a.rms_deg.size(); ++k) {
      EXPECT_NEAR(a.rms_deg[k], d.rms_deg[k], 1e-4 + 1e-5 * d.rms_deg[k]) << a.method << " example " << k;
      EXPECT_NEAR(a.stroke_rms_deg[k], d.stroke_rms_deg[k], 1e-4 + 1e-5 * d.stroke_rms_deg[k]) << a.method;
      // Final errors are float rounding (~1e-3 mm at metre scale, a float ulp is 1.2e-4 mm); the
      // plugin's ik.arm and the test's deixis_ik build their skeleton copies differently.
      EXPECT_NEAR(a.final_error_mm[k], d.final_error_mm[k], 2e-3 + 1e-5 * d.final_error_mm[k]) << a.method;
    }
    EXPECT_EQ(a.not_ok, d.failed) << a.method;
    ASSERT_EQ(a.max_correction_deg.size(), d.max_correction_deg.size()) << a.method;
    for (size_t k = 0; k < a.max_correction_deg.size(); ++k) {
      EXPECT_NEAR(a.max_correction_deg[k], d.max_correction_deg[k], 1e-3 + 1e-4 * d.max_correction_deg[k]) << a.method;
      EXPECT_NEAR(a.jerk_ratio[k], d.jerk_ratio[k], 1e-4 + 1e-4 * d.jerk_ratio[k]) << a.method;
    }
    EXPECT_EQ(a.not_ok_in_coverage, d.failed_in_coverage) << a.method;
  }
}

TEST(LeaveOneOutOperation, MatchesTheLibraryOnASyntheticCluster) {
  const auto data = test::make_cluster(6);
  const auto source = synthetic_source(data);
  auto direct = run_loo(*source);
  const auto host = built_plugins();
  auto abi = ops::run_loo(*host, "test", *source, {2.0f, ops::IkChoice::Builtin});
  ASSERT_TRUE(abi.ok()) << abi.error().message;
  expect_same_scores(*abi, direct);
}

TEST(LeaveOneOutOperation, MatchesTheLibraryOnBandai) {
  if (bandai_files().size() < 5) GTEST_SKIP() << "Bandai BVH files not found under " << DEIXIS_SHARED_DATA_DIR << "/bvh/bandai";
  const auto source = import_bandai(0.01f, "blend_loo_abi.db");
  ASSERT_TRUE(source);
  auto direct = run_loo(*source);
  const auto host = built_plugins();
  auto abi = ops::run_loo(*host, "test", *source, {2.0f * source->units_per_metre, ops::IkChoice::Builtin});
  ASSERT_TRUE(abi.ok()) << abi.error().message;
  expect_same_scores(*abi, direct);
}

TEST(LeaveOneOutOperation, MissingOperationNamesTheCommandAndTheSearchPath) {
  const auto data = test::make_cluster(4);
  const auto source = synthetic_source(data);
  PluginHostOptions options;
  options.extra_paths = {DEIXIS_TEST_BINARY_DIR};
  options.use_environment = false;
  options.use_default_dir = false;
  PluginHost empty(options);
  auto r = ops::run_loo(empty, "eval loo", *source, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, std::string("eval loo needs the operation 'blend.loo'; no plugin on the search path "
                                           "provides it (searched: ") + DEIXIS_TEST_BINARY_DIR + ")");
}

}  // namespace
}  // namespace dx::blend

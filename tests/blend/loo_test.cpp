// Leave-one-out evaluation: on a synthetic cluster, and on the Bandai motion capture
// (raise-up-right-hand, 5 examples, no fingers) imported through the gesture database, in
// metres and in centimetres.
#include <gtest/gtest.h>

#include <filesystem>

#include "deixis/asset/bvh_import.hpp"
#include "deixis/gesture/database.hpp"
#include "deixis/inverse_blending/cluster_source.hpp"
#include "deixis/inverse_blending/evaluation.hpp"
#include "synthetic.hpp"

namespace dx::blend {
namespace {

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

std::vector<std::string> bandai_files() {
  const std::filesystem::path dir = std::filesystem::path(DEIXIS_SHARED_DATA_DIR) / "bvh" / "bandai";
  std::vector<std::string> files;
  for (int i = 1; i <= 5; ++i) {
    const auto p = dir / ("dataset-2_raise-up-right-hand_normal_00" + std::to_string(i) + ".bvh");
    if (std::filesystem::exists(p)) files.push_back(p.string());
  }
  return files;
}

// Imports the Bandai files into a fresh database with the BVH scale given (0.01: metres,
// 1: centimetres) and returns the cluster ready for the solver.
std::unique_ptr<ClusterSource> import_bandai(float scale, const std::string& db_name) {
  const auto db_path = std::filesystem::path(DEIXIS_TEST_BINARY_DIR) / db_name;
  std::filesystem::remove(db_path);
  auto db = GestureDatabase::open(db_path.string(), DbOpenMode::kCreate);
  EXPECT_TRUE(db.ok()) << (db.ok() ? "" : db.error().message);
  if (!db) return nullptr;
  for (const std::string& file : bandai_files()) {
    BvhImportOptions options;
    options.scale = scale;
    auto bvh = load_bvh(file, options);
    EXPECT_TRUE(bvh.ok()) << (bvh.ok() ? "" : bvh.error().message);
    if (!bvh) return nullptr;
    ExampleInput input;
    input.cluster = "raise";
    input.arm = Arm::kRight;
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
  auto source = make_cluster_source(std::move(*cluster));
  EXPECT_TRUE(source.ok()) << (source.ok() ? "" : source.error().message);
  return source ? std::move(*source) : nullptr;
}

std::map<std::string, MethodScores> run_loo(const ClusterSource& s) {
  LeaveOneOutJob job;
  job.skeleton = &s.cluster.skeleton;
  job.arm = s.joints;
  job.motions = s.motion_pointers();
  job.stroke_frame = s.cluster.stroke_frame;
  job.compare_joints = s.compare_joints;
  job.distance = 2.0f * s.units_per_metre;
  job.options.units_per_metre = s.units_per_metre;
  job.options.tip_offset = s.tip_offset;
  std::map<std::string, MethodScores> scores;
  job.out = &scores;
  const Status st = job.Run();
  EXPECT_TRUE(st.ok()) << st.message();
  return scores;
}

TEST(LeaveOneOutBandai, InverseBlendingBeatsIkOnlyAndNearestIk) {
  if (bandai_files().size() < 5) GTEST_SKIP() << "Bandai BVH files not found under " << DEIXIS_SHARED_DATA_DIR << "/bvh/bandai";
  const auto source = import_bandai(0.01f, "blend_loo_m.db");
  ASSERT_TRUE(source);
  EXPECT_FALSE(source->joints.has_finger());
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

}  // namespace
}  // namespace dx::blend

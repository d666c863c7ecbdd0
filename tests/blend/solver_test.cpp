#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "deixis/core/quat.hpp"
#include "ik_solver.hpp"
#include "synthetic.hpp"

namespace dx::blend {
namespace {

struct Fixture {
  test::SyntheticCluster data;
  PreparedCluster cluster;
};

Fixture make(size_t count = 20, bool fingers = true, float scale = 1.0f) {
  Fixture f;
  f.data = test::make_cluster(count, 7, fingers, scale);
  auto prepared = prepare_cluster(f.data.skeleton, f.data.arm, f.data.pointers(), f.data.stroke_frame);
  EXPECT_TRUE(prepared.ok()) << (prepared.ok() ? "" : prepared.error().message);
  f.cluster = std::move(*prepared);
  return f;
}

// The finger ray of the synthesized motion at the stroke, by FK here (not the solver's own).
Ray stroke_ray(const Fixture& f, const Motion& motion) {
  const auto model = model_matrices(f.data.skeleton, motion.frame(f.data.stroke_frame));
  return pointer_ray(f.data.skeleton, f.data.arm, model, -1.0f);
}

TEST(InverseBlending, PointsExactlyAtTargetsInFrontOfTheArm) {
  const Fixture f = make();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> az(-60.0f, 10.0f), el(-20.0f, 30.0f), dist(1.0f, 3.0f);
  for (int i = 0; i < 50; ++i) {
    const glm::vec3 target = f.cluster.shoulder_at_stroke + dist(rng) * test::direction(az(rng), el(rng));
    auto result = solve(f.cluster, target, test::with_ik());
    ASSERT_TRUE(result.ok());
    ASSERT_EQ(result->status, SolveStatus::Ok) << result->reason;
    const PointingError e = pointing_error(stroke_ray(f, result->motion), target);
    EXPECT_LT(e.distance * 1000.0f, 0.1f) << "target " << i;
    EXPECT_LT(e.angle_deg, 0.01f);
    EXPECT_NEAR(result->final_error_mm, e.distance * 1000.0f, 1e-3f);
    float sum = 0.0f;
    for (float w : result->weights) {
      EXPECT_GE(w, 0.0f);
      sum += w;
    }
    EXPECT_NEAR(sum, 1.0f, 1e-4f);
    EXPECT_GE(result->iterations, 1);
    EXPECT_EQ(result->history.size(), size_t(result->iterations));
    EXPECT_EQ(result->motion.frame_count(), f.cluster.frame_count);
  }
}

TEST(InverseBlending, IterationBringsTheBlendCloserToTheIkPosture) {
  const Fixture f = make();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> az(-60.0f, 10.0f), el(-20.0f, 30.0f);
  float first = 0.0f, last = 0.0f;
  for (int i = 0; i < 30; ++i) {
    const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(az(rng), el(rng));
    SolveOptions options = test::with_ik();
    options.weight_method = WeightMethod::Posture;  // the paper's iteration, still selectable
    auto result = solve(f.cluster, target, options);
    ASSERT_TRUE(result.ok());
    ASSERT_FALSE(result->history.empty());
    first += result->history.front().posture_error_deg;
    // The correction the final blend needs, as the solver reports it.
    last += result->max_correction_deg;
    for (const auto& record : result->history) EXPECT_TRUE(std::isfinite(record.posture_error_deg));
  }
  // On average the iterated blend needs a smaller correction than the cone's blend.
  EXPECT_LT(last, first);
}

TEST(InverseBlending, BlendErrorIsThePlainBlendsMiss) {
  const Fixture f = make();
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(-20, 10);
  auto result = solve(f.cluster, target, test::with_ik());
  ASSERT_TRUE(result.ok());
  // Recompute the plain blend with the reported weights and measure its miss.
  Motion plain;
  BlendMotionJob blend{f.cluster.motions, result->weights, &plain};
  ASSERT_TRUE(blend.Run());
  const PointingError e = pointing_error(stroke_ray(f, plain), target);
  EXPECT_NEAR(result->blend_error_mm, e.distance * 1000.0f, 0.01f);
  EXPECT_NEAR(result->blend_error_deg, e.angle_deg, 0.01f);
  EXPECT_GT(result->blend_error_mm, result->final_error_mm);
}

TEST(InverseBlending, OnlyTheArmChangesAndTheEndsStayTheBlend) {
  const Fixture f = make();
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 1.5f * test::direction(-40, 0);
  SolveOptions options = test::with_ik();
  options.gaze.enabled = false;  // the gaze turns neck and head (turn_gaze_test.cpp)
  auto result = solve(f.cluster, target, options);
  ASSERT_TRUE(result.ok());
  Motion plain;
  BlendMotionJob blend{f.cluster.motions, result->weights, &plain};
  ASSERT_TRUE(blend.Run());
  const size_t last = plain.frame_count() - 1;
  for (size_t j = 0; j < f.data.skeleton.size(); ++j) {
    EXPECT_LT(rotation_distance_deg(plain.frame_rotations(0)[j], result->motion.frame_rotations(0)[j]), 1e-3f);
    EXPECT_LT(rotation_distance_deg(plain.frame_rotations(last)[j], result->motion.frame_rotations(last)[j]), 1e-3f);
    const bool arm = int(j) == f.data.arm.upper_arm || int(j) == f.data.arm.forearm || int(j) == f.data.arm.hand;
    if (!arm) {
      EXPECT_LT(rotation_distance_deg(plain.frame_rotations(f.data.stroke_frame)[j],
                                      result->motion.frame_rotations(f.data.stroke_frame)[j]), 1e-3f)
          << f.data.skeleton.joint_names[j];
    }
  }
}

TEST(InverseBlending, WorksInCentimetresWithoutFingers) {
  const Fixture f = make(12, false, 100.0f);
  SolveOptions options = test::with_ik();
  options.units_per_metre = 100.0f;
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> az(-60.0f, 10.0f), el(-20.0f, 30.0f);
  for (int i = 0; i < 20; ++i) {
    const glm::vec3 target = f.cluster.shoulder_at_stroke + 200.0f * test::direction(az(rng), el(rng));
    auto result = solve(f.cluster, target, options);
    ASSERT_TRUE(result.ok());
    ASSERT_EQ(result->status, SolveStatus::Ok) << result->reason;
    const PointingError e = pointing_error(stroke_ray(f, result->motion), target);
    EXPECT_LT(e.distance * 10.0f, 0.1f);  // cm -> mm
    EXPECT_NEAR(result->final_error_mm, e.distance * 10.0f, 1e-2f);
  }
}

TEST(InverseBlending, EyesOriginMovesTheConeApexToTheHead) {
  const Fixture f = make();
  SolveOptions options = test::with_ik();
  options.origin = ConeOrigin::Eyes;
  const glm::vec3 target = f.cluster.head_at_stroke + 2.0f * test::direction(-30, 0);
  auto result = solve(f.cluster, target, options);
  ASSERT_TRUE(result.ok());
  EXPECT_LT(glm::length(result->cone_apex - f.cluster.head_at_stroke), 1e-6f);
  EXPECT_EQ(result->status, SolveStatus::Ok) << result->reason;
}

TEST(InverseBlendingFailures, NoExampleTowardsTheTargetNamesTheDirection) {
  const Fixture f = make();
  // Every example points to the right or ahead; the far left and high has none.
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(100, 50);
  SolveOptions options = test::with_ik();
  options.turn.enabled = false;  // turning would bring the target in front of the examples
  auto result = solve(f.cluster, target, options);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->status, SolveStatus::InsufficientExamples);
  EXPECT_NE(result->reason.find("left-high"), std::string::npos) << result->reason;
  EXPECT_NE(result->reason.find("demonstrate more gestures towards left-high"), std::string::npos);
}

TEST(InverseBlendingFailures, WidenedConeIsReported) {
  const Fixture f = make();
  SolveOptions options = test::with_ik();
  options.weight_method = WeightMethod::Posture;  // the fixed cone (Directions adapts its own)
  options.cone_half_angle_deg = 2.0f;  // narrower than the gaps between examples
  options.cone_widen_step_deg = 2.0f;
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(-25, 20);
  auto result = solve(f.cluster, target, options);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->status, SolveStatus::Ok) << result->reason;
  EXPECT_TRUE(result->cone_widened);
  EXPECT_GT(result->cone_half_angle_deg, 2.0f);
  EXPECT_NE(result->reason.find("widened"), std::string::npos);
}

TEST(InverseBlendingFailures, TranslatingTheWristOutOfReachIsUnreachable) {
  const Fixture f = make();
  SolveOptions options = test::with_ik();
  options.aim = AimMode::Translate;  // keeps q_b: a far target off the blend's ray needs a long shift
  options.iterate = false;
  options.weight_method = WeightMethod::Posture;  // the cone's weights, not aimed at the target
  options.cone_half_angle_deg = 5.0f;
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 4.0f * test::direction(-45, 28);
  auto result = solve(f.cluster, target, options);
  ASSERT_TRUE(result.ok());
  ASSERT_GT(result->blend_error_mm, 100.0f) << "the test needs a blend that misses by a lot";
  EXPECT_EQ(result->status, SolveStatus::Unreachable);
  EXPECT_GT(result->final_error_mm, options.tolerance_mm);
  EXPECT_NE(result->reason.find("misses it by"), std::string::npos) << result->reason;
}

TEST(InverseBlendingFailures, TargetAtTheOriginIsUnreachable) {
  const Fixture f = make();
  auto result = solve(f.cluster, f.cluster.shoulder_at_stroke, test::with_ik());
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->status, SolveStatus::Unreachable);
  EXPECT_FALSE(result->reason.empty());
}

TEST(InverseBlendingFailures, BadInputIsAnErrorNamingTheField) {
  const Fixture f = make(3);
  auto nan = solve(f.cluster, glm::vec3(std::nanf(""), 0, 0), test::with_ik());
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().message.find("target"), std::string::npos);
  // Examples that are not time-aligned.
  test::SyntheticCluster data = test::make_cluster(2);
  data.motions[1].resize(60, data.skeleton.size());
  auto prepared = prepare_cluster(data.skeleton, data.arm, data.pointers(), data.stroke_frame);
  ASSERT_FALSE(prepared.ok());
  EXPECT_NE(prepared.error().message.find("time-aligned"), std::string::npos);
  ArmJoints broken = data.arm;
  broken.forearm = test::kHead;
  auto bad_arm = prepare_cluster(data.skeleton, broken, {&data.motions[0]}, 10);
  ASSERT_FALSE(bad_arm.ok());
  EXPECT_NE(bad_arm.error().message.find("forearm"), std::string::npos);
}

TEST(InverseBlending, CustomIkSolverIsUsed) {
  const Fixture f = make(6);
  int calls = 0;
  SolveOptions options = test::with_ik();
  options.ik = [&calls, ik = test::arm_ik()](const ArmIkRequest& request) {
    ++calls;
    return ik(request);
  };
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(-30, 5);
  auto result = solve(f.cluster, target, options);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(calls, 1);  // Directions: the weights come from the blend's own ray, the IK corrects once
  calls = 0;
  options.weight_method = WeightMethod::Posture;
  result = solve(f.cluster, target, options);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(calls, result->iterations + 1);  // each iteration plus the final correction
}

// The library has no IK of its own: without a solver, a solve that needs one is an error
// (a final pass without IK, apply_ik = false, needs none).
TEST(InverseBlending, WithoutAnIkSolverSaysSo) {
  const Fixture f = make(6);
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(-30, 5);
  auto result = solve(f.cluster, target);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().message.find("no arm IK solver given"), std::string::npos) << result.error().message;
  EXPECT_NE(result.error().message.find("'ik.arm'"), std::string::npos) << result.error().message;
  const std::vector<float> weights(f.cluster.motions.size(), 1.0f / float(f.cluster.motions.size()));
  const SolveResult unsolved = synthesize_with_weights(f.cluster, target, weights, SolveOptions{});
  EXPECT_EQ(unsolved.status, SolveStatus::Unreachable);
  EXPECT_NE(unsolved.reason.find("no arm IK solver given"), std::string::npos) << unsolved.reason;
  SolveOptions plain;
  plain.apply_ik = false;
  EXPECT_TRUE(solve(f.cluster, target, plain).ok());
}

// ---- WeightMethod::Directions: the plane of stroke directions, kernel weights, pointing -------

TEST(DirectionWeights, ThePlaneKeepsAnglesFromTheTargetDirection) {
  const glm::vec3 apex(0.1f, 1.4f, 0.0f);
  for (const glm::vec3 towards : {glm::vec3(0, 0, 1), glm::vec3(0, 1, 0.01f), glm::vec3(-1, 0.3f, 0.2f)}) {
    const DirectionPlane plane(apex, apex + 2.0f * towards);
    for (float az = -170.0f; az <= 170.0f; az += 40.0f)
      for (float el = -80.0f; el <= 80.0f; el += 40.0f) {
        const glm::vec3 d = test::direction(az, el);
        const float angle = std::acos(std::clamp(glm::dot(d, glm::normalize(towards)), -1.0f, 1.0f));
        EXPECT_NEAR(glm::length(plane.point(3.0f * d)), angle, 1e-4f) << az << " " << el;
      }
  }
}

TEST(DirectionWeights, KernelFavoursNearDirectionsAndSumsToOne) {
  const std::vector<glm::vec2> points{{0.01f, 0.0f}, {0.0f, 0.05f}, {-0.1f, 0.0f}, {0.2f, 0.2f}, {1.0f, 0.0f}};
  DirectionKernel kernel;
  kernel.neighbours = 3;
  kernel.scale = 1.0f;
  float bandwidth = 0.0f;
  const std::vector<float> w = kernel_weights(points, kernel, &bandwidth);
  EXPECT_NEAR(bandwidth, 0.1f, 1e-6f);  // the third nearest
  float sum = 0.0f;
  for (float x : w) sum += x;
  EXPECT_NEAR(sum, 1.0f, 1e-5f);
  for (size_t i = 1; i < w.size(); ++i) EXPECT_GE(w[i - 1], w[i]) << i;
  EXPECT_EQ(w[4], 0.0f);  // beyond support x bandwidth
}

TEST(DirectionWeights, PointingWeightsPointAndStayNearTheInitialWeights) {
  const std::vector<glm::vec2> points{{0.1f, 0.0f}, {-0.1f, 0.0f}, {0.0f, 0.1f}, {0.0f, -0.1f}};
  const std::vector<float> w0{0.7f, 0.1f, 0.1f, 0.1f};  // its blend points 0.06 rad off
  const std::vector<char> support(4, 1);
  auto miss = [&](const std::vector<float>& w) {
    glm::vec2 m(0.0f);
    for (size_t i = 0; i < w.size(); ++i) m += w[i] * points[i];
    return glm::length(m);
  };
  std::vector<float> loose = w0, tight = w0;
  pointing_weights(points, glm::vec2(0.0f), w0, support, 1e-4f, tight);
  pointing_weights(points, glm::vec2(0.0f), w0, support, 1e-2f, loose);
  EXPECT_LT(miss(tight), 1e-3f);
  EXPECT_LT(miss(tight), miss(loose));
  EXPECT_LT(miss(loose), miss(w0));
  // The smallest change that points: the weight moves from example 0 to example 1 only.
  EXPECT_NEAR(tight[2], 0.1f, 0.01f);
  EXPECT_NEAR(tight[3], 0.1f, 0.01f);
  EXPECT_NEAR(tight[0], tight[1], 0.01f);
}

TEST(DirectionWeights, TheBlendItselfPointsSoTheCorrectionIsSmall) {
  const Fixture f = make();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> az(-50.0f, 0.0f), el(-10.0f, 25.0f);
  std::vector<float> directions, posture, uniform;
  const std::vector<float> equal(f.cluster.motions.size(), 1.0f / float(f.cluster.motions.size()));
  for (int i = 0; i < 20; ++i) {
    const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(az(rng), el(rng));
    SolveOptions options = test::with_ik();
    auto d = solve(f.cluster, target, options);
    options.weight_method = WeightMethod::Posture;
    auto p = solve(f.cluster, target, options);
    ASSERT_TRUE(d.ok() && p.ok());
    ASSERT_EQ(d->status, SolveStatus::Ok) << d->reason;
    EXPECT_LT(d->final_error_mm, 0.1f);
    directions.push_back(d->max_correction_deg);
    posture.push_back(p->max_correction_deg);
    uniform.push_back(synthesize_with_weights(f.cluster, target, equal, options).max_correction_deg);
  }
  auto median = [](std::vector<float> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  EXPECT_LT(median(directions), median(uniform));
  // (The posture iteration, which chases the IK posture itself, needs even less on this
  // synthetic cluster, whose examples are exactly consistent: 0.04 against 0.5 degrees.)
  EXPECT_LT(median(directions), 2.0f);
}

TEST(DirectionWeights, NeverRefusesATargetInsideTheCoverage) {
  const Fixture f = make(12);
  SolveOptions options = test::with_ik();
  options.turn.enabled = false;
  options.max_direction_gap_deg = 1.0f;  // a gap test alone would refuse almost every target
  const Coverage c = coverage_of(f.cluster, f.cluster.shoulder_at_stroke, 2.0f);
  ASSERT_GT(c.half_angle_deg, 5.0f);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int inside = 0;
  for (int i = 0; i < 40; ++i) {
    const glm::vec3 d = glm::normalize(c.axis + 0.8f * std::tan(radians(c.half_angle_deg)) * glm::vec3(u(rng), u(rng), u(rng)));
    if (std::acos(std::clamp(glm::dot(d, c.axis), -1.0f, 1.0f)) > radians(c.half_angle_deg)) continue;
    ++inside;
    auto r = solve(f.cluster, f.cluster.shoulder_at_stroke + 2.0f * d, options);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, SolveStatus::Ok) << r->reason;
  }
  EXPECT_GT(inside, 10);
  // Outside the coverage and far from every example: refused, the reason says where.
  auto behind = solve(f.cluster, f.cluster.shoulder_at_stroke - 2.0f * c.axis, options);
  ASSERT_TRUE(behind.ok());
  EXPECT_EQ(behind->status, SolveStatus::InsufficientExamples);
}

}  // namespace
}  // namespace dx::blend

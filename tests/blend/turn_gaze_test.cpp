// Turning towards targets outside the examples' coverage, and the gaze at the stroke
// (plugins/inverse_blending: TurnJob, GazeJob and what solve() does with them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "deixis/core/math.hpp"
#include "deixis/core/quat.hpp"
#include "ik_solver.hpp"
#include "synthetic.hpp"

namespace dx::blend {
namespace {

struct Fixture {
  test::SyntheticCluster data;
  PreparedCluster cluster;
};

Fixture make() {
  Fixture f;
  f.data = test::make_cluster(20, 7);
  auto prepared = prepare_cluster(f.data.skeleton, f.data.arm, f.data.pointers(), f.data.stroke_frame);
  EXPECT_TRUE(prepared.ok()) << (prepared.ok() ? "" : prepared.error().message);
  f.cluster = std::move(*prepared);
  return f;
}

std::vector<glm::mat4> model_at(const Fixture& f, const Motion& motion, size_t frame) {
  return model_matrices(f.data.skeleton, motion.frame(frame));
}

// Yaw of the hips (the root; rest rotation identity in the synthetic skeleton), degrees.
float root_yaw_deg(const Motion& motion, size_t frame) {
  const glm::vec3 forward = motion.frame_rotations(frame)[test::kHips] * glm::vec3(0, 0, 1);
  return degrees(std::atan2(forward.x, forward.z));
}

// The head's forward (+Z of the synthetic skeleton's head, whose rest rotation is identity).
glm::vec3 head_forward_by_fk(const std::vector<glm::mat4>& model) {
  return glm::normalize(rotation_of(model[test::kHead]) * glm::vec3(0, 0, 1));
}

float angle_deg(const glm::vec3& a, const glm::vec3& b) {
  return degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

TEST(Turning, YawTowardsPutsTheTargetAtTheAzimuthSeenFromTheTurnedApex) {
  const glm::vec3 pivot(0.0f), apex(-0.2f, 1.4f, 0.0f), target(0.5f, 1.0f, -3.0f);
  for (float azimuth : {-30.0f, 0.0f, 45.0f}) {
    const float yaw = yaw_towards(pivot, apex, target, azimuth);
    const glm::vec3 seen = target - turn_point(apex, pivot, yaw);
    // Seen in the turned body's frame: the direction turned back by the yaw.
    const glm::vec3 body = turn_point(seen, glm::vec3(0.0f), -yaw);
    EXPECT_NEAR(degrees(std::atan2(body.x, body.z)), azimuth, 0.01f) << "yaw " << yaw;
  }
  EXPECT_NEAR(turn_point(glm::vec3(0, 0, 1), glm::vec3(0.0f), 90.0f).x, 1.0f, 1e-6f) << "+ turns +Z towards +X";
}

TEST(Turning, TurnJobTurnsTheWholeBodyInPlaceAndBack) {
  const Fixture f = make();
  Motion motion = f.data.motions[0];
  const Motion original = motion;
  const glm::vec3 pivot(0.0f);
  TurnJob turn{&f.data.skeleton, pivot, 120.0f, 30, 60, true, &motion};
  ASSERT_TRUE(turn.Run());
  const size_t last = motion.frame_count() - 1;
  EXPECT_NEAR(root_yaw_deg(motion, 0), root_yaw_deg(original, 0), 1e-3f);
  EXPECT_NEAR(root_yaw_deg(motion, last), root_yaw_deg(original, last), 1e-3f);
  // On the plateau every joint is the original turned rigidly about the pivot's vertical axis.
  for (size_t frame : {size_t(30), size_t(45), size_t(60)}) {
    const auto turned = model_at(f, motion, frame), before = model_at(f, original, frame);
    for (size_t j = 0; j < turned.size(); ++j) {
      const glm::vec3 expected = turn_point(position_of(before[j]), pivot, 120.0f);
      EXPECT_LT(glm::length(position_of(turned[j]) - expected), 1e-5f) << "frame " << frame << " joint " << j;
    }
  }
  // Smooth: the yaw never steps by more than the quintic's steepest slope allows (1.875 per
  // window; the shorter window is the turn back, frames 60..89).
  for (size_t frame = 1; frame < motion.frame_count(); ++frame)
    EXPECT_LT(std::fabs(turn.weight(frame) - turn.weight(frame - 1)) * 120.0f, 1.875f * 120.0f / 29.0f + 1e-3f);
  TurnJob stay = turn;
  stay.turn_back = false;
  EXPECT_EQ(stay.weight(last), 1.0f);
}

TEST(Turning, ATargetBehindIsOkAfterTurningAndTheFingerStillReachesIt) {
  const Fixture f = make();
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(180, 5);
  SolveOptions no_turn = test::with_ik();
  no_turn.turn.enabled = false;
  auto refused = solve(f.cluster, target, no_turn);
  ASSERT_TRUE(refused.ok());
  ASSERT_EQ(refused->status, SolveStatus::InsufficientExamples) << "the examples cover the front only";

  auto result = solve(f.cluster, target, test::with_ik());
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->status, SolveStatus::Ok) << result->reason;
  EXPECT_GT(std::fabs(result->turn_deg), 100.0f);
  // The finger ray of the synthesized motion itself (FK here) at the stroke passes through the target.
  const size_t stroke = f.data.stroke_frame;
  const auto model = model_at(f, result->motion, stroke);
  const PointingError e = pointing_error(pointer_ray(f.data.skeleton, f.data.arm, model, -1.0f), target);
  EXPECT_LT(e.distance * 1000.0f, 0.1f);
  EXPECT_NEAR(result->final_error_mm, e.distance * 1000.0f, 1e-3f);
  // The body stands turned at the stroke and faces front again at both ends.
  EXPECT_NEAR(root_yaw_deg(result->motion, stroke), result->turn_deg, 0.1f);
  EXPECT_NEAR(root_yaw_deg(result->motion, 0), 0.0f, 0.1f);
  EXPECT_NEAR(root_yaw_deg(result->motion, result->motion.frame_count() - 1), 0.0f, 0.1f);
  // The cone is reported in the model frame: its axis points at the target.
  EXPECT_LT(angle_deg(result->cone_axis, target - result->cone_apex), 0.05f);  // float acos resolution near 1: 0.02 deg
}

TEST(Turning, ATargetInCoverageDoesNotTurnAndGivesTheUnchangedResult) {
  const Fixture f = make();
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 1.8f * test::direction(-30, 10);
  SolveOptions no_turn = test::with_ik();
  no_turn.turn.enabled = false;
  auto plain = solve(f.cluster, target, no_turn);
  auto result = solve(f.cluster, target, test::with_ik());
  ASSERT_TRUE(plain.ok() && result.ok());
  ASSERT_EQ(result->status, SolveStatus::Ok) << result->reason;
  EXPECT_EQ(result->turn_deg, 0.0f);
  EXPECT_EQ(result->weights, plain->weights);
  EXPECT_EQ(result->final_error_mm, plain->final_error_mm);
  EXPECT_EQ(result->motion.rotations, plain->motion.rotations);
  EXPECT_EQ(result->motion.root_translations, plain->motion.root_translations);
}

TEST(Turning, StayTurnedKeepsTheYawAfterTheStroke) {
  const Fixture f = make();
  SolveOptions options = test::with_ik();
  options.turn.turn_back = false;
  auto result = solve(f.cluster, f.cluster.shoulder_at_stroke + 2.0f * test::direction(150, 0), options);
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->status, SolveStatus::Ok) << result->reason;
  EXPECT_NEAR(root_yaw_deg(result->motion, result->motion.frame_count() - 1), result->turn_deg, 0.1f);
}

// The synthetic cluster with legs (hips -> upper leg -> lower leg -> foot on both sides, knees
// a little bent), named as the Bandai captures name them so the humanoid mapping finds them.
Fixture make_with_legs() {
  Fixture f;
  f.data = test::make_cluster(20, 7);
  Skeleton& s = f.data.skeleton;
  const size_t old_count = s.size();
  auto add = [&](const std::string& name, int parent, glm::vec3 t) {
    s.joint_names.push_back(name);
    s.parents.push_back(parent);
    Transform tr;
    tr.translation = t;
    s.rest_local.push_back(tr);
    return int(s.size() - 1);
  };
  std::vector<int> knees;
  for (const char* side : {"L", "R"}) {
    const float x = side[0] == 'L' ? 0.1f : -0.1f;
    const int upper = add(std::string("UpperLeg_") + side, test::kHips, {x, -0.05f, 0.0f});
    knees.push_back(add(std::string("LowerLeg_") + side, upper, {0.0f, -0.45f, 0.0f}));
    add(std::string("Foot_") + side, knees.back(), {0.0f, -0.45f, 0.0f});
  }
  for (Motion& m : f.data.motions) {
    Motion grown = m;
    grown.resize(m.frame_count(), s.size());
    for (size_t frame = 0; frame < m.frame_count(); ++frame) {
      auto to = grown.frame_rotations(frame);
      const auto from = m.frame_rotations(frame);
      std::copy(from.begin(), from.end(), to.begin());
      for (size_t j = old_count; j < s.size(); ++j) to[j] = glm::quat(1, 0, 0, 0);
      for (int knee : knees) to[size_t(knee)] = glm::angleAxis(0.15f, glm::vec3(1, 0, 0));
      grown.root_translations[frame] = s.rest_local[0].translation;  // standing: the feet do not drift
    }
    m = std::move(grown);
  }
  auto prepared = prepare_cluster(s, f.data.arm, f.data.pointers(), f.data.stroke_frame);
  EXPECT_TRUE(prepared.ok()) << (prepared.ok() ? "" : prepared.error().message);
  f.cluster = std::move(*prepared);
  return f;
}

TEST(Turning, TheFeetStayPlantedAndStepLiftedInsteadOfSliding) {
  const Fixture f = make_with_legs();
  ASSERT_TRUE(f.cluster.steps.valid()) << "the humanoid mapping finds both legs";
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(170, 0);
  auto result = solve(f.cluster, target, test::with_ik());
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->status, SolveStatus::Ok) << result->reason;
  ASSERT_GT(std::fabs(result->turn_deg), 100.0f);
  EXPECT_TRUE(result->stepped);
  EXPECT_LT(result->foot_slide_mm, 1.0f) << "the leg IK reaches every planted foot";
  const size_t stroke = f.data.stroke_frame;
  EXPECT_LT(result->final_error_mm, 0.1f) << "stepping never moves the pointing arm at the stroke";
  // By FK here: a foot moves over the floor only while it is lifted, and each travels a step's length.
  const Motion& m = result->motion;
  for (int k = 0; k < 2; ++k) {
    const int foot = f.cluster.steps.legs[k].foot;
    float travelled = 0.0f;
    glm::vec3 previous = position_of(model_at(f, m, 0)[size_t(foot)]);
    const float floor = previous.y;
    for (size_t frame = 1; frame < m.frame_count(); ++frame) {
      const glm::vec3 p = position_of(model_at(f, m, frame)[size_t(foot)]);
      const float moved = glm::length(glm::vec2(p.x - previous.x, p.z - previous.z));
      travelled += moved;
      if (moved > 0.001f) {  // lifted at one end of the frame at least (touching down ends a step)
        EXPECT_GT(std::max(p.y, previous.y) - floor, 0.001f) << "foot " << k << " slides at frame " << frame;
      }
      previous = p;
    }
    EXPECT_GT(travelled, 0.2f) << "foot " << k << " stepped to its turned place and back";
  }
  // At the stroke the feet stand at their turned places: the turn is complete.
  const auto at_stroke = model_at(f, m, stroke);
  SolveOptions no_step = test::with_ik();
  no_step.turn.step = false;
  auto pivoted = solve(f.cluster, target, no_step);
  ASSERT_TRUE(pivoted.ok());
  EXPECT_FALSE(pivoted->stepped);
  const auto pivot_stroke = model_at(f, pivoted->motion, stroke);
  for (int k = 0; k < 2; ++k) {
    const size_t foot = size_t(f.cluster.steps.legs[k].foot);
    EXPECT_LT(glm::length(position_of(at_stroke[foot]) - position_of(pivot_stroke[foot])), 0.002f);
  }
}

TEST(Gaze, FindsTheHeadAndNeckButNeverAJointCarryingTheArm) {
  const Fixture f = make();
  EXPECT_EQ(f.cluster.gaze.head, test::kHead);
  EXPECT_EQ(f.cluster.gaze.neck, test::kNeck);
  EXPECT_EQ(f.cluster.gaze.left_eye, -1) << "the synthetic skeleton has no eyes";
  ArmJoints arm = f.data.arm;
  arm.head = test::kChest;  // a "head" the arm hangs off: the gaze would move the finger
  EXPECT_FALSE(find_gaze_joints(f.data.skeleton, arm).has_head());
}

TEST(Gaze, AtTheStrokeTheHeadLooksAtTheTargetAndFarFromItFollowsTheExamples) {
  const Fixture f = make();
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(-35, 20);
  SolveOptions no_gaze = test::with_ik();
  no_gaze.gaze.enabled = false;
  auto plain = solve(f.cluster, target, no_gaze);
  auto result = solve(f.cluster, target, test::with_ik());
  ASSERT_TRUE(plain.ok() && result.ok());
  ASSERT_EQ(result->status, SolveStatus::Ok) << result->reason;
  const size_t stroke = f.data.stroke_frame;
  const auto model = model_at(f, result->motion, stroke);
  const glm::vec3 look = target - position_of(model[test::kHead]);
  const auto before = model_at(f, plain->motion, stroke);
  ASSERT_GT(angle_deg(head_forward_by_fk(before), target - position_of(before[test::kHead])), 10.0f)
      << "the examples' own head must look elsewhere for the test to mean anything";
  EXPECT_LT(angle_deg(head_forward_by_fk(model), look), 3.0f);
  EXPECT_TRUE(result->gaze.applied);
  EXPECT_FALSE(result->gaze.limited);
  EXPECT_LT(result->gaze.error_deg, 0.5f);
  // The finger is untouched: the same final error, bit for bit.
  EXPECT_EQ(result->final_error_mm, plain->final_error_mm);
  // Far from the stroke (the fade spans 0.6 s = 18 frames before it) the head is the examples'.
  for (size_t frame : {size_t(0), size_t(20), result->motion.frame_count() - 1})
    for (int j : {test::kNeck, test::kHead})
      EXPECT_LT(rotation_distance_deg(result->motion.frame_rotations(frame)[size_t(j)],
                                      plain->motion.frame_rotations(frame)[size_t(j)]), 1e-3f)
          << "frame " << frame << " joint " << j;
  // In between it blends: part of the way at 10 frames before the stroke.
  const auto mid = model_at(f, result->motion, stroke - 10), mid_plain = model_at(f, plain->motion, stroke - 10);
  const float moved = angle_deg(head_forward_by_fk(mid), head_forward_by_fk(mid_plain));
  EXPECT_GT(moved, 0.5f);
  EXPECT_LT(moved, angle_deg(head_forward_by_fk(model), head_forward_by_fk(before)) + 0.5f);
}

TEST(Gaze, StopsAtTheNeckLimit) {
  const Fixture f = make();
  SolveOptions options = test::with_ik();
  options.gaze.limits.yaw_deg = 20.0f;
  const glm::vec3 target = f.cluster.shoulder_at_stroke + 2.0f * test::direction(-60, 0);
  auto result = solve(f.cluster, target, options);
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(result->status, SolveStatus::Ok) << result->reason;
  EXPECT_TRUE(result->gaze.limited);
  const auto model = model_at(f, result->motion, f.data.stroke_frame);
  // Relative to the chest (its rest rotation is identity) the head turned exactly to the limit.
  const glm::vec3 in_chest = glm::inverse(rotation_of(model[test::kChest])) * head_forward_by_fk(model);
  EXPECT_NEAR(std::fabs(degrees(std::atan2(in_chest.x, in_chest.z))), 20.0f, 0.5f);
  EXPECT_GT(result->gaze.error_deg, 20.0f);
}

}  // namespace
}  // namespace dx::blend

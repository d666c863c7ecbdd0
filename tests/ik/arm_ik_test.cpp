// Analytical arm IK: random reachable goals (FK round trip), swivel definition and extraction,
// unreachable and degenerate goals, joint limits, left/right arms, non-identity rest rotations
// in centimetres, limits JSON.
#include <gtest/gtest.h>

#include <random>

#include "arm_fixtures.hpp"
#include "arm_ik.hpp"
#include "deixis/core/quat.hpp"

namespace dx {
namespace {

using test::HumanoidSpec;
using test::joint_world;
using test::make_humanoid;

ArmJoints arm_of(const Skeleton& s, const std::string& suffix) {
  return {*s.find("upperArm" + suffix), *s.find("lowerArm" + suffix), *s.find("hand" + suffix)};
}

std::vector<glm::quat> rest_rotations(const Skeleton& s) { return Pose::rest(s).local_rotations; }
glm::vec3 rest_root(const Skeleton& s) { return Pose::rest(s).root_translation; }

float angle_diff(float a, float b) { return std::fabs(std::remainder(a - b, 2.0f * kPi)); }

// A random arm posture of the 7-DoF model: random shoulder and wrist rotations, the elbow bent
// about its hinge by `flexion_deg` from the base pose's elbow (forearm twist of the base pose,
// optionally twisted about the forearm axis), the spine tilted so the shoulder's parent frame
// varies too. Rejected until it satisfies `limits` (when enabled).
struct ArmSampler {
  const Skeleton* skeleton;
  const ArmChain* chain;
  ArmLimits limits;
  float flexion_lo_deg = 5.0f, flexion_hi_deg = 145.0f;

  std::vector<glm::quat> sample(const std::vector<glm::quat>& base, std::mt19937& rng) const {
    std::uniform_real_distribution<float> flex(flexion_lo_deg, flexion_hi_deg), tilt(-0.35f, 0.35f);
    const ArmJoints& j = chain->joints;
    const float base_flexion = measure_arm_limits(*chain, ArmLimits::unlimited(), base).elbow_flexion_deg;
    const glm::vec3 hinge(chain->hinge);
    for (int attempt = 0; attempt < 100000; ++attempt) {
      std::vector<glm::quat> pose = base;
      const int spine = *skeleton->find("spine");
      pose[spine] = glm::normalize(glm::quat(1.0f, tilt(rng), tilt(rng), tilt(rng))) * base[spine];
      pose[j.shoulder] = test::random_rotation(rng);
      pose[j.elbow] = glm::angleAxis(radians(flex(rng) - base_flexion), hinge) * base[j.elbow];
      pose[j.wrist] = test::random_rotation(rng);
      if (!limits.enabled || measure_arm_limits(*chain, limits, pose).violation_deg == 0.0f) return pose;
    }
    ADD_FAILURE() << "no posture within limits found";
    return base;
  }
};

ArmIkOutput solve(const ArmChain& chain, const ArmLimits& limits, const std::vector<glm::quat>& reference,
                  glm::vec3 root, glm::vec3 goal_position, glm::quat goal_rotation, float swivel,
                  bool keep_reference = false) {
  ArmIkOutput out;
  ArmIkJob job;
  job.chain = &chain;
  job.limits = limits;
  job.local_rotations = reference;
  job.root_translation = root;
  job.goal_position = goal_position;
  job.goal_rotation = goal_rotation;
  job.swivel = swivel;
  job.keep_reference_swivel = keep_reference;
  job.output = &out;
  EXPECT_TRUE(job.Run());
  return out;
}

std::vector<glm::quat> applied(const ArmChain& chain, std::vector<glm::quat> pose, const ArmIkOutput& out) {
  apply_arm_ik(chain, out, pose);
  return pose;
}

// Solves `count` random reachable goals made by FK of random postures and checks the result
// by FK: position, orientation, swivel, and (same elbow twist as the reference) the joint
// rotations themselves.
void check_random_goals(const Skeleton& skeleton, const ArmJoints& joints, const ArmLimits& limits, float unit,
                        int count, unsigned seed) {
  Result<ArmChain> chain = ArmChain::build(skeleton, joints);
  ASSERT_TRUE(chain.ok()) << chain.error().message;
  const std::vector<glm::quat> base = rest_rotations(skeleton);
  const glm::vec3 root = rest_root(skeleton);
  ArmSampler sampler{&skeleton, &*chain, limits};
  std::mt19937 rng(seed);
  float worst_position = 0, worst_orientation = 0, worst_swivel = 0, worst_joint = 0;
  for (int i = 0; i < count; ++i) {
    const std::vector<glm::quat> target = sampler.sample(base, rng);
    const test::JointWorld goal = joint_world(skeleton, target, root, joints.wrist);
    const float swivel = extract_swivel(*chain, target, root);
    // The reference: the target's body, the arm at rest.
    std::vector<glm::quat> reference = target;
    for (int j : {joints.shoulder, joints.elbow, joints.wrist}) reference[j] = base[j];
    const ArmIkOutput out = solve(*chain, limits, reference, root, goal.position, goal.rotation, swivel);
    ASSERT_EQ(out.status, ArmIkStatus::kReached) << "goal " << i << ": " << out.reason;
    ASSERT_FALSE(out.swivel_adjusted) << "goal " << i;
    const std::vector<glm::quat> result = applied(*chain, reference, out);
    const test::JointWorld achieved = joint_world(skeleton, result, root, joints.wrist);
    worst_position = std::max(worst_position, glm::length(achieved.position - goal.position));
    worst_orientation = std::max(worst_orientation, rotation_distance_deg(achieved.rotation, goal.rotation));
    worst_swivel = std::max(worst_swivel, angle_diff(extract_swivel(*chain, result, root), swivel));
    for (int j : {joints.shoulder, joints.elbow, joints.wrist})
      worst_joint = std::max(worst_joint, rotation_distance_deg(result[j], target[j]));
    EXPECT_NEAR(out.position_error, glm::length(achieved.position - goal.position), 1e-5f * unit);
  }
  EXPECT_LT(worst_position, 1e-5f * unit);
  EXPECT_LT(worst_orientation, 0.01f);
  EXPECT_LT(worst_swivel, 1e-4f);
  EXPECT_LT(worst_joint, 0.01f) << "FK round trip: the unique solution is the posture the goal came from";
  std::printf("  %d goals: worst position %.3g, orientation %.3g deg, swivel %.3g rad, joint %.3g deg\n", count,
              worst_position, worst_orientation, worst_swivel, worst_joint);
}

TEST(ArmIk, TenThousandRandomReachableGoalsRightArmWithLimits) {
  const Skeleton s = make_humanoid();
  check_random_goals(s, arm_of(s, "_R"), ArmLimits::humanoid(), 1.0f, 10000, 1);
}

TEST(ArmIk, RandomGoalsLeftArmWithLimits) {
  const Skeleton s = make_humanoid();
  check_random_goals(s, arm_of(s, "_L"), ArmLimits::humanoid(), 1.0f, 3000, 2);
}

TEST(ArmIk, RandomGoalsNonIdentityRestInCentimetres) {
  HumanoidSpec spec;
  spec.scale = 100.0f;
  spec.random_rest = true;
  spec.seed = 7;
  const Skeleton s = make_humanoid(spec);
  check_random_goals(s, arm_of(s, "_L"), ArmLimits::unlimited(), 100.0f, 3000, 3);
  check_random_goals(s, arm_of(s, "_R"), ArmLimits::unlimited(), 100.0f, 3000, 4);
}

TEST(ArmIk, ReferenceWithAnotherForearmTwistStillReachesTheGoal) {
  const Skeleton s = make_humanoid();
  const ArmJoints joints = arm_of(s, "_R");
  const ArmChain chain = *ArmChain::build(s, joints);
  const std::vector<glm::quat> base = rest_rotations(s);
  const glm::vec3 root = rest_root(s);
  ArmSampler sampler{&s, &chain, ArmLimits::unlimited()};
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> twist(-1.5f, 1.5f);
  const glm::vec3 forearm_axis = glm::normalize(s.rest_local[joints.wrist].translation);
  for (int i = 0; i < 500; ++i) {
    const std::vector<glm::quat> target = sampler.sample(base, rng);
    const test::JointWorld goal = joint_world(s, target, root, joints.wrist);
    const float swivel = extract_swivel(chain, target, root);
    std::vector<glm::quat> reference = target;
    reference[joints.elbow] = target[joints.elbow] * glm::angleAxis(twist(rng), forearm_axis);
    const ArmIkOutput out = solve(chain, ArmLimits::unlimited(), reference, root, goal.position, goal.rotation, swivel);
    ASSERT_EQ(out.status, ArmIkStatus::kReached);
    const std::vector<glm::quat> result = applied(chain, reference, out);
    const test::JointWorld achieved = joint_world(s, result, root, joints.wrist);
    EXPECT_LT(glm::length(achieved.position - goal.position), 1e-5f);
    EXPECT_LT(rotation_distance_deg(achieved.rotation, goal.rotation), 0.01f);
    EXPECT_LT(angle_diff(extract_swivel(chain, result, root), swivel), 1e-4f);
    // The forearm twist of the reference is kept: the new elbow is the reference's turned
    // about the hinge only.
    const glm::quat delta = canonical(result[joints.elbow] * glm::inverse(reference[joints.elbow]));
    const glm::vec3 axis(delta.x, delta.y, delta.z);
    if (glm::length(axis) > 1e-3f) {
      EXPECT_LT(glm::length(glm::cross(glm::normalize(axis), glm::vec3(chain.hinge))), 1e-4f);
    }
  }
}

TEST(ArmIk, KeepReferenceSwivelUsesTheReferencePosture) {
  const Skeleton s = make_humanoid();
  const ArmJoints joints = arm_of(s, "_R");
  const ArmChain chain = *ArmChain::build(s, joints);
  const glm::vec3 root = rest_root(s);
  ArmSampler sampler{&s, &chain, ArmLimits::unlimited()};
  std::mt19937 rng(5);
  for (int i = 0; i < 200; ++i) {
    const std::vector<glm::quat> target = sampler.sample(rest_rotations(s), rng);
    const std::vector<glm::quat> reference = sampler.sample(rest_rotations(s), rng);
    const test::JointWorld goal = joint_world(s, target, root, joints.wrist);
    // The reference's spine differs from the target's: use the reference's body for the goal.
    std::vector<glm::quat> body = reference;
    for (int j : {joints.shoulder, joints.elbow, joints.wrist}) body[j] = target[j];
    const test::JointWorld body_goal = joint_world(s, body, root, joints.wrist);
    const ArmIkOutput out =
        solve(chain, ArmLimits::unlimited(), reference, root, body_goal.position, goal.rotation, 0.0f, true);
    const float wanted = extract_swivel(chain, reference, root);
    EXPECT_NEAR(out.swivel_requested, wanted, 1e-6f);
    if (out.status != ArmIkStatus::kReached) continue;  // the reference's elbow twist may shorten the reach
    EXPECT_LT(angle_diff(extract_swivel(chain, applied(chain, reference, out), root), wanted), 1e-4f);
  }
}

// The swivel convention (docs/ik.md): 0 with the elbow straight below the shoulder-wrist axis,
// +90 degrees with the elbow in front for the right arm (axis -X, reference -Y, -X x -Y = +Z).
TEST(ArmIk, SwivelConventionElbowDownIsZeroElbowForwardIsPlusNinetyOnTheRightArm) {
  const Skeleton s = make_humanoid();
  const ArmJoints joints = arm_of(s, "_R");
  const ArmChain chain = *ArmChain::build(s, joints);
  const glm::vec3 root = rest_root(s);
  std::vector<glm::quat> pose = rest_rotations(s);
  // Upper arm 45 degrees down to the right, forearm bent 90 degrees back up: elbow below the axis.
  pose[joints.shoulder] = glm::angleAxis(radians(45.0f), glm::vec3(0, 0, 1)) * glm::angleAxis(radians(-90.0f), glm::vec3(1, 0, 0));
  pose[joints.elbow] = glm::angleAxis(radians(90.0f), glm::vec3(0, 1, 0));
  const glm::vec3 sh = joint_world(s, pose, root, joints.shoulder).position;
  const glm::vec3 el = joint_world(s, pose, root, joints.elbow).position;
  const glm::vec3 wr = joint_world(s, pose, root, joints.wrist).position;
  ASSERT_LT(el.y, std::min(sh.y, wr.y)) << "set-up: the elbow is below shoulder and wrist";
  ASSERT_NEAR(el.z, 0.0f, 1e-6f);
  EXPECT_NEAR(extract_swivel(chain, pose, root), 0.0f, 1e-5f);

  // Rotate the whole arm by +90 degrees about the shoulder->wrist axis: the swivel follows and
  // the elbow moves forwards (+Z).
  const glm::vec3 axis = glm::normalize(wr - sh);
  const glm::quat parent = joint_world(s, pose, root, s.parents[joints.shoulder]).rotation;
  for (float delta : {0.3f, 1.5707964f, -2.0f}) {
    std::vector<glm::quat> turned = pose;
    turned[joints.shoulder] = glm::inverse(parent) * glm::angleAxis(delta, axis) * parent * pose[joints.shoulder];
    EXPECT_NEAR(extract_swivel(chain, turned, root), delta, 1e-5f);
    const glm::vec3 elbow = joint_world(s, turned, root, joints.elbow).position;
    if (delta > 1.5f) {
      EXPECT_GT(elbow.z, 0.05f);
    }
  }
}

TEST(ArmIk, MirroredPosturesHaveOppositeSwivels) {
  const Skeleton s = make_humanoid();  // identity rest: mirroring is (x, -y, -z, w) per joint
  const ArmChain right = *ArmChain::build(s, arm_of(s, "_R"));
  const ArmChain left = *ArmChain::build(s, arm_of(s, "_L"));
  EXPECT_EQ(right.side, -1);
  EXPECT_EQ(left.side, 1);
  ArmSampler sampler{&s, &right, ArmLimits::unlimited()};
  std::mt19937 rng(9);
  const glm::vec3 root = rest_root(s);
  for (int i = 0; i < 200; ++i) {
    const std::vector<glm::quat> pose = sampler.sample(rest_rotations(s), rng);
    std::vector<glm::quat> mirrored = pose;
    const ArmJoints r = right.joints, l = left.joints;
    const std::pair<int, int> pairs[] = {{r.shoulder, l.shoulder}, {r.elbow, l.elbow}, {r.wrist, l.wrist}};
    for (auto [a, b] : pairs) {
      mirrored[b] = glm::quat(pose[a].w, pose[a].x, -pose[a].y, -pose[a].z);
      mirrored[a] = glm::quat(pose[b].w, pose[b].x, -pose[b].y, -pose[b].z);
    }
    const int spine = *s.find("spine");
    mirrored[spine] = glm::quat(pose[spine].w, pose[spine].x, -pose[spine].y, -pose[spine].z);
    EXPECT_NEAR(extract_swivel(left, mirrored, root), -extract_swivel(right, pose, root), 1e-4f);
  }
}

TEST(ArmIk, UnreachableGoalStretchesTheArmTowardsIt) {
  const Skeleton s = make_humanoid();
  const ArmJoints joints = arm_of(s, "_R");
  const ArmChain chain = *ArmChain::build(s, joints);
  const glm::vec3 root = rest_root(s);
  const std::vector<glm::quat> reference = rest_rotations(s);
  const glm::vec3 shoulder = joint_world(s, reference, root, joints.shoulder).position;
  const float reach = 0.28f + 0.25f;  // the fixture's bone lengths
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const glm::quat q = test::random_rotation(rng);
    const glm::vec3 direction = q * glm::vec3(0, 0, 1);
    const glm::vec3 goal = shoulder + direction * reach * 1.5f;
    const ArmIkOutput out = solve(chain, ArmLimits::unlimited(), reference, root, goal, q, 0.4f);
    EXPECT_EQ(out.status, ArmIkStatus::kUnreachable);
    EXPECT_STRNE(out.reason, "");
    const std::vector<glm::quat> result = applied(chain, reference, out);
    const test::JointWorld wrist = joint_world(s, result, root, joints.wrist);
    EXPECT_NEAR(glm::length(wrist.position - shoulder), reach, 1e-5f) << "stretched";
    EXPECT_LT(glm::length(glm::cross(glm::normalize(wrist.position - shoulder), direction)), 1e-5f) << "towards the goal";
    EXPECT_GT(glm::dot(wrist.position - shoulder, direction), 0.0f);
    EXPECT_NEAR(out.position_error, reach * 0.5f, 1e-5f);
    EXPECT_LT(rotation_distance_deg(wrist.rotation, q), 0.01f) << "the orientation is still met";
    EXPECT_NEAR(out.elbow_flexion_deg, 0.0f, 1e-3f);
  }
}

TEST(ArmIk, GoalAtTheShoulderGivesTheMostBentArmWithoutNaN) {
  const Skeleton s = make_humanoid();
  const ArmJoints joints = arm_of(s, "_R");
  const ArmChain chain = *ArmChain::build(s, joints);
  const glm::vec3 root = rest_root(s);
  const std::vector<glm::quat> reference = rest_rotations(s);
  const glm::vec3 shoulder = joint_world(s, reference, root, joints.shoulder).position;
  const ArmIkOutput out = solve(chain, ArmLimits::humanoid(), reference, root, shoulder, glm::quat(1, 0, 0, 0), 0.0f);
  EXPECT_EQ(out.status, ArmIkStatus::kUnreachable);
  for (const glm::quat& q : {out.shoulder, out.elbow, out.wrist})
    for (int k = 0; k < 4; ++k) ASSERT_TRUE(std::isfinite(q[k]));
  EXPECT_NEAR(out.elbow_flexion_deg, 150.0f, 1e-3f);
  // Law of cosines with the fixture's bone lengths at 150 degrees of flexion.
  const float closest = std::sqrt(0.28f * 0.28f + 0.25f * 0.25f - 2.0f * 0.28f * 0.25f * std::cos(radians(30.0f)));
  const glm::vec3 wrist = joint_world(s, applied(chain, reference, out), root, joints.wrist).position;
  EXPECT_NEAR(glm::length(wrist - shoulder), closest, 1e-5f);
  EXPECT_NEAR(out.position_error, closest, 1e-5f);
}

TEST(ArmIk, FullyStretchedGoalIsReachedAndKeepsItsSwivel) {
  const Skeleton s = make_humanoid();
  const ArmJoints joints = arm_of(s, "_R");
  const ArmChain chain = *ArmChain::build(s, joints);
  const glm::vec3 root = rest_root(s);
  const std::vector<glm::quat> reference = rest_rotations(s);
  const glm::vec3 shoulder = joint_world(s, reference, root, joints.shoulder).position;
  const glm::vec3 direction = glm::normalize(glm::vec3(-0.5f, 0.3f, 0.8f));
  for (float swivel : {-2.5f, -0.7f, 0.0f, 1.0f, 3.0f}) {
    const glm::vec3 goal = shoulder + direction * 0.53f;
    const ArmIkOutput out = solve(chain, ArmLimits::unlimited(), reference, root, goal, glm::quat(1, 0, 0, 0), swivel);
    EXPECT_EQ(out.status, ArmIkStatus::kReached) << out.reason;
    const std::vector<glm::quat> result = applied(chain, reference, out);
    EXPECT_LT(glm::length(joint_world(s, result, root, joints.wrist).position - goal), 1e-5f);
    EXPECT_LT(angle_diff(extract_swivel(chain, result, root), swivel), 1e-3f) << "straight arm: bend direction";
  }
}

TEST(ArmIk, LimitsAreRespectedAndTheNearestValidSwivelIsTaken) {
  const Skeleton s = make_humanoid();
  const ArmJoints joints = arm_of(s, "_R");
  const ArmChain chain = *ArmChain::build(s, joints);
  const glm::vec3 root = rest_root(s);
  const ArmLimits limits = ArmLimits::humanoid();
  // Goals from postures within limits, with a random swivel request: valid swivels exist.
  ArmSampler sampler{&s, &chain, limits, 20.0f, 120.0f};
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> any_swivel(-kPi, kPi);
  int adjusted = 0;
  for (int i = 0; i < 300; ++i) {
    const std::vector<glm::quat> target = sampler.sample(rest_rotations(s), rng);
    const test::JointWorld goal = joint_world(s, target, root, joints.wrist);
    const float requested = any_swivel(rng);
    std::vector<glm::quat> reference = target;  // the target's body, the arm at rest
    for (int j : {joints.shoulder, joints.elbow, joints.wrist}) reference[j] = s.rest_local[j].rotation;
    const ArmIkOutput out = solve(chain, limits, reference, root, goal.position, goal.rotation, requested);
    ASSERT_EQ(out.status, ArmIkStatus::kReached) << out.reason;
    const std::vector<glm::quat> result = applied(chain, reference, out);
    EXPECT_LT(measure_arm_limits(chain, limits, result).violation_deg, 1e-3f);
    EXPECT_LT(glm::length(joint_world(s, result, root, joints.wrist).position - goal.position), 1e-5f);
    if (!out.swivel_adjusted) {
      EXPECT_LT(angle_diff(out.swivel, requested), 1e-5f);
      continue;
    }
    ++adjusted;
    // Every swivel closer to the request violates a limit (checked on a 0.5 degree grid with an
    // unconstrained solve).
    const float distance = angle_diff(out.swivel, requested);
    for (float step = 0.0f; step < distance - radians(0.5f); step += radians(0.5f)) {
      for (float sign : {1.0f, -1.0f}) {
        const float phi = requested + sign * step;
        const ArmIkOutput free = solve(chain, ArmLimits::unlimited(), reference, root, goal.position, goal.rotation, phi);
        EXPECT_GT(measure_arm_limits(chain, limits, applied(chain, reference, free)).violation_deg, 0.0f)
            << "goal " << i << ": swivel " << phi << " is valid and closer than " << out.swivel;
      }
    }
  }
  EXPECT_GT(adjusted, 30) << "the search was exercised";
}

TEST(ArmIk, NoValidSwivelReportsLimited) {
  const Skeleton s = make_humanoid();
  const ArmJoints joints = arm_of(s, "_R");
  const ArmChain chain = *ArmChain::build(s, joints);
  const glm::vec3 root = rest_root(s);
  ArmLimits limits;
  limits.wrist_swing_max_deg = 5.0f;  // the hand may barely move
  limits.wrist_twist_min_deg = -5.0f;
  limits.wrist_twist_max_deg = 5.0f;
  const glm::vec3 shoulder = joint_world(s, rest_rotations(s), root, joints.shoulder).position;
  // Wrist straight ahead with the palm turned 120 degrees: the forearm cannot follow.
  const glm::vec3 goal = shoulder + glm::vec3(0, 0, 0.45f);
  const glm::quat rotation = glm::angleAxis(radians(120.0f), glm::vec3(1, 0, 0));
  const ArmIkOutput out = solve(chain, limits, rest_rotations(s), root, goal, rotation, 0.0f);
  EXPECT_EQ(out.status, ArmIkStatus::kLimited);
  EXPECT_GT(out.limit_violation_deg, 0.0f);
  EXPECT_STRNE(out.reason, "");
  // Position is still met; the least violation is no worse than any sampled swivel.
  const std::vector<glm::quat> result = applied(chain, rest_rotations(s), out);
  EXPECT_LT(glm::length(joint_world(s, result, root, joints.wrist).position - goal), 1e-5f);
  for (int k = 0; k < 72; ++k) {
    const ArmIkOutput free = solve(chain, ArmLimits::unlimited(), rest_rotations(s), root, goal, rotation, radians(5.0f * k));
    EXPECT_GE(measure_arm_limits(chain, limits, applied(chain, rest_rotations(s), free)).violation_deg,
              out.limit_violation_deg - 1e-2f);
  }
}

TEST(ArmIk, ChainBuildRejectsBadJointsNamingThem) {
  const Skeleton s = make_humanoid();
  Result<ArmChain> bad = ArmChain::build(s, {*s.find("upperArm_R"), *s.find("hand_R"), *s.find("index_R")});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("hand_R"), std::string::npos) << bad.error().message;
  Result<ArmChain> range = ArmChain::build(s, {1, 2, 99});
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.error().message.find("wrist"), std::string::npos);
}

TEST(ArmIk, JobValidateRejectsMissingInputs) {
  const Skeleton s = make_humanoid();
  const ArmChain chain = *ArmChain::build(s, arm_of(s, "_R"));
  ArmIkOutput out;
  ArmIkJob job;
  job.chain = &chain;
  job.output = &out;
  EXPECT_FALSE(job.Validate()) << "no pose";
  std::vector<glm::quat> pose = rest_rotations(s);
  job.local_rotations = pose;
  EXPECT_TRUE(job.Validate());
  job.output = nullptr;
  EXPECT_FALSE(job.Run());
}

TEST(ArmLimits, JsonOverridesDefaultsAndNamesBadFields) {
  Result<ArmLimits> limits = parse_arm_limits(R"({"elbow_flexion_max_deg": 140, "wrist_twist_min_deg": -60})", "robot.json");
  ASSERT_TRUE(limits.ok()) << limits.error().message;
  EXPECT_EQ(limits->elbow_flexion_max_deg, 140.0f);
  EXPECT_EQ(limits->wrist_twist_min_deg, -60.0f);
  EXPECT_EQ(limits->shoulder_swing_max_deg, ArmLimits{}.shoulder_swing_max_deg);

  Result<ArmLimits> unknown = parse_arm_limits(R"({"elbow_max": 140})", "robot.json");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("robot.json"), std::string::npos);
  EXPECT_NE(unknown.error().message.find("elbow_max"), std::string::npos);
  EXPECT_FALSE(parse_arm_limits(R"({"elbow_flexion_max_deg": "x"})", "a.json").ok());
  EXPECT_FALSE(parse_arm_limits("{not json", "a.json").ok());
  Result<ArmLimits> empty_range = parse_arm_limits(R"({"wrist_twist_min_deg": 10, "wrist_twist_max_deg": -10})", "a.json");
  ASSERT_FALSE(empty_range.ok());
  EXPECT_NE(empty_range.error().message.find("wrist_twist"), std::string::npos);
}

}  // namespace
}  // namespace dx

// Calibration and mapping against ground truth: sensors strapped at random mountings on a
// character posed at random must give back the sensed joints' rotations exactly.
#include <random>

#include <gtest/gtest.h>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/humanoid.hpp"
#include "deixis/asset/gltf_import.hpp"
#include "deixis/core/quat.hpp"
#include "deixis/vest/mapping.hpp"
#include "ik/arm_fixtures.hpp"

namespace {

using namespace dx;
using namespace dx::vest;

const char* kPaperVest = R"({"name": "test", "heading_site": "spine", "sites": [
  {"site": "spine", "frame": "miniahrs"}, {"site": "head", "frame": "miniahrs"},
  {"site": "right_upper_arm", "frame": "miniahrs"}, {"site": "right_forearm", "frame": "enu"},
  {"site": "right_hand", "frame": "threespace"}]})";

// A performer: the character's skeleton, a heading at calibration and a mounting per sensor.
struct Performer {
  Skeleton skeleton;
  std::vector<SiteBinding> sites;
  std::vector<glm::quat> rest_model;
  glm::quat heading{1, 0, 0, 0};
  std::vector<glm::quat> mounting;

  explicit Performer(bool random_rest, float heading_deg = 0, float mount_deg = 0, unsigned seed = 3) {
    test::HumanoidSpec spec;
    spec.random_rest = random_rest;
    skeleton = test::make_humanoid(spec);
    auto vest = parse_vest(kPaperVest, "test");
    EXPECT_TRUE(vest);
    auto bound = bind_vest(*vest, skeleton, {});
    EXPECT_TRUE(bound) << bound.error().message;
    sites = *bound;
    rest_model = model_rotations(skeleton, Pose::rest(skeleton).local_rotations);
    heading = glm::angleAxis(glm::radians(heading_deg), glm::vec3(0, 1, 0));
    std::mt19937 rng(seed);
    for (size_t i = 0; i < sites.size(); ++i) {
      const glm::vec3 axis = glm::normalize(glm::vec3(test::random_rotation(rng) * glm::vec3(1, 0, 0)));
      mounting.push_back(glm::angleAxis(glm::radians(mount_deg), axis));
    }
  }
  // What each sensor reads with the body in `local` (the sensor turns with its bone).
  std::vector<SiteReading> read(const std::vector<glm::quat>& local) const {
    const std::vector<glm::quat> model = model_rotations(skeleton, local);
    std::vector<SiteReading> readings;
    for (size_t i = 0; i < sites.size(); ++i) {
      const glm::quat in_character = heading * model[size_t(sites[i].joint)] * mounting[i];
      readings.push_back({from_character(sites[i].frame, in_character), true});
    }
    return readings;
  }
  std::vector<glm::quat> rest() const { return Pose::rest(skeleton).local_rotations; }
  std::vector<glm::quat> random_pose(unsigned seed) const {
    std::mt19937 rng(seed);
    std::vector<glm::quat> local = rest();
    for (glm::quat& q : local) q = glm::normalize(q * glm::slerp(glm::quat(1, 0, 0, 0), test::random_rotation(rng), 0.4f));
    return local;
  }
  Calibration calibrate(HeadingMode mode) const {
    Calibration calibration;
    const std::vector<SiteReading> t_pose = read(rest());
    CalibrationJob job{sites, t_pose, mode, 0, &calibration};
    EXPECT_TRUE(job.Run().ok());
    return calibration;
  }
  // Maps `readings` starting from the rest pose; returns the model rotations.
  std::vector<glm::quat> map(const Calibration& calibration, const std::vector<SiteReading>& readings) const {
    std::vector<glm::quat> local = rest();
    const std::vector<float> shares = chain_shares(skeleton);
    MappingJob job{&skeleton, rest_model, sites, readings, &calibration, shares, local};
    const Status status = job.Run();
    EXPECT_TRUE(status.ok()) << status.message();
    return model_rotations(skeleton, local);
  }
  float worst_error_deg(const std::vector<glm::quat>& mapped, const std::vector<glm::quat>& truth_local) const {
    const std::vector<glm::quat> truth = model_rotations(skeleton, truth_local);
    float worst = 0;
    for (const SiteBinding& s : sites) worst = std::max(worst, rotation_distance_deg(mapped[size_t(s.joint)], truth[size_t(s.joint)]));
    return worst;
  }
};

TEST(VestMapping, NorthCalibrationRecoversSensedJointsDespiteMounting) {
  for (bool random_rest : {false, true}) {
    SCOPED_TRACE(random_rest ? "random rest rotations" : "T-pose rest");
    const Performer performer(random_rest, 0.0f, 25.0f);
    const Calibration calibration = performer.calibrate(HeadingMode::North);
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const std::vector<glm::quat> truth = performer.random_pose(seed);
      EXPECT_LT(performer.worst_error_deg(performer.map(calibration, performer.read(truth)), truth), 0.05f);
    }
  }
}

TEST(VestMapping, UnknownHeadingIsWrongWithoutResetAndRightWithSensorHeading) {
  const Performer performer(false, 70.0f, 0.0f);  // faces 70 degrees off North, sensors aligned
  const std::vector<glm::quat> truth = performer.random_pose(11);
  const std::vector<SiteReading> readings = performer.read(truth);
  EXPECT_GT(performer.worst_error_deg(performer.map(performer.calibrate(HeadingMode::North), readings), truth), 5.0f);
  EXPECT_LT(performer.worst_error_deg(performer.map(performer.calibrate(HeadingMode::Sensor), readings), truth), 0.05f);
}

TEST(VestMapping, ArmsDownPoseRemovesTheHeadingSensorsMountingError) {
  Performer performer(false, 40.0f, 0.0f);
  performer.mounting[0] = glm::angleAxis(glm::radians(8.0f), glm::vec3(0, 1, 0));  // spine sensor turned 8 deg on the back
  Calibration calibration = performer.calibrate(HeadingMode::Sensor);
  const std::vector<glm::quat> truth = performer.random_pose(5);
  const float before = performer.worst_error_deg(performer.map(calibration, performer.read(truth)), truth);
  EXPECT_GT(before, 2.0f);
  // The second pose: arms hanging down, a rotation about the forward axis from the T-pose.
  auto expected = second_pose_rotations("arms_down", performer.sites, performer.skeleton);
  ASSERT_TRUE(expected) << expected.error().message;
  std::vector<glm::quat> arms_down = performer.rest();
  const std::vector<glm::quat> rest_model = performer.rest_model;
  const int upper = performer.sites[2].joint;
  const int parent = performer.skeleton.parents[size_t(upper)];
  // Local rotation that turns the upper arm's model rotation by expected[2] (world).
  arms_down[size_t(upper)] = glm::inverse(rest_model[size_t(parent)]) * (*expected)[2] * rest_model[size_t(upper)];
  const std::vector<SiteReading> second = performer.read(arms_down);  // a span does not keep a temporary alive
  MountingCalibrationJob mount{performer.sites, second, *expected, &calibration};
  const Status status = mount.Run();
  ASSERT_TRUE(status.ok()) << status.message();
  const float after = performer.worst_error_deg(performer.map(calibration, performer.read(truth)), truth);
  EXPECT_LT(after, 0.1f);
}

TEST(VestMapping, ArmsForwardFromTPoseIsRefusedAsCarryingNoHeading) {
  Performer performer(false, 30.0f);
  Calibration calibration = performer.calibrate(HeadingMode::Sensor);
  std::vector<glm::quat> expected(performer.sites.size(), glm::quat(1, 0, 0, 0));
  for (size_t i = 2; i < 5; ++i) expected[i] = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0));
  std::vector<glm::quat> pose = performer.rest();
  const int upper = performer.sites[2].joint;
  pose[size_t(upper)] = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0)) * pose[size_t(upper)];
  const std::vector<SiteReading> second = performer.read(pose);
  MountingCalibrationJob mount{performer.sites, second, expected, &calibration};
  const Status status = mount.Run();
  ASSERT_FALSE(status.ok()) << "heading " << glm::degrees(glm::angle(calibration.heading));
  EXPECT_NE(status.message().find("says nothing about the heading"), std::string::npos) << status.message();
}

TEST(VestMapping, FreeHeadingKeepsTheCharacterFacingWhenThePerformerTurns) {
  const Performer performer(false, 0.0f, 0.0f);
  const Calibration calibration = performer.calibrate(HeadingMode::Free);
  const std::vector<glm::quat> truth = performer.random_pose(2);
  Performer turned = performer;
  turned.heading = glm::angleAxis(glm::radians(55.0f), glm::vec3(0, 1, 0));  // the whole body turned (or drifted)
  const std::vector<glm::quat> mapped = performer.map(calibration, turned.read(truth));
  // Every site relative to the heading site is right; the heading site keeps facing forward.
  const std::vector<glm::quat> want = model_rotations(performer.skeleton, truth);
  const int spine = performer.sites[0].joint, head = performer.sites[1].joint;
  EXPECT_LT(rotation_distance_deg(glm::inverse(mapped[size_t(spine)]) * mapped[size_t(head)],
                                  glm::inverse(want[size_t(spine)]) * want[size_t(head)]), 0.05f);
}

TEST(VestMapping, UnsensedNeckBendsPartWayInsteadOfKinking) {
  const Performer performer(false);
  const Calibration calibration = performer.calibrate(HeadingMode::North);
  std::vector<glm::quat> truth = performer.rest();
  const int head = performer.sites[1].joint;
  truth[size_t(head)] = glm::angleAxis(glm::radians(40.0f), glm::vec3(1, 0, 0));  // nod 40 degrees at the head
  const std::vector<glm::quat> mapped = performer.map(calibration, performer.read(truth));
  const int neck = performer.skeleton.parents[size_t(head)];
  const float neck_deg = rotation_distance_deg(mapped[size_t(neck)], performer.rest_model[size_t(neck)]);
  EXPECT_NEAR(neck_deg, 0.4f * 40.0f, 0.5f);  // the neck's documented share
  EXPECT_LT(rotation_distance_deg(mapped[size_t(head)], model_rotations(performer.skeleton, truth)[size_t(head)]), 0.05f);
}

// The body bows 30 degrees at the hips with the spine straight: the spine sensor alone must
// turn the pelvis with it (nothing anchors the pelvis in the world), so the chest, the
// shoulders and the hands stay where they are on the performer.
TEST(VestMapping, UnsensedPelvisTurnsWithTheSpineSensor) {
  const Performer performer(false);
  const Calibration calibration = performer.calibrate(HeadingMode::North);
  std::vector<glm::quat> truth = performer.rest();
  const int spine = performer.sites[0].joint;
  const int hips = performer.skeleton.parents[size_t(spine)];
  truth[size_t(hips)] = glm::angleAxis(glm::radians(30.0f), glm::vec3(1, 0, 0)) * truth[size_t(hips)];
  const std::vector<glm::quat> mapped = performer.map(calibration, performer.read(truth));
  const std::vector<glm::quat> want = model_rotations(performer.skeleton, truth);
  EXPECT_LT(rotation_distance_deg(mapped[size_t(hips)], want[size_t(hips)]), 0.05f);
  const int chest = performer.skeleton.parents[size_t(performer.skeleton.parents[size_t(performer.sites[2].joint)])];
  EXPECT_LT(rotation_distance_deg(mapped[size_t(chest)], want[size_t(chest)]), 0.05f);
}

// Joints above the hips (a BVH's joint_Root) are no body part: they keep their pose, so the
// body turns about the pelvis and not about the floor under it.
TEST(VestMapping, JointsAboveTheHipsKeepTheirPose) {
  const Performer performer(false);
  Skeleton boxed;  // the humanoid under a container joint at the floor
  boxed.joint_names = {"joint_Root"};
  boxed.parents = {Skeleton::kNoParent};
  boxed.rest_local = {Transform{}};
  for (size_t j = 0; j < performer.skeleton.size(); ++j) {
    boxed.joint_names.push_back(performer.skeleton.joint_names[j]);
    boxed.parents.push_back(performer.skeleton.parents[j] + 1);
    boxed.rest_local.push_back(performer.skeleton.rest_local[j]);
  }
  ASSERT_TRUE(boxed.validate().ok());
  const std::vector<float> shares = chain_shares(boxed);
  EXPECT_EQ(shares[0], 0.0f) << "the container";
  EXPECT_EQ(shares[1], 1.0f) << "the hips";
  EXPECT_EQ(chain_share("rightShoulder"), 0.0f);
  EXPECT_EQ(chain_share("neck"), 0.4f);
}

// The arm raised 80 degrees from the T-pose: without a shoulder sensor the clavicle stays with
// the chest (its documented share is 0), the upper arm takes the whole rotation.
TEST(VestMapping, UnsensedClavicleStaysWithTheChest) {
  const Performer performer(false);
  const Calibration calibration = performer.calibrate(HeadingMode::North);
  std::vector<glm::quat> truth = performer.rest();
  const int upper = performer.sites[2].joint;
  truth[size_t(upper)] = glm::angleAxis(glm::radians(80.0f), glm::vec3(0, 0, -1)) * truth[size_t(upper)];
  const std::vector<glm::quat> mapped = performer.map(calibration, performer.read(truth));
  const std::vector<glm::quat> want = model_rotations(performer.skeleton, truth);
  const int clavicle = performer.skeleton.parents[size_t(upper)];
  EXPECT_LT(rotation_distance_deg(mapped[size_t(clavicle)], want[size_t(clavicle)]), 0.05f);
  EXPECT_LT(rotation_distance_deg(mapped[size_t(upper)], want[size_t(upper)]), 0.05f);
}

TEST(VestMapping, SilentSensorAtCalibrationIsNamedAndNothingIsApplied) {
  const Performer performer(false);
  std::vector<SiteReading> readings = performer.read(performer.rest());
  readings[3].valid = false;
  Calibration calibration;
  calibration.reference = {glm::quat(1, 0, 0, 0)};
  CalibrationJob job{performer.sites, readings, HeadingMode::North, 0, &calibration};
  const Status status = job.Run();
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("site 'right_forearm' has no reading"), std::string::npos) << status.message();
  EXPECT_FALSE(calibration.calibrated);
  EXPECT_EQ(calibration.reference.size(), 1u);
}

TEST(VestMapping, NonUnitOrNanReadingsAreRefused) {
  const Performer performer(false);
  const Calibration calibration = performer.calibrate(HeadingMode::North);
  std::vector<SiteReading> readings = performer.read(performer.rest());
  readings[1].sensor = glm::quat(std::nanf(""), 0, 0, 1);
  std::vector<glm::quat> local = performer.rest();
  const std::vector<glm::quat> before = local;
  MappingJob job{&performer.skeleton, performer.rest_model, performer.sites, readings, &calibration, {}, local};
  const Status status = job.Run();
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("site 'head': the reading is not a unit quaternion"), std::string::npos) << status.message();
  EXPECT_EQ(local, before);
}

TEST(VestMapping, MissingRoleIsNamed) {
  Skeleton arm_only = test::make_humanoid();
  auto vest = parse_vest(R"({"sites": [{"site": "left_foot"}]})", "v.json");
  ASSERT_TRUE(vest);
  auto bound = bind_vest(*vest, arm_only, {});
  ASSERT_FALSE(bound);
  EXPECT_NE(bound.error().message.find("site 'left_foot': the character has no joint for role 'leftFoot'"), std::string::npos)
      << bound.error().message;
}

// mean_readings(): per site the mean of its valid samples, whichever sign each quaternion has;
// a site silent in every sample stays invalid.
TEST(VestMapping, MeanReadingsAverageEachSitesValidSamples) {
  const glm::vec3 axis = glm::normalize(glm::vec3(1, 2, 3));
  const glm::quat a = glm::angleAxis(glm::radians(10.0f), axis), b = glm::angleAxis(glm::radians(20.0f), axis);
  const std::vector<std::vector<SiteReading>> samples = {
      {{a, true}, {a, false}}, {{-b, true}, {b, false}}, {{glm::quat(1, 0, 0, 0), false}, {a, false}}};
  const std::vector<SiteReading> mean = mean_readings(samples);
  ASSERT_EQ(mean.size(), 2u);
  EXPECT_TRUE(mean[0].valid);
  EXPECT_LT(rotation_distance_deg(mean[0].sensor, glm::angleAxis(glm::radians(15.0f), axis)), 0.01f);
  EXPECT_FALSE(mean[1].valid);
  EXPECT_TRUE(mean_readings({}).empty());
}

}  // namespace

namespace {

// Each arm bone's direction (its joint to the joint it points at) in the pose `local`.
std::vector<glm::vec3> arm_bone_directions(const dx::Skeleton& s, const std::vector<glm::quat>& local) {
  dx::Pose pose = dx::Pose::rest(s);
  pose.local_rotations = local;
  const std::vector<glm::mat4> model = dx::model_matrices(s, pose);
  auto mapping = dx::map_humanoid(s);
  EXPECT_TRUE(mapping) << mapping.error().message;
  std::vector<glm::vec3> out;
  for (const auto& [from, to] : {std::pair{"leftUpperArm", "leftLowerArm"}, {"leftLowerArm", "leftHand"},
                                 {"rightUpperArm", "rightLowerArm"}, {"rightLowerArm", "rightHand"}}) {  // not the hands: kept
    const int a = *mapping->joint(from), b = *mapping->joint(to);
    out.push_back(glm::normalize(glm::vec3(model[size_t(b)][3]) - glm::vec3(model[size_t(a)][3])));
  }
  return out;
}

// The upper arms and forearms of `turned` point out sideways (left +X, right -X); every other
// joint, the hands included, keeps its rest rotation.
void expect_t_pose(const Skeleton& s, const std::vector<glm::quat>& turned, const std::string& what) {
  const std::vector<glm::vec3> bones = arm_bone_directions(s, turned);
  for (size_t i = 0; i < bones.size(); ++i) {
    const glm::vec3 sideways(i < 2 ? 1.0f : -1.0f, 0.0f, 0.0f);
    EXPECT_GT(glm::dot(bones[i], sideways), std::cos(glm::radians(0.3f))) << what << ": arm bone " << i;
  }
  auto mapping = map_humanoid(s);
  ASSERT_TRUE(mapping);
  for (const char* role : {"hips", "spine", "chest", "neck", "head", "leftShoulder", "rightShoulder", "leftHand", "rightHand"}) {
    const int j = *mapping->joint(role);
    EXPECT_GT(std::fabs(glm::dot(turned[size_t(j)], s.rest_local[size_t(j)].rotation)), 1.0f - 1e-6f) << what << ": " << role;
  }
}

// An A-pose character calibrates as a T-pose: tpose_local_rotations turns its arms out
// sideways, whatever its joint frames; the other joints keep their rest.
TEST(VestMapping, TPoseOfAnAPoseCharacterTurnsOnlyItsArmsOutSideways) {
  for (bool random_frames : {false, true}) {
    test::HumanoidSpec spec;
    spec.random_rest = random_frames;
    Skeleton s = test::make_humanoid(spec);
    expect_t_pose(s, tpose_local_rotations(s), "T-pose rest");
    // Arms 40 deg down, as an A-pose: each upper arm's rest turned about the model Z axis.
    auto mapping = map_humanoid(s);
    ASSERT_TRUE(mapping);
    const std::vector<glm::quat> model = model_rotations(s, Pose::rest(s).local_rotations);
    for (const auto& [role, deg] : {std::pair{"leftUpperArm", -40.0f}, {"rightUpperArm", 40.0f}}) {
      const int j = *mapping->joint(role);
      const glm::quat parent = model[size_t(s.parents[size_t(j)])];
      s.rest_local[size_t(j)].rotation =
          glm::inverse(parent) * glm::angleAxis(glm::radians(deg), glm::vec3(0, 0, 1)) * model[size_t(j)];
    }
    EXPECT_LT(arm_bone_directions(s, Pose::rest(s).local_rotations)[0].x, 0.8f) << "the arms are not down";
    expect_t_pose(s, tpose_local_rotations(s), random_frames ? "A-pose, random joint frames" : "A-pose");
  }
}

// The trainer's rest is its T-pose: the runtime's vest mapping of the trainer is what it was.
TEST(VestMapping, TheTrainersTPoseIsItsRest) {
  auto trainer = load_gltf(std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb");
  ASSERT_TRUE(trainer) << trainer.error().message;
  const Skeleton& s = trainer->skeleton;
  const std::vector<glm::quat> turned = tpose_local_rotations(s);
  for (size_t j = 0; j < s.size(); ++j)
    EXPECT_GT(std::fabs(glm::dot(turned[j], s.rest_local[j].rotation)), 1.0f - 1e-6f) << s.joint_names[j];
}

}  // namespace

// Motion mirroring: joint pairing, the symmetric fast path (swap + negate x and w), the
// rest-delta path on skeletons with non-symmetric joint frames, and failure on asymmetric rests.
// The property checked everywhere: FK positions of the mirrored motion at joint mirror[j] are
// the X-reflected FK positions of the original at joint j.
#include <gtest/gtest.h>

#include <random>

#include "arm_fixtures.hpp"
#include "deixis/core/quat.hpp"
#include "motion_mirror.hpp"

namespace dx {
namespace {

using test::HumanoidSpec;
using test::make_humanoid;

Motion random_motion(const Skeleton& skeleton, size_t frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  Motion motion;
  motion.name = "wave";
  motion.frame_rate = 30.0f;
  motion.resize(frames, skeleton.size());
  for (size_t f = 0; f < frames; ++f) {
    motion.root_translations[f] = Pose::rest(skeleton).root_translation + glm::vec3(u(rng), u(rng), u(rng));
    for (size_t j = 0; j < skeleton.size(); ++j) motion.frame_rotations(f)[j] = test::random_rotation(rng);
  }
  return motion;
}

std::vector<glm::mat4> frame_model(const Skeleton& skeleton, const Motion& motion, size_t frame) {
  return model_matrices(skeleton, motion.frame(frame));
}

// Worst |FK(mirrored)[mirror[j]] - reflect(FK(original)[j])| over all frames and joints, and the
// same for model rotations (degrees).
std::pair<float, float> mirror_error(const Skeleton& skeleton, const JointPairing& pairing, const Motion& original,
                                     const Motion& mirrored, bool check_rotations) {
  float position = 0.0f, rotation = 0.0f;
  for (size_t f = 0; f < original.frame_count(); ++f) {
    const std::vector<glm::mat4> a = frame_model(skeleton, original, f);
    const std::vector<glm::mat4> b = frame_model(skeleton, mirrored, f);
    for (size_t j = 0; j < skeleton.size(); ++j) {
      const int m = pairing.mirror[j];
      position = std::max(position, glm::length(position_of(b[m]) - mirror_vector(position_of(a[j]))));
      if (check_rotations)
        rotation = std::max(rotation, rotation_distance_deg(rotation_of(b[m]), mirror_rotation(rotation_of(a[j]))));
    }
  }
  return {position, rotation};
}

TEST(MirrorPairing, PairsByNamePatternsAndKeepsTheMidLine) {
  for (auto [left, right] : {std::pair{"_L", "_R"}, {".l", ".r"}, {"L", "R"}, {"Left", "Right"}}) {
    HumanoidSpec spec;
    spec.left = left;
    spec.right = right;
    const Skeleton s = make_humanoid(spec);
    Result<JointPairing> pairing = pair_joints(s);
    ASSERT_TRUE(pairing.ok()) << pairing.error().message;
    EXPECT_EQ(pairing->pair_count, 7u) << left;
    EXPECT_EQ(pairing->mirror[*s.find("hips")], *s.find("hips"));
    EXPECT_EQ(pairing->mirror[*s.find("head")], *s.find("head"));
    EXPECT_EQ(pairing->mirror[*s.find(std::string("hand") + left)], *s.find(std::string("hand") + right));
    EXPECT_EQ(pairing->mirror[*s.find(std::string("upperLeg") + right)], *s.find(std::string("upperLeg") + left));
  }
  // Prefix and word forms.
  Skeleton s;
  s.joint_names = {"Hips", "L_Arm", "R_Arm", "mixamorig:LeftHand", "mixamorig:RightHand"};
  s.parents = {-1, 0, 0, 1, 2};
  s.rest_local.resize(5);
  Result<JointPairing> pairing = pair_joints(s);
  ASSERT_TRUE(pairing.ok()) << pairing.error().message;
  EXPECT_EQ(pairing->mirror, (std::vector<int>{0, 2, 1, 4, 3}));
}

TEST(MirrorPairing, RejectsPairsWhoseParentsAreNotMirrored) {
  Skeleton s;
  s.joint_names = {"Hips", "Spine", "Arm_L", "Arm_R"};
  s.parents = {-1, 0, 0, 1};  // Arm_L hangs off Hips, Arm_R off Spine
  s.rest_local.resize(4);
  Result<JointPairing> pairing = pair_joints(s);
  ASSERT_FALSE(pairing.ok());
  EXPECT_NE(pairing.error().message.find("Arm_L"), std::string::npos) << pairing.error().message;
}

TEST(Mirror, SymmetricSkeletonUsesSwapAndMirrorsFkPositions) {
  const Skeleton s = make_humanoid();
  const JointPairing pairing = *pair_joints(s);
  const MirrorSymmetry symmetry = check_mirror_symmetry(s, pairing);
  EXPECT_TRUE(symmetry.frames_symmetric);
  EXPECT_TRUE(symmetry.positions_symmetric);
  const Motion motion = random_motion(s, 20, 1);
  MirrorMethod used = MirrorMethod::kAuto;
  Result<Motion> mirrored = mirror_motion(s, motion, {}, &used);
  ASSERT_TRUE(mirrored.ok()) << mirrored.error().message;
  EXPECT_EQ(used, MirrorMethod::kSwap);
  EXPECT_EQ(mirrored->frame_count(), motion.frame_count());
  EXPECT_EQ(mirrored->name, "wave_mirror");
  const auto [position, rotation] = mirror_error(s, pairing, motion, *mirrored, true);
  EXPECT_LT(position, 1e-5f);
  EXPECT_LT(rotation, 0.01f);
  // The paper's formula, literally: negate x and w of the paired joint's rotation.
  const glm::quat q = motion.frame_rotations(3)[*s.find("hand_L")];
  const glm::quat m = mirrored->frame_rotations(3)[*s.find("hand_R")];
  EXPECT_LT(rotation_distance_deg(m, glm::quat(-q.w, -q.x, q.y, q.z)), 1e-4f);
}

TEST(Mirror, RestDeltaEqualsSwapOnASymmetricSkeleton) {
  const Skeleton s = make_humanoid();
  const Motion motion = random_motion(s, 10, 2);
  MirrorOptions swap, delta;
  swap.method = MirrorMethod::kSwap;
  delta.method = MirrorMethod::kRestDelta;
  const Motion a = *mirror_motion(s, motion, swap);
  const Motion b = *mirror_motion(s, motion, delta);
  for (size_t i = 0; i < a.rotations.size(); ++i) EXPECT_LT(rotation_distance_deg(a.rotations[i], b.rotations[i]), 1e-3f);
}

TEST(Mirror, NonSymmetricFramesUseRestDeltaAndStillMirrorFkPositions) {
  for (float scale : {1.0f, 100.0f}) {
    HumanoidSpec spec;
    spec.random_rest = true;
    spec.scale = scale;
    spec.seed = 17;
    const Skeleton s = make_humanoid(spec);
    const JointPairing pairing = *pair_joints(s);
    const MirrorSymmetry symmetry = check_mirror_symmetry(s, pairing);
    EXPECT_FALSE(symmetry.frames_symmetric);
    EXPECT_TRUE(symmetry.positions_symmetric);
    EXPECT_TRUE(symmetry.offsets_congruent);
    const Motion motion = random_motion(s, 20, 3);
    MirrorMethod used = MirrorMethod::kAuto;
    Result<Motion> mirrored = mirror_motion(s, motion, {}, &used);
    ASSERT_TRUE(mirrored.ok()) << mirrored.error().message;
    EXPECT_EQ(used, MirrorMethod::kRestDelta);
    const auto [position, rotation] = mirror_error(s, pairing, motion, *mirrored, false);
    EXPECT_LT(position, 1e-5f * scale);

    // Negative control: the swap formula is wrong on these frames, and is refused.
    Motion naive = motion;
    for (size_t f = 0; f < motion.frame_count(); ++f)
      for (size_t j = 0; j < s.size(); ++j)
        naive.frame_rotations(f)[pairing.mirror[j]] = mirror_rotation(motion.frame_rotations(f)[j]);
    naive.root_translations = mirrored->root_translations;
    EXPECT_GT(mirror_error(s, pairing, motion, naive, false).first, 0.01f * scale);
    MirrorOptions swap;
    swap.method = MirrorMethod::kSwap;
    Result<Motion> refused = mirror_motion(s, motion, swap);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.error().message.find("rest-delta"), std::string::npos) << refused.error().message;
  }
}

// A rest pose that is itself not a mirror image (as in mocap rests): the sides have equal bones
// but the rest posture is asymmetric. The rest delta alone would copy that asymmetry; the
// per-joint correction must still give reflected positions.
TEST(Mirror, AsymmetricRestPostureWithEqualSidesStillMirrorsFkPositions) {
  HumanoidSpec spec;
  spec.random_rest = true;  // joint frames not mirror images either
  spec.seed = 5;
  const Skeleton base = make_humanoid(spec);
  std::mt19937 rng(31);
  Pose posed = Pose::rest(base);
  for (glm::quat& q : posed.local_rotations) q = test::random_rotation(rng);
  const std::vector<glm::mat4> model = model_matrices(base, posed);
  std::vector<glm::vec3> positions;
  std::vector<glm::quat> rotations;
  for (const glm::mat4& m : model) positions.push_back(position_of(m)), rotations.push_back(rotation_of(m));
  const Skeleton s = test::skeleton_from_model(base.joint_names, base.parents, positions, rotations);
  const JointPairing pairing = *pair_joints(s);
  const MirrorSymmetry symmetry = check_mirror_symmetry(s, pairing);
  EXPECT_FALSE(symmetry.positions_symmetric);
  EXPECT_FALSE(symmetry.frames_symmetric);
  EXPECT_TRUE(symmetry.offsets_congruent) << symmetry.max_offset_mismatch;
  const Motion motion = random_motion(s, 10, 8);
  MirrorMethod used = MirrorMethod::kAuto;
  Result<Motion> mirrored = mirror_motion(s, motion, {}, &used);
  ASSERT_TRUE(mirrored.ok()) << mirrored.error().message;
  EXPECT_EQ(used, MirrorMethod::kRestDelta);
  EXPECT_LT(mirror_error(s, pairing, motion, *mirrored, false).first, 1e-5f);
  // Negative control: the swap formula on this skeleton.
  Motion naive = motion;
  for (size_t f = 0; f < motion.frame_count(); ++f)
    for (size_t j = 0; j < s.size(); ++j)
      naive.frame_rotations(f)[pairing.mirror[j]] = mirror_rotation(motion.frame_rotations(f)[j]);
  naive.root_translations = mirrored->root_translations;
  EXPECT_GT(mirror_error(s, pairing, motion, naive, false).first, 0.01f);
}

// Mirrored rest translations but an asymmetric stored rest posture: FK positions depend only on
// the translations, so the swap formula is exact and is chosen.
TEST(Mirror, SwapNeedsMirroredTranslationsOnly) {
  const Skeleton base = make_humanoid();
  Skeleton s = base;
  std::mt19937 rng(41);
  for (Transform& t : s.rest_local) t.rotation = test::random_rotation(rng);
  const JointPairing pairing = *pair_joints(s);
  EXPECT_TRUE(check_mirror_symmetry(s, pairing).frames_symmetric);
  const Motion motion = random_motion(s, 10, 9);
  MirrorMethod used = MirrorMethod::kAuto;
  const Motion mirrored = *mirror_motion(s, motion, {}, &used);
  EXPECT_EQ(used, MirrorMethod::kSwap);
  const auto [position, rotation] = mirror_error(s, pairing, motion, mirrored, true);
  EXPECT_LT(position, 1e-5f);
  EXPECT_LT(rotation, 0.01f);
}

TEST(Mirror, MirroringTwiceGivesTheOriginalPositions) {
  HumanoidSpec spec;
  spec.random_rest = true;
  const Skeleton s = make_humanoid(spec);
  const Motion motion = random_motion(s, 5, 4);
  const Motion twice = *mirror_motion(s, *mirror_motion(s, motion));
  for (size_t f = 0; f < motion.frame_count(); ++f) {
    const std::vector<glm::mat4> a = frame_model(s, motion, f), b = frame_model(s, twice, f);
    for (size_t j = 0; j < s.size(); ++j) EXPECT_LT(glm::length(position_of(a[j]) - position_of(b[j])), 1e-5f);
  }
}

TEST(Mirror, TrackStaysInOneHemisphere) {
  HumanoidSpec spec;
  spec.random_rest = true;
  const Skeleton s = make_humanoid(spec);
  // A smooth motion: one joint turning slowly.
  Motion motion;
  motion.resize(60, s.size());
  const Pose rest = Pose::rest(s);
  for (size_t f = 0; f < 60; ++f) {
    motion.set_frame(f, rest);
    motion.frame_rotations(f)[*s.find("upperArm_L")] =
        glm::angleAxis(0.1f * f, glm::vec3(0, 0, 1)) * rest.local_rotations[*s.find("upperArm_L")];
  }
  const Motion mirrored = *mirror_motion(s, motion);
  for (size_t f = 1; f < 60; ++f)
    for (size_t j = 0; j < s.size(); ++j)
      EXPECT_GE(glm::dot(mirrored.frame_rotations(f)[j], mirrored.frame_rotations(f - 1)[j]), 0.0f);
}

TEST(Mirror, AsymmetricRestPositionsFailUnlessAllowed) {
  Skeleton s = make_humanoid();
  s.rest_local[*s.find("lowerArm_L")].translation.x += 0.05f;  // a longer left upper arm
  const Motion motion = random_motion(s, 3, 5);
  Result<Motion> refused = mirror_motion(s, motion);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("not mirror images"), std::string::npos) << refused.error().message;
  MirrorOptions options;
  options.allow_asymmetric_rest = true;
  EXPECT_TRUE(mirror_motion(s, motion, options).ok());
}

TEST(Mirror, BadMotionIsRejectedNamingIt) {
  const Skeleton s = make_humanoid();
  Motion motion;
  motion.name = "short";
  motion.resize(2, s.size() - 1);
  Result<Motion> out = mirror_motion(s, motion);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message.find("short"), std::string::npos);
}

TEST(Mirror, ClusterUsesOnePairingForAllMotions) {
  const Skeleton s = make_humanoid();
  const std::vector<Motion> motions = {random_motion(s, 4, 6), random_motion(s, 7, 7)};
  Result<std::vector<Motion>> out = mirror_motions(s, motions);
  ASSERT_TRUE(out.ok()) << out.error().message;
  ASSERT_EQ(out->size(), 2u);
  const JointPairing pairing = *pair_joints(s);
  for (size_t i = 0; i < motions.size(); ++i)
    EXPECT_LT(mirror_error(s, pairing, motions[i], (*out)[i], true).first, 1e-5f);
}

}  // namespace
}  // namespace dx

// Mirroring real characters from ../shared/data (skipped with a reason when absent): Bandai
// motion capture (BVH, centimetres, a rest pose that is not a mirror image) and RobotExpressive
// (glTF, joint frames that are not mirror images, sides of slightly different size).
#include <gtest/gtest.h>

#include <filesystem>

#include "deixis/anim/fk.hpp"
#include "deixis/asset/bvh_import.hpp"
#include "deixis/asset/gltf_import.hpp"
#include "deixis/core/quat.hpp"
#include "motion_mirror.hpp"

namespace dx {
namespace {

const std::string kData = DEIXIS_SHARED_DATA_DIR;

float worst_reflection_error(const Skeleton& s, const JointPairing& pairing, const Motion& a, const Motion& b,
                             size_t stride) {
  float worst = 0.0f;
  for (size_t f = 0; f < a.frame_count(); f += stride) {
    const std::vector<glm::mat4> ma = model_matrices(s, a.frame(f)), mb = model_matrices(s, b.frame(f));
    for (size_t j = 0; j < s.size(); ++j)
      worst = std::max(worst, glm::length(position_of(mb[pairing.mirror[j]]) - mirror_vector(position_of(ma[j]))));
  }
  return worst;
}

int max_depth(const Skeleton& s) {
  std::vector<int> depth(s.size(), 0);
  int out = 0;
  for (size_t j = 0; j < s.size(); ++j) {
    if (s.parents[j] >= 0) depth[j] = depth[s.parents[j]] + 1;
    out = std::max(out, depth[j]);
  }
  return out;
}

TEST(MirrorRealData, BandaiMocapMirrorsToReflectedPositions) {
  const std::string path = kData + "/bvh/bandai/dataset-2_raise-up-right-hand_normal_001.bvh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no Bandai BVH at " << path;
  BvhImportOptions options;
  options.scale = 1.0f;  // keep centimetres: the method is scale invariant
  Result<BvhData> bvh = load_bvh(path, options);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message;
  const Skeleton& s = bvh->skeleton;
  Result<JointPairing> pairing = pair_joints(s);
  ASSERT_TRUE(pairing.ok()) << pairing.error().message;
  EXPECT_EQ(pairing->pair_count, 8u);  // shoulder, upper arm, forearm, hand, upper/lower leg, foot, toes
  const MirrorSymmetry symmetry = check_mirror_symmetry(s, *pairing);
  EXPECT_FALSE(symmetry.frames_symmetric) << "Bandai rest frames are not mirror images";
  EXPECT_TRUE(symmetry.offsets_congruent) << symmetry.max_offset_mismatch;
  MirrorMethod used = MirrorMethod::kAuto;
  Result<Motion> mirrored = mirror_motion(s, bvh->motion, {}, &used);
  ASSERT_TRUE(mirrored.ok()) << mirrored.error().message;
  EXPECT_EQ(used, MirrorMethod::kRestDelta);
  // Exact up to the capture's own left/right bone differences, accumulated along a chain.
  const float bound = symmetry.max_offset_mismatch * float(max_depth(s)) + 1e-3f;
  const float error = worst_reflection_error(s, *pairing, bvh->motion, *mirrored, 7);
  std::printf("  Bandai: worst reflected-position error %.4g cm (bound %.4g cm)\n", error, bound);
  EXPECT_LT(error, bound);
  // Negative control: the swap formula is far off on this skeleton.
  Motion naive = bvh->motion;
  for (size_t f = 0; f < naive.frame_count(); ++f)
    for (size_t j = 0; j < s.size(); ++j)
      naive.frame_rotations(f)[pairing->mirror[j]] = mirror_rotation(bvh->motion.frame_rotations(f)[j]);
  naive.root_translations = mirrored->root_translations;
  EXPECT_GT(worst_reflection_error(s, *pairing, bvh->motion, naive, 7), 10.0f);
}

// Mean over the frames of the angle between joint `ja` of motion a and joint `jb` of motion b.
double mean_local_distance_deg(const Motion& a, int ja, const Motion& b, int jb) {
  double sum = 0.0;
  const size_t frames = std::min(a.frame_count(), b.frame_count());
  for (size_t f = 0; f < frames; ++f) sum += rotation_distance_deg(a.frame_rotations(f)[ja], b.frame_rotations(f)[jb]);
  return frames ? sum / double(frames) : 0.0;
}

// Positions alone leave the twist of a one-child bone free (the neck, whose only child is the
// head). The mirrored takes must differ from each other as the originals do, joint by joint and
// in local rotations, which is what blending and eval loo compare; a twist chosen per frame
// from an ill-posed fit (the neck 90 deg apart between two takes) fails this.
TEST(MirrorRealData, BandaiTakesKeepTheirDifferencesJointByJoint) {
  const std::string dir = kData + "/bvh/bandai/dataset-2_raise-up-left-hand_normal_00";
  if (!std::filesystem::exists(dir + "1.bvh") || !std::filesystem::exists(dir + "2.bvh"))
    GTEST_SKIP() << "no Bandai raise-up-left-hand takes at " << dir << "{1,2}.bvh";
  BvhImportOptions options;
  options.scale = 0.01f;
  Result<BvhData> a = load_bvh(dir + "1.bvh", options), b = load_bvh(dir + "2.bvh", options);
  ASSERT_TRUE(a.ok() && b.ok());
  const Skeleton& s = a->skeleton;
  Result<JointPairing> pairing = pair_joints(s);
  ASSERT_TRUE(pairing.ok()) << pairing.error().message;
  Result<Motion> ma = mirror_motion(s, a->motion), mb = mirror_motion(s, b->motion);
  ASSERT_TRUE(ma.ok() && mb.ok());
  for (size_t j = 0; j < s.size(); ++j) {
    const int m = pairing->mirror[j];
    const double original = mean_local_distance_deg(a->motion, int(j), b->motion, int(j));
    const double mirrored = mean_local_distance_deg(*ma, m, *mb, m);
    EXPECT_NEAR(mirrored, original, 0.05 + 0.01 * original) << s.joint_names[j] << " -> " << s.joint_names[m];
    // Frame to frame, each mirrored joint turns as much as its original.
    for (size_t f = 1; f < a->motion.frame_count(); f += 5) {
      const double step = rotation_distance_deg(a->motion.frame_rotations(f - 1)[j], a->motion.frame_rotations(f)[j]);
      const double mirrored_step = rotation_distance_deg(ma->frame_rotations(f - 1)[m], ma->frame_rotations(f)[m]);
      ASSERT_NEAR(mirrored_step, step, 0.05 + 0.01 * step) << s.joint_names[j] << " frame " << f;
    }
  }
}

TEST(MirrorRealData, RobotExpressiveWaveMirrorsBoneDirections) {
  const std::string path = kData + "/characters/RobotExpressive.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no RobotExpressive at " << path;
  GltfImportOptions options;
  options.decode_images = false;
  Result<Model> model = load_gltf(path, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const Skeleton& s = model->skeleton;
  Result<JointPairing> pairing = pair_joints(s);
  ASSERT_TRUE(pairing.ok()) << pairing.error().message;
  EXPECT_EQ(pairing->mirror[*s.find("UpperArmL")], *s.find("UpperArmR"));
  EXPECT_EQ(pairing->mirror[*s.find("Index2R")], *s.find("Index2L"));
  const Motion* wave = nullptr;
  for (const Motion& m : model->animations)
    if (m.name == "Wave") wave = &m;
  ASSERT_NE(wave, nullptr);
  const MirrorSymmetry symmetry = check_mirror_symmetry(s, *pairing);
  // Its two shoulders differ by about a tenth of a bone: exact mirroring is impossible and
  // refused unless asked for.
  EXPECT_FALSE(symmetry.offsets_congruent);
  EXPECT_FALSE(mirror_motion(s, *wave).ok());
  MirrorOptions allow;
  allow.allow_asymmetric_rest = true;
  Result<Motion> mirrored = mirror_motion(s, *wave, allow);
  ASSERT_TRUE(mirrored.ok()) << mirrored.error().message;
  // The waving right hand becomes a waving left hand: the left palm follows the reflected right
  // palm up to the differences between the two arms' bone lengths, summed along the chain
  // (in model units: the armature scale included). Directions are mirrored; lengths cannot be.
  const int palm_r = *s.find("Palm2R"), palm_l = *s.find("Palm2L");
  const std::vector<glm::mat4> rest = model_matrices(s, Pose::rest(s));
  float length_differences = 0.0f;
  for (int j = palm_r; s.parents[j] >= 0; j = s.parents[j]) {
    const int m = pairing->mirror[j];
    const float scale = glm::length(glm::vec3(rest[s.parents[j]][0]));
    length_differences += scale * std::fabs(glm::length(s.rest_local[j].translation) -
                                            glm::length(s.rest_local[m].translation));
  }
  MirrorOptions swap = allow;
  swap.method = MirrorMethod::kSwap;  // its frames are nearly mirror images: allowed on request
  Result<Motion> swapped = mirror_motion(s, *wave, swap);
  ASSERT_TRUE(swapped.ok()) << swapped.error().message;
  float worst = 0.0f, swap_worst = 0.0f;
  for (size_t f = 0; f < wave->frame_count(); f += 3) {
    const std::vector<glm::mat4> a = model_matrices(s, wave->frame(f)), b = model_matrices(s, mirrored->frame(f)),
                                 c = model_matrices(s, swapped->frame(f));
    const glm::vec3 reflected = mirror_vector(position_of(a[palm_r]));
    worst = std::max(worst, glm::length(position_of(b[palm_l]) - reflected));
    swap_worst = std::max(swap_worst, glm::length(position_of(c[palm_l]) - reflected));
  }
  std::printf("  RobotExpressive Wave: palm error rest delta %.4g, swap %.4g; arm length differences %.4g\n", worst,
              swap_worst, length_differences);
  EXPECT_LT(worst, 1.25f * length_differences + 1e-4f);
  EXPECT_LT(swap_worst, 1.25f * length_differences + 1e-4f);
}

}  // namespace
}  // namespace dx

namespace dx {
namespace {

// The default trainer (content/characters/trainer.glb): symmetric joint frames, so the paper's
// swap formula is chosen and exact.
TEST(MirrorRealData, DefaultTrainerUsesTheSwapFormula) {
  const std::string path = std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no trainer at " << path;
  GltfImportOptions options;
  options.decode_images = false;
  Result<Model> model = load_gltf(path, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const Skeleton& s = model->skeleton;
  Result<JointPairing> pairing = pair_joints(s);
  ASSERT_TRUE(pairing.ok()) << pairing.error().message;
  EXPECT_EQ(pairing->mirror[*s.find("LeftIndexDistal")], *s.find("RightIndexDistal"));
  EXPECT_EQ(pairing->mirror[*s.find("LeftEye")], *s.find("RightEye"));
  EXPECT_TRUE(check_mirror_symmetry(s, *pairing).frames_symmetric);
  Motion motion;
  motion.name = "pose";
  motion.resize(3, s.size());
  for (size_t f = 0; f < 3; ++f) {
    Pose pose = Pose::rest(s);
    pose.local_rotations[*s.find("RightUpperArm")] = glm::angleAxis(0.7f + 0.2f * f, glm::normalize(glm::vec3(0.3f, 1, 0.5f)));
    pose.local_rotations[*s.find("RightLowerArm")] = glm::angleAxis(1.1f, glm::vec3(0, 1, 0));
    pose.local_rotations[*s.find("Spine")] = glm::angleAxis(0.2f, glm::vec3(0, 1, 0));
    motion.set_frame(f, pose);
  }
  MirrorMethod used = MirrorMethod::kAuto;
  Result<Motion> mirrored = mirror_motion(s, motion, {}, &used);
  ASSERT_TRUE(mirrored.ok()) << mirrored.error().message;
  EXPECT_EQ(used, MirrorMethod::kSwap);
  EXPECT_LT(worst_reflection_error(s, *pairing, motion, *mirrored, 1), 1e-5f);
}

}  // namespace
}  // namespace dx

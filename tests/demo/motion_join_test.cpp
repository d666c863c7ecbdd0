// Joining captures into one stream (engine/anim/motion_join.hpp) and `deixis convert --join`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "deixis/anim/motion_join.hpp"
#include "deixis/asset/bvh_import.hpp"
#include "deixis/core/quat.hpp"
#include "gesture/gesture_test_util.hpp"
#include "support/command.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

// Two synthetic gestures of different lengths, the second one walked 2 m along x.
struct TwoClips {
  Skeleton skeleton = test::make_arm_skeleton();
  std::vector<Motion> clips;
  TwoClips() {
    test::GestureSpec a, b;
    a.name = "first";
    b.name = "second";
    b.frames = 75;
    b.stroke = 1.0;
    b.return_end = 2.0;
    b.forward_deg = -30.0f;
    clips = {test::make_gesture_motion(skeleton, a), test::make_gesture_motion(skeleton, b)};
    for (glm::vec3& root : clips[1].root_translations) root.x += 2.0f;
    // ... and holding its forearm bent: its first pose is not the first clip's last.
    const size_t elbow = size_t(*skeleton.find("RightLowerArm"));
    for (size_t f = 0; f < clips[1].frame_count(); ++f)
      clips[1].frame_rotations(f)[elbow] = glm::angleAxis(radians(60.0f), glm::vec3(0, 1, 0)) * clips[1].frame_rotations(f)[elbow];
  }
};

float max_rotation_deg(const Motion& motion, size_t a, size_t b) {
  float worst = 0.0f;
  for (size_t j = 0; j < motion.joint_count; ++j)
    worst = std::max(worst, rotation_distance_deg(motion.frame_rotations(a)[j], motion.frame_rotations(b)[j]));
  return worst;
}

bool same_rotations(const Motion& m, size_t frame, const Motion& clip, size_t clip_frame) {
  return std::equal(m.frame_rotations(frame).begin(), m.frame_rotations(frame).end(),
                    clip.frame_rotations(clip_frame).begin());
}

TEST(JoinMotions, LayoutHoldsAndExactCopies) {
  const TwoClips two;
  auto joined = join_motions(two.skeleton, two.clips, {1.0, 0.5});
  ASSERT_TRUE(joined) << joined.error().message;
  const Motion& m = joined->motion;
  ASSERT_TRUE(m.validate(two.skeleton).ok());
  EXPECT_EQ(m.frame_rate, 30.0f);
  // hold 30 + clip 90 + hold 30 + transition 15 + hold 30 + clip 75 + hold 30
  EXPECT_EQ(m.frame_count(), 300u);
  ASSERT_EQ(joined->clips.size(), 2u);
  EXPECT_EQ(joined->clips[0].name, "first");
  EXPECT_NEAR(joined->clips[0].start_s, 1.0, 1e-9);
  EXPECT_NEAR(joined->clips[0].end_s, 1.0 + 89 / 30.0, 1e-9);
  EXPECT_NEAR(joined->clips[1].start_s, (30 + 90 + 30 + 15 + 30) / 30.0, 1e-9);
  EXPECT_NEAR(joined->clips[1].end_s, joined->clips[1].start_s + 74 / 30.0, 1e-9);
  for (size_t f = 0; f < 30; ++f) EXPECT_TRUE(same_rotations(m, f, two.clips[0], 0)) << "hold before, frame " << f;
  for (size_t f = 0; f < 90; ++f) EXPECT_TRUE(same_rotations(m, 30 + f, two.clips[0], f)) << "clip frame " << f;
  for (size_t f = 120; f < 150; ++f) EXPECT_TRUE(same_rotations(m, f, two.clips[0], 89)) << "hold after, frame " << f;
  for (size_t f = 165; f < 195; ++f) EXPECT_TRUE(same_rotations(m, f, two.clips[1], 0)) << "hold before 2, frame " << f;
  for (size_t f = 0; f < 75; ++f) EXPECT_TRUE(same_rotations(m, 195 + f, two.clips[1], f)) << "clip 2 frame " << f;
}

TEST(JoinMotions, TransitionIsSmoothAndTheRootContinues) {
  const TwoClips two;
  auto joined = join_motions(two.skeleton, two.clips, {1.0, 1.0});
  ASSERT_TRUE(joined);
  const Motion& m = joined->motion;
  const size_t from = 149, to = 180;  // the last held frame before and the first after the transition
  const float total = max_rotation_deg(m, from, to);
  ASSERT_GT(total, 10.0f) << "the clips' end and start poses differ";
  // Minimum jerk: the fastest step is 1.875 x the mean step, the first and last are tiny.
  float fastest = 0.0f;
  for (size_t f = from; f < to; ++f) fastest = std::max(fastest, max_rotation_deg(m, f, f + 1));
  EXPECT_LT(fastest, 1.9f * total / float(to - from));
  EXPECT_LT(max_rotation_deg(m, from, from + 1), 0.05f * total);
  EXPECT_LT(max_rotation_deg(m, to - 1, to), 0.05f * total);
  // The second clip starts where the first ended on the floor, its own height kept.
  const glm::vec3 end_first = m.root_translations[from], start_second = m.root_translations[to];
  EXPECT_NEAR(start_second.x, end_first.x, 1e-5f);
  EXPECT_NEAR(start_second.z, end_first.z, 1e-5f);
  EXPECT_NEAR(start_second.y, two.clips[1].root_translations[0].y, 1e-5f);
  MotionJoinOptions in_place{1.0, 1.0};
  in_place.continue_root = false;
  auto kept = join_motions(two.skeleton, two.clips, in_place);
  ASSERT_TRUE(kept);
  EXPECT_NEAR(kept->motion.root_translations[to].x, two.clips[1].root_translations[0].x, 1e-5f);
}

TEST(JoinMotions, ResamplesToAnotherRate) {
  const TwoClips two;
  MotionJoinOptions options{0.5, 0.5};
  options.frame_rate = 60.0f;
  auto joined = join_motions(two.skeleton, two.clips, options);
  ASSERT_TRUE(joined);
  EXPECT_EQ(joined->motion.frame_rate, 60.0f);
  // 30 + (2 * 89 + 1) + 30 + 30 + 30 + (2 * 74 + 1) + 30
  EXPECT_EQ(joined->motion.frame_count(), 478u);
  EXPECT_NEAR(joined->clips[0].end_s - joined->clips[0].start_s, two.clips[0].duration(), 1e-9);
  // Frame 2k of the 60 fps clip is frame k of the capture.
  EXPECT_TRUE(same_rotations(joined->motion, 30 + 2 * 40, two.clips[0], 40));
}

TEST(JoinMotions, ErrorsNameTheClipOrOption) {
  const TwoClips two;
  auto none = join_motions(two.skeleton, {}, {});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no motions"), std::string::npos);
  auto negative = join_motions(two.skeleton, two.clips, {-1.0, 1.0});
  ASSERT_FALSE(negative);
  EXPECT_NE(negative.error().message.find("rest"), std::string::npos);
  std::vector<Motion> clips = two.clips;
  clips[1].joint_count = 3;
  auto bad = join_motions(two.skeleton, clips, {});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("'second'"), std::string::npos) << bad.error().message;
}

TEST(ConvertJoinCli, WritesTheStreamAsBvh) {
  const fs::path deixis = fs::path(DEIXIS_BIN_DIR) / "deixis";
  if (!fs::exists(deixis)) GTEST_SKIP() << "deixis is not built in " << DEIXIS_BIN_DIR;
  const std::string wave = std::string(DEIXIS_SOURCE_DIR) + "/tests/vest_sim/data/wave.bvh";
  const fs::path out = test::temp_path("deixis_motion_join_test_", "stream.bvh");
  const auto run = [&](const std::string& args) { return test::run_deixis("convert " + args); };
  const test::CommandResult ok =
      run("--join '" + wave + "' '" + wave + "' --rest 0.5 --transition 0.25 --out '" + out.string() + "'");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("2 clips"), std::string::npos) << ok.output;
  auto source = load_bvh(wave);
  auto stream = load_bvh(out.string());
  ASSERT_TRUE(source && stream) << (stream ? "" : stream.error().message);
  EXPECT_EQ(stream->skeleton.joint_names, source->skeleton.joint_names);
  auto expected = join_motions(source->skeleton, std::vector<Motion>{source->motion, source->motion}, {0.5, 0.25});
  ASSERT_TRUE(expected);
  EXPECT_EQ(stream->motion.frame_count(), expected->motion.frame_count());
  EXPECT_NEAR(stream->motion.root_translations.back().y, expected->motion.root_translations.back().y, 1e-3f);
  EXPECT_EQ(run("--join '" + wave + "' --out x.fbx").exit_code, 2);
  EXPECT_EQ(run("'" + wave + "' x.glb --join '" + wave + "' --out '" + out.string() + "'").exit_code, 2);
  EXPECT_EQ(run("--join '" + wave + "'").exit_code, 2);
  EXPECT_EQ(run("--join /nonexistent/a.bvh --out '" + out.string() + "'").exit_code, 1);
  EXPECT_EQ(run("--join '" + wave + "' --rest -1 --out '" + out.string() + "'").exit_code, 2);
  fs::remove(out);
}

}  // namespace
}  // namespace dx

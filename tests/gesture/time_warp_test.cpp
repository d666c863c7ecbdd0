// Time warping: the stroke lands on the common stroke time, the endpoints are preserved, the
// map is piecewise linear in between; align_cluster gives every example one timing.
#include <gtest/gtest.h>

#include "deixis/anim/fk.hpp"
#include "deixis/core/quat.hpp"
#include "deixis/gesture/time_warp.hpp"
#include "gesture/gesture_test_util.hpp"

namespace dx {
namespace {

// One joint rotating about Z at `deg_per_s`: the angle is linear in time, so a warped frame's
// angle tells exactly which source time it sampled.
Motion linear_rotation(size_t frames, float frame_rate, float deg_per_s) {
  Motion m;
  m.name = "spin";
  m.frame_rate = frame_rate;
  m.resize(frames, 1);
  for (size_t f = 0; f < frames; ++f) {
    m.root_translations[f] = {float(f) * 0.01f, 0.0f, 0.0f};
    m.rotations[f] = glm::angleAxis(radians(deg_per_s * float(f) / frame_rate), glm::vec3(0, 0, 1));
  }
  return m;
}

double angle_deg(const glm::quat& q) { return rotation_distance_deg(glm::quat(1, 0, 0, 0), q); }

TEST(TimeWarp, StrokeAndEndpointsLandWhereTheyShould) {
  const Motion source = linear_rotation(50, 30.0f, 60.0f);  // 49/30 s, 60 deg/s: at most 98 deg
  const double source_stroke = 0.7, source_duration = 49.0 / 30.0;
  ClusterTiming timing;
  timing.frame_rate = 30.0f;
  timing.stroke_frame = 30;  // 1.0 s
  timing.frame_count = 61;   // 2.0 s
  Motion out;
  TimeWarpJob job{&source, source_stroke, timing, &out};
  ASSERT_TRUE(job.Validate());
  ASSERT_TRUE(job.Run());
  ASSERT_EQ(out.frame_count(), 61u);
  EXPECT_EQ(out.joint_count, 1u);
  // First and last frames: the source's own.
  EXPECT_NEAR(angle_deg(out.rotations.front()), 0.0, 1e-3);
  EXPECT_NEAR(angle_deg(out.rotations.back()), 60.0 * source_duration, 1e-2);
  EXPECT_NEAR(out.root_translations.back().x, 0.49f, 1e-5f);
  // The stroke frame holds the source at its stroke.
  EXPECT_NEAR(angle_deg(out.rotations[30]), 60.0 * source_stroke, 1e-2);
  // Before the stroke: t -> t * 0.7 / 1.0. After: 0.7 + (t - 1) * (d - 0.7) / 1.0.
  EXPECT_NEAR(angle_deg(out.rotations[15]), 60.0 * 0.5 * 0.7, 1e-2);
  EXPECT_NEAR(angle_deg(out.rotations[45]), 60.0 * (0.7 + 0.5 * (source_duration - 0.7)), 1e-2);
  EXPECT_NEAR(out.root_translations[15].x, 0.35f * 0.3f, 1e-4f);  // 0.35 s of 0.3 m/s
}

TEST(TimeWarp, RejectsStrokeOutsideTheMotion) {
  const Motion source = linear_rotation(30, 30.0f, 10.0f);
  ClusterTiming timing{30.0f, 40, 20};
  Motion out;
  for (double stroke : {0.0, -0.1, source.duration(), source.duration() + 1.0}) {
    TimeWarpJob job{&source, stroke, timing, &out};
    EXPECT_FALSE(job.Run()) << stroke;
  }
  TimeWarpJob at_end{&source, 0.5, ClusterTiming{30.0f, 40, 39}, &out};
  EXPECT_FALSE(at_end.Run());
}

TEST(TimeWarp, CommonTimingIsTheMean) {
  const double strokes[] = {0.6, 1.0};
  const double durations[] = {1.6, 2.4};  // 1.0 s and 1.4 s after the strokes
  auto timing = common_timing(strokes, durations, 30.0f);
  ASSERT_TRUE(timing) << timing.error().message;
  EXPECT_EQ(timing->stroke_frame, 24u);  // 0.8 s
  EXPECT_EQ(timing->frame_count, 24u + 36u + 1u);  // + 1.2 s
  EXPECT_NEAR(timing->stroke_time_s(), 0.8, 1e-9);
  EXPECT_NEAR(timing->duration_s(), 2.0, 1e-9);
  EXPECT_FALSE(common_timing({}, {}, 30.0f));
}

TEST(TimeWarp, AlignClusterGivesOneTiming) {
  const Skeleton skeleton = test::make_arm_skeleton();
  auto rig = make_pointer_rig(skeleton, Arm::kRight);
  ASSERT_TRUE(rig);
  GestureCluster cluster;
  cluster.name = "c";
  cluster.skeleton = skeleton;
  const double strokes[] = {0.9, 1.3, 1.6};
  const int frames[] = {80, 90, 100};
  for (int i = 0; i < 3; ++i) {
    test::GestureSpec spec;
    spec.stroke = strokes[i];
    spec.frames = frames[i];
    spec.return_end = (frames[i] - 8) / 30.0;
    GestureExample example;
    example.name = "e" + std::to_string(i);
    example.skeleton = skeleton;
    example.source = test::make_gesture_motion(skeleton, spec);
    example.source_stroke_time_s = strokes[i];
    cluster.examples.push_back(example);
  }
  ASSERT_TRUE(align_cluster(cluster));
  EXPECT_EQ(cluster.stroke_frame, size_t(std::lround((0.9 + 1.3 + 1.6) / 3 * 30)));
  for (const auto& example : cluster.examples) {
    ASSERT_EQ(example.motion.frame_count(), cluster.frame_count) << example.name;
    // The aligned stroke frame is the source stroke posture: same wrist position.
    const auto at_source = pointing_at(skeleton, *rig, example.source, example.source_stroke_time_s);
    const auto at_aligned = rig->evaluate(model_matrices(skeleton, example.motion.frame(cluster.stroke_frame)));
    EXPECT_LT(glm::length(at_source.wrist_position - at_aligned.wrist_position), 1e-5f) << example.name;
    // Endpoints: the source's first and last frames.
    const auto first = rig->evaluate(model_matrices(skeleton, example.motion.frame(0)));
    const auto source_first = rig->evaluate(model_matrices(skeleton, example.source.frame(0)));
    EXPECT_LT(glm::length(first.wrist_position - source_first.wrist_position), 1e-6f);
  }
}

}  // namespace
}  // namespace dx

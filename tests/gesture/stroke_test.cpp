// Stroke detection on synthetic wrist tracks with a known stroke (clean, with jitter, with a
// hold, a hold that drifts, a stroke at the end), refusals (no movement, monotonic, a drifting
// end, no pause), FK motions and real Bandai mocap.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "deixis/anim/fk.hpp"
#include "deixis/asset/bvh_import.hpp"
#include "deixis/gesture/stroke.hpp"
#include "gesture/gesture_test_util.hpp"

namespace dx {
namespace {

using test::GestureSpec;

// Wrist track of a gesture: rest point + reach * phase along a fixed direction.
std::vector<glm::vec3> track_of(const GestureSpec& g, float reach, float noise_m = 0.0f, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, noise_m);
  std::vector<glm::vec3> track;
  const glm::vec3 rest(-0.2f, 0.8f, 0.0f), dir = glm::normalize(glm::vec3(-0.3f, 0.8f, 0.5f));
  for (int f = 0; f < g.frames; ++f) {
    glm::vec3 p = rest + dir * (reach * float(test::phase_at(g, f / double(g.frame_rate))));
    if (noise_m > 0.0f) p += glm::vec3(noise(rng), noise(rng), noise(rng));
    track.push_back(p);
  }
  return track;
}

struct Detected {
  bool ok = false;
  StrokeResult result;
  std::string reason;
};

Detected detect(const std::vector<glm::vec3>& track, float frame_rate = 30.0f, float arm_length = 0.6f) {
  Detected d;
  DetectStrokeJob job;
  job.wrist_positions = track;
  job.frame_rate = frame_rate;
  job.arm_length = arm_length;
  job.out_result = &d.result;
  job.out_reason = &d.reason;
  d.ok = job.Run();
  return d;
}

TEST(DetectStroke, FindsKnownStrokeOnCleanTrack) {
  for (double stroke : {0.9, 1.3, 1.7}) {
    GestureSpec g;
    g.stroke = stroke;
    const Detected d = detect(track_of(g, 0.5f));
    ASSERT_TRUE(d.ok) << d.reason;
    EXPECT_NEAR(d.result.stroke_time_s, stroke, 1.0 / 30.0) << "stroke " << stroke;
    EXPECT_LT(d.result.outward_peak_frame, d.result.stroke_frame);
    EXPECT_GT(d.result.return_peak_frame, d.result.stroke_frame);
  }
}

TEST(DetectStroke, ToleratesJitter) {
  // Gaussian noise per axis and frame: 2 mm gives raw speed noise of ~0.1 m/s and many false
  // local minima; 3 mm is more than optical mocap has. Near the stroke the hand moves less
  // than the noise, so a few frames of error are expected; the filters keep it bounded.
  double sum_error_frames = 0.0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    GestureSpec g;
    const Detected d2 = detect(track_of(g, 0.5f, 0.002f, seed));
    ASSERT_TRUE(d2.ok) << "seed " << seed << ": " << d2.reason;
    EXPECT_NEAR(d2.result.stroke_time_s, g.stroke, 2.5 / 30.0) << "seed " << seed;
    const Detected d3 = detect(track_of(g, 0.5f, 0.003f, seed));
    ASSERT_TRUE(d3.ok) << "seed " << seed << ": " << d3.reason;
    EXPECT_NEAR(d3.result.stroke_time_s, g.stroke, 3.5 / 30.0) << "seed " << seed;
    sum_error_frames += std::fabs(d3.result.stroke_time_s - g.stroke) * 30.0;
  }
  EXPECT_LT(sum_error_frames / 20.0, 1.5) << "mean error in frames at 3 mm noise";
}

TEST(DetectStroke, HoldGivesArrivalNotMiddle) {
  GestureSpec g;
  g.stroke = 1.0;
  g.hold = 0.6;  // hand stays from 1.0 s to 1.6 s
  g.return_end = 2.6;
  const Detected d = detect(track_of(g, 0.5f, 0.001f));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_GE(d.result.stroke_time_s, g.stroke - 2.0 / 30.0);
  EXPECT_LE(d.result.stroke_time_s, g.stroke + 3.0 / 30.0);  // middle of the hold would be 1.3 s
}

// A plateau a little shorter than a hold (DetectStrokeJob's two filter windows) used to take
// the velocity reversal, which sensor noise slides along the plateau: one frame of plateau
// more or less moved the stroke from the arrival to the end. Now the stroke moves with the
// plateau's length, from the turning point to the arrival: for every hold from none to 0.4 s
// it stays near the arrival and moves by little from one length to the next (with 1 mm of
// noise, before: up to 7.5 frames late and jumps of 6.5 frames; now at most 3.3 and 2.4).
TEST(DetectStroke, StrokeMovesLittleWhenAPlateauGrowsByAFrame) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    double previous = -1.0;
    for (int hold_frames = 0; hold_frames <= 12; ++hold_frames) {
      GestureSpec g;
      g.stroke = 1.0;
      g.hold = hold_frames / 30.0;
      g.return_end = 2.6;
      const Detected d = detect(track_of(g, 0.5f, 0.001f, seed));
      ASSERT_TRUE(d.ok) << d.reason;
      const double frames_late = (d.result.stroke_time_s - g.stroke) * 30.0;
      EXPECT_GT(frames_late, -2.0) << "seed " << seed << ", hold " << hold_frames << " frames";
      EXPECT_LT(frames_late, 3.5) << "seed " << seed << ", hold " << hold_frames << " frames";
      if (previous >= 0.0)
        EXPECT_LT(std::fabs(d.result.stroke_time_s - previous) * 30.0, 2.5)
            << "seed " << seed << ": the stroke jumped when the hold grew to " << hold_frames << " frames";
      previous = d.result.stroke_time_s;
    }
  }
}

TEST(DetectStroke, WorksInCentimetres) {
  GestureSpec g;
  auto track = track_of(g, 0.5f);
  for (auto& p : track) p *= 100.0f;
  const Detected metres = detect(track_of(g, 0.5f));
  const Detected centimetres = detect(track, 30.0f, 60.0f);
  ASSERT_TRUE(metres.ok && centimetres.ok) << centimetres.reason;
  EXPECT_NEAR(metres.result.stroke_time_s, centimetres.result.stroke_time_s, 1e-3);
}

TEST(DetectStroke, RefusesNoMovement) {
  std::vector<glm::vec3> still(60, glm::vec3(0.1f, 1.0f, 0.2f));
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  for (auto& p : still) p += glm::vec3(noise(rng), noise(rng), noise(rng));
  const Detected d = detect(still);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("no movement"), std::string::npos) << d.reason;
}

TEST(DetectStroke, AcceptsAStrokeAtTheEndOfTheMotion) {
  GestureSpec g;
  g.hold = 10.0;  // rises, arrives at 1.3 s and holds there until the clip ends (3 s)
  const Detected d = detect(track_of(g, 0.5f));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_TRUE(d.result.at_end);
  EXPECT_NEAR(d.result.stroke_time_s, g.stroke, 3.0 / 30.0);
}

TEST(DetectStroke, RefusesMonotonicMotion) {
  GestureSpec g;
  g.stroke = 3.4;  // the hand still rises when the clip ends at 3 s: no return, no stop
  g.hold = 10.0;
  const Detected d = detect(track_of(g, 0.5f));
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("monotonic"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("record until"), std::string::npos) << d.reason;  // says what to do
}

// Out (min-jerk, 0.4 s..stroke), then a constant drift along `drift` from the stroke for
// drift_s, then (when return_end > 0) back to the start (min-jerk) while the drift slows down.
std::vector<glm::vec3> drifting_track(double stroke, double drift_s, glm::vec3 drift, double return_end,
                                      int frames = 90) {
  const glm::vec3 rest(-0.2f, 0.8f, 0.0f), out = 0.5f * glm::normalize(glm::vec3(-0.3f, 0.8f, 0.5f));
  const double rise_start = 0.4;
  std::vector<glm::vec3> track;
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    const glm::vec3 held = rest + out + drift * float(std::clamp(t - stroke, 0.0, drift_s));
    if (t <= stroke) {
      track.push_back(rest + out * float(test::min_jerk((t - rise_start) / (stroke - rise_start))));
    } else if (return_end <= 0.0 || t <= stroke + drift_s) {
      track.push_back(held);
    } else {
      // The drift does not stop at once: it slows to nothing over the return.
      const double since = t - stroke - drift_s, duration = return_end - stroke - drift_s;
      const float back = float(test::min_jerk(since / duration));
      const float carried = float(std::max(since * (1.0 - since / duration), 0.0));
      track.push_back(held + (rest - held) * back + drift * carried);
    }
  }
  return track;
}

TEST(DetectStroke, AcceptsAHoldThatDrifts) {
  // Out in 0.6 s (peak 1.56 m/s), a hold drifting sideways at 0.5 m/s for 0.6 s, a slow return
  // (peak about 0.75 m/s): the hand never gets below half the return's peak speed, but it
  // clearly arrived. The stroke is the arrival.
  const Detected d = detect(drifting_track(1.0, 0.6, glm::vec3(0.5f, 0.0f, 0.0f), 2.95));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_TRUE(d.result.drifting_hold);
  // The filtered speed never settles in a drifting hold: the arrival is found a little early.
  EXPECT_NEAR(d.result.stroke_time_s, 1.0, 4.0 / 30.0);
}

TEST(DetectStroke, RefusesAnEndThatKeepsDrifting) {
  // The hand slows down after the outward movement (to 0.15 m/s, under a fifth of its peak) but
  // keeps sliding to the end (0.26 m, half its reach): no hold, no return.
  const Detected d = detect(drifting_track(1.3, 10.0, glm::vec3(0.15f, 0.0f, 0.0f), 0.0));
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("drifts"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("hold the hand still"), std::string::npos) << d.reason;
}

TEST(DetectStroke, RefusesMotionWithoutPause) {
  // A circle at constant speed: the hand goes out and comes back but never slows down.
  std::vector<glm::vec3> circle;
  for (int f = 0; f < 90; ++f) {
    const float a = 2.0f * kPi * f / 89.0f;
    circle.push_back(glm::vec3(0.3f * std::sin(a), 1.0f + 0.3f * (1.0f - std::cos(a)), 0.0f));
  }
  const Detected d = detect(circle);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("no clear stroke"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("pause at the target"), std::string::npos) << d.reason;
}

TEST(DetectStroke, InvalidInputIsReported) {
  std::vector<glm::vec3> two(2, glm::vec3(0.0f));
  const Detected d = detect(two);
  EXPECT_FALSE(d.ok);
  EXPECT_FALSE(d.reason.empty());
}

TEST(DetectStroke, FkMotionOnSkeleton) {
  const Skeleton skeleton = test::make_arm_skeleton();
  auto rig = make_pointer_rig(skeleton, Arm::kRight);
  ASSERT_TRUE(rig) << rig.error().message;
  GestureSpec g;
  g.stroke = 1.1;
  auto result = detect_stroke(skeleton, test::make_gesture_motion(skeleton, g), *rig);
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_NEAR(result->stroke_time_s, g.stroke, 1.0 / 30.0);
}

TEST(DetectStroke, RefusalNamesTheMotion) {
  const Skeleton skeleton = test::make_arm_skeleton();
  auto rig = make_pointer_rig(skeleton, Arm::kRight);
  ASSERT_TRUE(rig);
  GestureSpec g;
  g.name = "lazy_arm";
  g.raise_deg = 0.0f;
  g.forward_deg = 0.0f;
  Motion m = test::make_gesture_motion(skeleton, g);
  // Only the shoulder twitches by half a degree: the wrist moves a few millimetres.
  const int upper = *skeleton.find("RightUpperArm");
  const int lower = *skeleton.find("RightLowerArm");
  for (size_t f = 0; f < m.frame_count(); ++f) {
    m.frame_rotations(f)[lower] = glm::quat(1, 0, 0, 0);
    m.frame_rotations(f)[upper] =
        glm::angleAxis(radians(90.0f + 0.5f * std::sin(f * 0.3f)), glm::vec3(0, 0, 1));
  }
  auto result = detect_stroke(skeleton, m, *rig);
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("lazy_arm"), std::string::npos) << result.error().message;
}

std::vector<std::filesystem::path> bandai_files(const std::string& kind) {
  std::vector<std::filesystem::path> files;
  const std::filesystem::path dir = std::filesystem::path(DEIXIS_SHARED_DATA_DIR) / "bvh" / "bandai";
  std::error_code error;
  if (!std::filesystem::is_directory(dir, error)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().filename().string().find(kind) != std::string::npos) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(DetectStroke, BandaiRaiseUpRightHand) {
  const auto files = bandai_files("raise-up-right-hand");
  if (files.empty()) GTEST_SKIP() << "no raise-up-right-hand BVH in " << DEIXIS_SHARED_DATA_DIR << "/bvh/bandai";
  for (const auto& file : files) {
    for (float scale : {0.01f, 1.0f}) {  // metres and the file's own centimetres
      BvhImportOptions options;
      options.scale = scale;
      auto bvh = load_bvh(file.string(), options);
      ASSERT_TRUE(bvh) << bvh.error().message;
      auto rig = make_pointer_rig(bvh->skeleton, Arm::kRight);
      ASSERT_TRUE(rig) << file << ": " << rig.error().message;
      EXPECT_FALSE(rig->uses_finger) << "Bandai skeletons have no fingers";
      auto stroke = detect_stroke(bvh->skeleton, bvh->motion, *rig);
      ASSERT_TRUE(stroke) << stroke.error().message;
      const double duration = bvh->motion.duration();
      EXPECT_GT(stroke->stroke_time_s, 0.15 * duration) << file;
      EXPECT_LT(stroke->stroke_time_s, 0.85 * duration) << file;
      // A raised hand: at the stroke the wrist is far above where it started.
      const auto track = wrist_track(bvh->skeleton, bvh->motion, rig->chain.hand);
      EXPECT_GT(track[stroke->stroke_frame].y - track.front().y, 0.3f * rig->arm_length) << file;
      EXPECT_LT(stroke->stroke_speed, 0.5f * stroke->outward_peak_speed) << file;
    }
  }
}

}  // namespace
}  // namespace dx

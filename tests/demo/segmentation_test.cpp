// Segmentation of the mapped motion stream (engine/demo/segmentation.hpp): the issue 11 target
// on a stream made from the shared Bandai captures through the simulated vest, each rejection
// reason on synthetic wrist motions, the filters, and the options' JSON and command-line forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/motion_join.hpp"
#include "deixis/asset/bvh_import.hpp"
#include "deixis/demo/segmentation.hpp"
#include "deixis/gesture/stroke.hpp"
#include "deixis/vest/simulated_vest.hpp"
#include "gesture/gesture_test_util.hpp"

namespace dx::demo {
namespace {

// ---- the Bandai stream through the simulated vest -----------------------------------------------

const std::filesystem::path kBandai = std::filesystem::path(DEIXIS_SHARED_DATA_DIR) / "bvh" / "bandai";
constexpr double kClipFrame = 1.0 / 30.0;  // the captures' frame time: the issue's "frames"

std::string bandai_file(const std::string& kind, int take) {
  char name[96];
  std::snprintf(name, sizeof(name), "dataset-2_%s_normal_%03d.bvh", kind.c_str(), take);
  return (kBandai / name).string();
}

struct StreamClip {
  std::string file;
  bool pointing = false;  // raise-up (a pointing-like gesture) or wave (a distractor)
  Motion motion;          // as captured
  double start_s = 0, end_s = 0;  // where it plays in the stream
  double true_start_s = 0, true_end_s = 0;  // the noise-free hand leaves / reaches rest
};


// The noise-free boundaries: the hand's speed (central differences at `hz`) first rises to the
// rest threshold after the hold before the clip, and last falls below it before the hold after.
void find_true_boundaries(const Skeleton& skeleton, const PointerRig& rig, const Motion& joined, float threshold,
                          std::vector<StreamClip>& clips, double rest_s) {
  const double hz = 60.0;
  std::vector<glm::vec3> wrist;
  for (long k = 0; k / hz <= joined.duration(); ++k) {
    const Pose pose = sample(joined, k / hz);
    wrist.push_back(position_of(model_matrices(skeleton, pose)[size_t(rig.chain.hand)]) - pose.root_translation);
  }
  auto speed = [&](long k) { return glm::length(wrist[size_t(k + 1)] - wrist[size_t(k - 1)]) * hz / 2.0; };
  for (StreamClip& clip : clips) {
    long k = std::max(1L, long(std::lround((clip.start_s - rest_s) * hz)));
    while (speed(k) < threshold) ++k;
    clip.true_start_s = k / hz;
    k = std::min(long(wrist.size()) - 2, long(std::lround((clip.end_s + rest_s) * hz)));
    while (speed(k) < threshold) --k;
    clip.true_end_s = (k + 1) / hz;
  }
}

struct MappedPoses {
  std::vector<double> time_s;  // motion time (0 = the motion's first frame)
  std::vector<Pose> poses;     // mapped onto the skeleton
};

// Simulated vest (the paper's five sites, fixed seed) -> T-pose calibration -> mapping, as
// deixis eval vest does it.
MappedPoses map_through_vest(const Skeleton& skeleton, const Motion& motion, double noise_deg, double rate_hz) {
  vest::SimulatedVestOptions sim_options;
  sim_options.noise_deg = noise_deg;
  sim_options.seed = 11;
  sim_options.rate_hz = rate_hz;
  auto sim = vest::SimulatedVest::create(skeleton, motion, vest::default_sim_vest(), sim_options);
  EXPECT_TRUE(sim) << (sim ? "" : sim.error().message);
  MappedPoses out;
  if (!sim) return out;
  vest::Calibration calibration;
  const auto t_pose = vest::averaged_readings(*sim, sim_options.tpose_s - 1.0, sim_options.tpose_s);
  vest::CalibrationJob calibrate{sim->sites(), t_pose, sim->vest().heading, 0, &calibration};
  EXPECT_TRUE(calibrate.Run().ok());
  const std::vector<float> shares = vest::chain_shares(skeleton);
  const uint64_t first = uint64_t(std::ceil(sim->motion_start_s() * rate_hz - 1e-9));
  for (uint64_t k = first; k < sim->frame_count(); ++k) {
    const vest::SimulatedFrame f = sim->frame(k);
    std::vector<vest::SiteReading> readings;
    for (const glm::quat& q : f.readings) readings.push_back({q, true});
    Pose pose = Pose::rest(skeleton);
    vest::MappingJob map{&skeleton, sim->rest_model(), sim->sites(), readings, &calibration, shares,
                         pose.local_rotations};
    EXPECT_TRUE(map.Run().ok());
    out.time_s.push_back(f.time_s - sim->motion_start_s());
    out.poses.push_back(std::move(pose));
  }
  return out;
}

// The stroke of a clip as the vest model sees it: the clip alone, mapped without noise at its
// own rate. The vest senses no translation and neither the chest nor the hips (they turn
// with the spine sensor), so the mapped torso differs from the capture by its 2-3 cm of sway;
// where the capture's stroke sits on a flat plateau, this moves it (about 1 frame here).
double vest_model_stroke_s(const Skeleton& skeleton, const PointerRig& rig, const Motion& clip) {
  const MappedPoses mapped = map_through_vest(skeleton, clip, 0.0, clip.frame_rate);
  Motion motion;
  motion.frame_rate = clip.frame_rate;
  motion.resize(mapped.poses.size(), skeleton.size());
  for (size_t f = 0; f < mapped.poses.size(); ++f) motion.set_frame(f, mapped.poses[f]);
  auto stroke = detect_stroke(skeleton, motion, rig);
  EXPECT_TRUE(stroke) << stroke.error().message;
  return stroke ? stroke->stroke_time_s : -1.0;
}

struct MappedStream {
  Skeleton skeleton;
  PointerRig rig;
  std::vector<StreamClip> clips;
  Motion joined;
  MappedPoses mapped;  // through the vest: 120 Hz, 1 degree of noise
};

// Raise-ups 001..005 with the three waves between them, joined with rests and transitions.
std::optional<MappedStream> make_bandai_stream(double rest_s, double transition_s) {
  const char* kRaise = "raise-up-right-hand";
  const char* kWave = "wave-right-hand";
  const std::vector<std::pair<const char*, int>> order = {{kRaise, 1}, {kWave, 1}, {kRaise, 2}, {kRaise, 3},
                                                          {kWave, 2},  {kRaise, 4}, {kWave, 3}, {kRaise, 5}};
  MappedStream stream;
  std::vector<Motion> motions;
  for (const auto& [kind, take] : order) {
    auto bvh = load_bvh(bandai_file(kind, take));
    if (!bvh) return std::nullopt;
    if (stream.clips.empty()) stream.skeleton = bvh->skeleton;
    stream.clips.push_back({bandai_file(kind, take), kind == kRaise, bvh->motion});
    motions.push_back(bvh->motion);
  }
  auto rig = make_pointer_rig(stream.skeleton, Arm::kRight);
  EXPECT_TRUE(rig);
  stream.rig = *rig;
  auto joined = join_motions(stream.skeleton, motions, {rest_s, transition_s});
  EXPECT_TRUE(joined) << (joined ? "" : joined.error().message);
  stream.joined = joined->motion;
  for (size_t c = 0; c < stream.clips.size(); ++c) {
    stream.clips[c].start_s = joined->clips[c].start_s;
    stream.clips[c].end_s = joined->clips[c].end_s;
  }
  const float threshold = SegmentationOptions{}.rest_speed * stream.rig.arm_length;
  find_true_boundaries(stream.skeleton, stream.rig, stream.joined, threshold, stream.clips, rest_s);
  stream.mapped = map_through_vest(stream.skeleton, stream.joined, 1.0, 120.0);
  return stream;
}

TEST(StreamSegmenter, BandaiRaiseUpsAcceptedWavesRejected) {
  if (!std::filesystem::is_directory(kBandai) || !std::filesystem::exists(bandai_file("wave-right-hand", 3)))
    GTEST_SKIP() << "the shared Bandai captures are not in " << kBandai;
  const auto stream = make_bandai_stream(1.0, 1.0);
  ASSERT_TRUE(stream) << "cannot load the Bandai captures";
  StreamSegmenter segmenter(stream->skeleton, stream->rig);
  for (size_t k = 0; k < stream->mapped.poses.size(); ++k) segmenter.push(stream->mapped.time_s[k], stream->mapped.poses[k]);
  const std::vector<Segment> segments = segmenter.take_segments();

  std::vector<bool> matched(segments.size(), false);
  for (const StreamClip& clip : stream->clips) {
    std::vector<size_t> overlapping;
    for (size_t s = 0; s < segments.size(); ++s)
      if (segments[s].end_s > clip.true_start_s && segments[s].start_s < clip.true_end_s) overlapping.push_back(s);
    ASSERT_EQ(overlapping.size(), 1u) << clip.file << ": segments overlapping the clip";
    const Segment& segment = segments[overlapping[0]];
    matched[overlapping[0]] = true;
    const double start_error = (segment.start_s - clip.true_start_s) / kClipFrame;
    const double end_error = (segment.end_s - clip.true_end_s) / kClipFrame;
    std::printf("%-40s start %+.2f end %+.2f frames", std::filesystem::path(clip.file).filename().c_str(), start_error,
                end_error);
    EXPECT_LE(std::fabs(start_error), 3.0) << clip.file;
    EXPECT_LE(std::fabs(end_error), 3.0) << clip.file;
    if (clip.pointing) {
      ASSERT_TRUE(segment.accepted) << clip.file << ": " << segment.reason;
      auto alone = detect_stroke(stream->skeleton, clip.motion, stream->rig);
      ASSERT_TRUE(alone) << alone.error().message;
      const double model_s = vest_model_stroke_s(stream->skeleton, stream->rig, clip.motion);
      const double error = (segment.stroke_s - (clip.start_s + alone->stroke_time_s)) / kClipFrame;
      const double model_shift = (model_s - alone->stroke_time_s) / kClipFrame;
      const double segmenter_error = (segment.stroke_s - (clip.start_s + model_s)) / kClipFrame;
      std::printf(" stroke %+.2f frames (the vest model moves it %+.2f, the segmenter %+.2f)\n", error, model_shift,
                  segmenter_error);
      // Within 2 frames of the capture's own stroke wherever the vest model keeps that stroke
      // within 1.5 frames (all five since the pelvis turns with the spine sensor; 004, a flat
      // plateau, moved more with the earlier shares); where the model itself moves it more, by
      // no more than that shift on top.
      if (std::fabs(model_shift) <= 1.5) EXPECT_LE(std::fabs(error), 2.0) << clip.file;
      else EXPECT_LE(std::fabs(error), 2.0 + std::fabs(model_shift)) << clip.file;
      EXPECT_NEAR(segment.stroke_time_s, segment.stroke_s - segment.start_s, 1e-9);
      EXPECT_NEAR(segment.motion.duration(), segment.end_s - segment.start_s, 1.0 / 60.0);
      EXPECT_EQ(segment.motion.frame_rate, 60.0f);
    } else {
      std::printf(" rejected: %s\n", segment.reason.c_str());
      EXPECT_FALSE(segment.accepted) << clip.file;
      EXPECT_TRUE(segment.reason.starts_with("two strokes")) << clip.file << ": " << segment.reason;
      EXPECT_EQ(segment.motion.frame_count(), 0u);
    }
  }
  for (size_t s = 0; s < segments.size(); ++s) {
    if (matched[s]) continue;
    std::printf("extra segment %.2f..%.2f: %s\n", segments[s].start_s, segments[s].end_s, segments[s].reason.c_str());
    EXPECT_FALSE(segments[s].accepted) << "a segment outside every clip, " << segments[s].start_s << " s";
  }
}

// ---- synthetic wrist motions: every rejection reason, the filters ------------------------------

// The arm skeleton of the gesture tests with a pose per phase: 0 is the arm hanging at rest,
// 1 the arm raised `raise_deg` and swung `forward_deg` forward (as make_gesture_motion).
struct SyntheticArm {
  Skeleton skeleton = test::make_arm_skeleton();
  PointerRig rig = *make_pointer_rig(skeleton, Arm::kRight);

  Pose pose(double phase, float raise_deg = 100.0f, float forward_deg = 40.0f) const {
    Pose pose = Pose::rest(skeleton);
    pose.root_translation = {0.0f, 1.0f, 0.0f};
    const float down = radians(90.0f - float(phase) * raise_deg);
    pose.local_rotations[size_t(*skeleton.find("RightUpperArm"))] =
        glm::angleAxis(radians(float(phase) * forward_deg), glm::vec3(0, 1, 0)) * glm::angleAxis(down, glm::vec3(0, 0, 1));
    pose.local_rotations[size_t(*skeleton.find("RightLowerArm"))] =
        glm::angleAxis(radians(20.0f * float(1.0 - phase)), glm::vec3(0, 1, 0));
    return pose;
  }
};

// Rest for 1 s, then phase(t) for `duration_s`, then rest for 1.5 s, pushed at `rate_hz` with
// `noise_deg` of white rotation noise on the arm joints (a sensor's jitter).
std::vector<Segment> run_phases(const SyntheticArm& arm, const std::function<double(double)>& phase, double duration_s,
                                SegmentationOptions options = {}, double noise_deg = 0.5, float raise_deg = 100.0f) {
  StreamSegmenter segmenter(arm.skeleton, arm.rig, options);
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, radians(float(noise_deg)) / std::sqrt(3.0f));
  const double rate_hz = 120.0, lead = 1.0, total = lead + duration_s + 1.5;
  for (long k = 0; k / rate_hz <= total; ++k) {
    const double t = k / rate_hz;
    Pose pose = arm.pose(phase(std::clamp(t - lead, 0.0, duration_s)), raise_deg);
    for (const char* joint : {"RightUpperArm", "RightLowerArm"}) {
      glm::quat& q = pose.local_rotations[size_t(*arm.skeleton.find(joint))];
      const glm::vec3 v(noise(rng), noise(rng), noise(rng));
      if (noise_deg > 0.0) q = glm::normalize(glm::angleAxis(glm::length(v), glm::normalize(v)) * q);
    }
    segmenter.push(t, pose);
  }
  return segmenter.take_segments();
}

// Out to the target on a minimum-jerk profile in `out_s`, hold `hold_s`, back in `back_s`.
std::function<double(double)> pointing(double out_s, double hold_s, double back_s) {
  return [=](double t) {
    if (t <= out_s) return test::min_jerk(t / out_s);
    if (t <= out_s + hold_s) return 1.0;
    return 1.0 - test::min_jerk((t - out_s - hold_s) / back_s);
  };
}

TEST(StreamSegmenter, AcceptsAPointingGestureWithItsStroke) {
  const SyntheticArm arm;
  const auto segments = run_phases(arm, pointing(0.7, 0.0, 0.8), 1.5);
  ASSERT_EQ(segments.size(), 1u);
  const Segment& s = segments[0];
  ASSERT_TRUE(s.accepted) << s.reason;
  EXPECT_TRUE(s.reason.empty());
  EXPECT_NEAR(s.start_s, 1.0, 3.0 / 30.0);         // the hand leaves rest at 1 s
  EXPECT_NEAR(s.stroke_s, 1.7, 2.0 / 30.0);        // arrives at 1.7 s
  EXPECT_NEAR(s.end_s, 2.5, 3.0 / 30.0);           // and is back at 2.5 s
  EXPECT_NEAR(s.stroke_time_s, s.stroke_s - s.start_s, 1e-9);
  EXPECT_EQ(s.motion.frame_rate, 60.0f);
  EXPECT_TRUE(s.motion.validate(arm.skeleton).ok());
  EXPECT_NEAR(s.motion.duration(), s.end_s - s.start_s, 1e-6);
  // The candidate's stroke posture is the raised arm: the wrist far above where it hung.
  const PointingFrame rest = arm.rig.evaluate(model_matrices(arm.skeleton, arm.pose(0.0)));
  EXPECT_GT(s.stroke.wrist_position.y - rest.wrist_position.y, 0.3f);
}

TEST(StreamSegmenter, AHeldStrokeIsTheArrivalAndOneSegment) {
  const SyntheticArm arm;
  const auto segments = run_phases(arm, pointing(0.7, 1.0, 0.8), 2.5);  // holds 1 s at the target
  ASSERT_EQ(segments.size(), 1u);
  ASSERT_TRUE(segments[0].accepted) << segments[0].reason;
  EXPECT_NEAR(segments[0].stroke_s, 1.7, 3.0 / 30.0);
}

TEST(StreamSegmenter, RejectsTooShort) {
  const SyntheticArm arm;
  const auto segments = run_phases(arm, pointing(0.2, 0.0, 0.2), 0.4);
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_FALSE(segments[0].accepted);
  EXPECT_TRUE(segments[0].reason.starts_with("too short")) << segments[0].reason;
  EXPECT_EQ(segments[0].motion.frame_count(), 0u);
}

TEST(StreamSegmenter, RejectsTooLong) {
  const SyntheticArm arm;
  SegmentationOptions options;
  options.max_duration_s = 3.0;
  // The arm keeps swinging for 6 s without ever resting.
  const auto swing = [](double t) { return 0.5 - 0.5 * std::cos(2.0 * kPi * t / 1.5); };
  const auto segments = run_phases(arm, swing, 6.0, options);
  ASSERT_GE(segments.size(), 1u);
  EXPECT_FALSE(segments[0].accepted);
  EXPECT_TRUE(segments[0].reason.starts_with("too long")) << segments[0].reason;
  EXPECT_NEAR(segments[0].end_s - segments[0].start_s, 3.0, 0.1);  // closed as soon as it is too long
}

TEST(StreamSegmenter, RejectsAHandThatNeverLeavesRest) {
  const SyntheticArm arm;
  SegmentationOptions options;
  options.min_duration_s = 0.2;
  // A quick twitch of 6 degrees: fast enough to leave the rest speed, too small for a gesture.
  const auto segments = run_phases(arm, pointing(0.35, 0.0, 0.35), 0.7, options, 0.5, 6.0f);
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_FALSE(segments[0].accepted);
  EXPECT_TRUE(segments[0].reason.starts_with("the hand never leaves rest")) << segments[0].reason;
}

TEST(StreamSegmenter, RejectsNoReturnAfterTheLongestHold) {
  const SyntheticArm arm;
  SegmentationOptions options;
  options.max_hold_s = 1.5;
  const auto segments = run_phases(arm, pointing(0.7, 4.0, 0.8), 5.5, options);  // holds 4 s
  ASSERT_GE(segments.size(), 1u);
  EXPECT_FALSE(segments[0].accepted);
  EXPECT_TRUE(segments[0].reason.starts_with("no return phase")) << segments[0].reason;
  EXPECT_NEAR(segments[0].end_s, 1.7, 0.15);  // ends where the hold began
}

TEST(StreamSegmenter, RejectsTwoStrokes) {
  const SyntheticArm arm;
  // Out halfway, stop, out to the target, stop, back: two clear speed minima away from rest.
  const auto twice = [](double t) {
    if (t <= 0.6) return 0.5 * test::min_jerk(t / 0.6);
    if (t <= 1.2) return 0.5 + 0.5 * test::min_jerk((t - 0.6) / 0.6);
    return 1.0 - test::min_jerk((t - 1.2) / 0.8);
  };
  const auto segments = run_phases(arm, twice, 2.0);
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_FALSE(segments[0].accepted);
  EXPECT_TRUE(segments[0].reason.starts_with("two strokes")) << segments[0].reason;
}

TEST(StreamSegmenter, ASpikeMakesNoRestExit) {
  const SyntheticArm arm;
  StreamSegmenter segmenter(arm.skeleton, arm.rig);
  bool ever_in_segment = false;
  for (long k = 0; k <= 360; ++k) {  // 3 s at rest, one sample of them with the arm thrown up
    const double t = k / 120.0;
    segmenter.push(t, arm.pose(k == 180 ? 0.8 : 0.0));
    if (t > 0.8) {
      EXPECT_TRUE(segmenter.at_rest()) << t << " s, filtered speed " << segmenter.filtered_speed();
      ever_in_segment |= segmenter.in_segment();
    }
  }
  EXPECT_FALSE(ever_in_segment);
  EXPECT_TRUE(segmenter.take_segments().empty());
}

TEST(StreamSegmenter, RestIsHeldStillnessAfterTheFilterDelay) {
  const SyntheticArm arm;
  StreamSegmenter segmenter(arm.skeleton, arm.rig);
  EXPECT_FALSE(segmenter.at_rest());  // nothing seen yet
  for (long k = 0; k <= 120; ++k) segmenter.push(k / 120.0, arm.pose(0.0));
  EXPECT_TRUE(segmenter.at_rest());
  EXPECT_FALSE(segmenter.in_segment());
  EXPECT_LT(segmenter.filtered_speed(), 1e-4);
  for (long k = 121; k <= 180; ++k) segmenter.push(k / 120.0, arm.pose(test::min_jerk((k - 120) / 60.0)));
  EXPECT_TRUE(segmenter.in_segment());
  EXPECT_FALSE(segmenter.at_rest());
  EXPECT_GT(segmenter.filtered_speed(), 0.5);
}

TEST(StreamSegmenter, IgnoresSamplesOutOfOrderAndResetDropsAnOpenSegment) {
  const SyntheticArm arm;
  StreamSegmenter segmenter(arm.skeleton, arm.rig);
  for (long k = 0; k <= 120; ++k) {
    segmenter.push(k / 120.0, arm.pose(0.0));
    segmenter.push(k / 120.0, arm.pose(1.0));          // the same time again: ignored
    segmenter.push(k / 120.0 - 0.5, arm.pose(1.0));    // earlier: ignored
  }
  EXPECT_TRUE(segmenter.at_rest());
  for (long k = 121; k <= 200; ++k) segmenter.push(k / 120.0, arm.pose(test::min_jerk((k - 120) / 80.0)));
  ASSERT_TRUE(segmenter.in_segment());
  segmenter.reset();
  EXPECT_FALSE(segmenter.in_segment());
  for (long k = 0; k <= 240; ++k) segmenter.push(k / 120.0, arm.pose(1.0));  // times restart after reset
  EXPECT_TRUE(segmenter.take_segments().empty());
  EXPECT_TRUE(segmenter.at_rest());
}

TEST(StreamSegmenter, SlowerStreamsThanTheSampleRateWork) {
  const SyntheticArm arm;
  StreamSegmenter segmenter(arm.skeleton, arm.rig);
  const auto phase = pointing(0.7, 0.0, 0.8);
  for (long k = 0; k / 25.0 <= 4.0; ++k) segmenter.push(k / 25.0, arm.pose(phase(std::clamp(k / 25.0 - 1.0, 0.0, 1.5))));
  const auto segments = segmenter.take_segments();
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_TRUE(segments[0].accepted) << segments[0].reason;
  EXPECT_NEAR(segments[0].stroke_s, 1.7, 0.1);
}

// ---- options --------------------------------------------------------------------------------------

TEST(SegmentationOptions, JsonRoundTrip) {
  SegmentationOptions options;
  options.sample_hz = 90;
  options.median_window = 7;
  options.average_window = 3;
  options.slope_s = 0.3;
  options.rest_speed = 0.2f;
  options.rest_min_s = 0.4;
  options.min_duration_s = 0.5;
  options.max_duration_s = 6;
  options.max_hold_s = 3;
  options.min_extent = 0.2f;
  options.min_return = 0.6f;
  options.max_pause = 0.4f;
  options.second_stroke = 0.45f;
  options.stroke_hz = 60;
  const nlohmann::ordered_json json = to_json(options);
  EXPECT_EQ(json.size(), 14u);
  EXPECT_EQ(json.begin().key(), "sample_hz");
  auto back = segmentation_from_json(nlohmann::json::parse(json.dump()));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(to_json(*back), json);
  EXPECT_EQ(back->median_window, 7);
  EXPECT_FLOAT_EQ(back->second_stroke, 0.45f);
  // An empty object is the defaults; the defaults are valid.
  auto defaults = segmentation_from_json(nlohmann::json::object());
  ASSERT_TRUE(defaults);
  EXPECT_EQ(to_json(*defaults), to_json(SegmentationOptions{}));
}

TEST(SegmentationOptions, JsonErrorsNameTheKey) {
  auto expect_error = [](const char* text, const char* needle) {
    auto result = segmentation_from_json(nlohmann::json::parse(text));
    ASSERT_FALSE(result) << text;
    EXPECT_NE(result.error().message.find(needle), std::string::npos) << text << ": " << result.error().message;
  };
  expect_error(R"({"rest_sped": 0.2})", "unknown key 'rest_sped'");
  expect_error(R"({"rest_speed": "fast"})", "'rest_speed' must be a number");
  expect_error(R"({"median_window": 4})", "'median_window' must be an odd whole number");
  expect_error(R"({"median_window": 2.5})", "'median_window'");
  expect_error(R"({"sample_hz": 0})", "'sample_hz' must be at least 1");
  expect_error(R"({"min_return": 1.5})", "'min_return'");
  expect_error(R"({"rest_speed": -1})", "'rest_speed' must be above 0");
  expect_error(R"({"min_duration_s": 5, "max_duration_s": 4})", "'max_duration_s' (4) must be above 'min_duration_s'");
  expect_error(R"([1, 2])", "expected a JSON object");
}

TEST(SegmentationOptions, CommandLine) {
  auto parsed = parse_segmentation("  rest_speed=0.2   median_window=7\tmax_hold_s=3 ");
  ASSERT_TRUE(parsed) << parsed.error().message;
  EXPECT_FLOAT_EQ(parsed->rest_speed, 0.2f);
  EXPECT_EQ(parsed->median_window, 7);
  EXPECT_EQ(parsed->max_hold_s, 3.0);
  EXPECT_EQ(parsed->sample_hz, SegmentationOptions{}.sample_hz);  // untouched keys keep the base
  SegmentationOptions base;
  base.sample_hz = 120;
  auto over = parse_segmentation("rest_min_s=0.5", base);
  ASSERT_TRUE(over);
  EXPECT_EQ(over->sample_hz, 120.0);
  EXPECT_TRUE(parse_segmentation(""));
  for (const auto& [text, needle] : std::vector<std::pair<const char*, const char*>>{
           {"foo=1", "unknown key 'foo'"},
           {"rest_speed", "'rest_speed' is not key=value"},
           {"rest_speed=abc", "'rest_speed' must be a number, not 'abc'"},
           {"rest_speed=", "'rest_speed' must be a number"},
           {"average_window=6", "'average_window' must be an odd"},
           {"max_duration_s=0.1", "'max_duration_s' (0.1) must be above"}}) {
    auto result = parse_segmentation(text);
    ASSERT_FALSE(result) << text;
    EXPECT_NE(result.error().message.find(needle), std::string::npos) << text << ": " << result.error().message;
  }
}

}  // namespace
}  // namespace dx::demo

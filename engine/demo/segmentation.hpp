#pragma once
// Segmentation of the live, mapped motion stream (the character's skeleton) into pointing
// candidates, after the paper: a segment runs from rest to rest; its stroke is where the
// hand's velocity crosses zero at the far point (the speed minimum between the outward and
// the return peak). The hand speed is filtered by a sliding median, then a moving average, so
// jitter and single-sample spikes make no false rests or strokes; rest is low speed held for
// a minimum time.
//
//   dx::demo::StreamSegmenter segmenter(skeleton, rig, options);
//   segmenter.push(t, pose);                  // every sample of the stream, times increasing
//   for (Segment& s : segmenter.take_segments()) ...   // finished segments, accepted or not
//
// Rejected segments carry the reason (no return, two strokes, too short, too long, the hand
// never leaves rest). Accepted ones carry the candidate motion from start to end, resampled
// at options.sample_hz, and its stroke.
//
// The pipeline, per sample of the grid at sample_hz:
//   1. resample: the pose interpolated at the grid time, the wrist (FK of the arm chain only,
//      relative to the root as wrist_track) averaged over the input samples within half a
//      grid step, so a 120 Hz stream's sensor noise averages instead of aliasing;
//   2. a sliding median of the wrist position (median_window, per axis): a one-sample spike
//      is gone before any speed is taken;
//   3. the hand speed: the slope of a least-squares line through slope_s of positions (a
//      difference of neighbours would turn 1 degree of sensor noise into ~0.5 m/s);
//   4. a sliding median (median_window), then a moving average (average_window) of it;
//   5. rest: that speed below rest_speed x arm length for rest_min_s. Every stage is centred
//      and its result labelled with its own sample, which undoes the filters' delay (they add
//      up to (slope_s + (2 median_window + average_window) / sample_hz) / 2 of latency).
// Boundaries: the centred filters see a movement up to their span early; the rest exit is
// the midpoint between the filtered speed's threshold crossing and the first sample where a
// line through the past samples only moves faster than the threshold (late by as much), the
// rest entry likewise with the future samples. A rest far from where the segment started is
// a hold at the target (kept open up to max_hold_s); a later rest back at the hold's place
// turns it into a new rest (the first segment has no return phase).
// At a segment's end its wrist track, averaged to stroke_hz, is checked for extent and return
// (rejections the user can act on), then DetectStrokeJob (the import's detector, its default
// window) finds the stroke, and more than one clear speed minimum is "two strokes".
#include <memory>
#include <string_view>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/gesture/cluster.hpp"

namespace dx::demo {

// Every parameter has a default that works for the shared captures and the simulated vest;
// each is stored per cluster in the database (JSON, the names below) and can be changed in
// the UI and on the command line (--segmentation "key=value ...").
struct SegmentationOptions {
  double sample_hz = 60.0;          // the stream is resampled to this rate before filtering
  int median_window = 5;            // samples of the sliding median on the hand speed (odd)
  int average_window = 5;           // samples of the moving average after it (odd)
  // The hand velocity is the slope of a least-squares line through the wrist positions over
  // this span (centred): the sensors' noise averages out instead of being differentiated;
  // 0 takes central differences of neighbouring samples (noise-free input).
  double slope_s = 0.25;
  float rest_speed = 0.15f;         // rest: filtered hand speed below this x arm length per second
  double rest_min_s = 0.25;         // ... held at least this long
  double min_duration_s = 0.6;      // segments shorter than this are rejected ("too short")
  double max_duration_s = 8.0;      // ... longer than this too ("too long")
  // A rest away from where the segment started is a hold at the target, not its end; the
  // segment is rejected ("no return phase") when the hand stays away longer than this.
  double max_hold_s = 2.0;
  float min_extent = 0.15f;         // the hand must leave rest by this x arm length
  float min_return = 0.5f;          // ... and come back at least this fraction of the way
  float max_pause = 0.5f;           // stroke speed below this x the smaller peak
  float second_stroke = 0.5f;       // another clear minimum deeper than this x peak: "two strokes"
  // The stroke is found as at import (DetectStrokeJob with its default 5-frame window) on the
  // segment's wrist track resampled to this rate, the captures' 30 fps: the filters' span and
  // the hold rule are in frames, so another rate would put a held stroke elsewhere.
  double stroke_hz = 30.0;
};
nlohmann::ordered_json to_json(const SegmentationOptions& options);
// Strict: unknown keys and out-of-range values are errors naming the key.
Result<SegmentationOptions> segmentation_from_json(const nlohmann::json& json);
// "key=value key=value" (the command line), applied over `base`; errors name the key.
Result<SegmentationOptions> parse_segmentation(std::string_view text, SegmentationOptions base = {});

struct Segment {
  double start_s = 0;     // stream time the hand left rest
  double stroke_s = 0;    // stream time of the stroke (accepted segments)
  double end_s = 0;       // stream time the hand was back at rest
  bool accepted = false;
  std::string reason;     // why not accepted (empty when accepted)
  Motion motion;          // accepted: the candidate, start..end at sample_hz, on the skeleton
  double stroke_time_s = 0;  // accepted: the stroke in `motion`'s time (stroke_s - start_s)
  PointingFrame stroke;      // accepted: wrist and finger ray at the stroke (model space)
};

class StreamSegmenter {
 public:
  // `skeleton` and `rig` (the pointing arm) must outlive the segmenter.
  StreamSegmenter(const Skeleton& skeleton, const PointerRig& rig, SegmentationOptions options = {});

  // One sample of the mapped stream. Times must increase; a sample at or before the previous
  // one is ignored. Cost: FK of the arm chain plus the filters (tests/bench/demo_bench.cpp).
  void push(double time_s, const Pose& pose);
  // Segments finished since the last call, oldest first.
  std::vector<Segment> take_segments();
  // Forgets the stream (e.g. when recording stops): an open segment is dropped.
  void reset();

  bool at_rest() const;               // the filtered hand is resting now
  bool in_segment() const;            // a segment is open (the hand left rest)
  double filtered_speed() const;      // latest filtered hand speed, skeleton units per second
  const SegmentationOptions& options() const { return options_; }

 private:
  struct State;
  const Skeleton* skeleton_;
  const PointerRig* rig_;
  SegmentationOptions options_;
  std::shared_ptr<State> state_;
};

}  // namespace dx::demo

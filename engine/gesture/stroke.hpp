#pragma once
// Stroke detection: the stroke is the time the hand's speed is at its minimum between the
// outward phase (hand leaving rest) and the return phase (hand going back).
//
// Algorithm (DetectStrokeJob):
//   1. wrist track: the wrist position relative to the root joint, one per frame;
//   2. speed by central differences, then a sliding median and a moving average over
//      `window` frames, so mocap jitter and single-frame spikes do not make false minima;
//   3. the extreme: the frame where the wrist is farthest from its start position;
//   4. outward peak = fastest frame before the extreme, return peak = fastest after it;
//   5. stroke = the slowest frame between the two peaks. Refined to a sub-frame time where
//      the wrist velocity along the outward direction turns from outward to inward (within
//      half a window of the minimum), because the filters shift a minimum towards the slower
//      side when the hand arrives faster than it leaves; a parabola through the minimum when
//      there is no such reversal. When the hand holds (a run of at least two windows of frames
//      within 5% of the speed range above the minimum), the first frame of that run: the moment
//      the hand arrives, not a noise minimum inside the hold. Runs between 3 frames and two
//      windows move the stroke linearly from the turning point to the run's first frame with
//      their length, so noise that adds or removes a frame of plateau moves the stroke a
//      little, never from one end of the plateau to the other.
//   6. a hold that drifts (the hand keeps moving slowly at the target, and returns slower than
//      it went out, so the minimum is not below max_pause x the smaller peak): accepted when
//      the minimum is below max_pause x the outward peak and below max_drift_pause x the return
//      peak; the stroke is the arrival, the first frame of the slow run (within 15% of the
//      speed range above the minimum) around the minimum;
//   7. a stroke at the end of the motion (no return phase): accepted when, after the outward
//      peak, the hand slows below 0.2 x that peak (still) and stays so to the last frame for at
//      least min_end_hold_s, moving at most max_end_drift x its reach meanwhile; the stroke is
//      the arrival, the first frame of the still run (within 5%, as a hold in step 5).
// Refused, with a reason saying what to change, when no clear stroke exists: the wrist barely
// moves (`min_extent`), it never comes back and never stops (monotonic motion), or the speed
// does not drop clearly between the outward and return phases (`max_pause`). Thresholds are
// relative to the arm length, the reach or the peak speeds, so they hold in metres and
// centimetres.
#include <span>
#include <string>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/core/error.hpp"
#include "deixis/gesture/cluster.hpp"

namespace dx {

struct StrokeOptions {
  int window = 5;            // frames of the speed filters (odd; 1 turns filtering off)
  float min_extent = 0.10f;  // the wrist must move at least this x arm length from its start
  float min_return = 0.30f;  // ... and come back at least this fraction of that distance
  float max_pause = 0.50f;   // the speed minimum must be below this x the smaller peak
  // A drifting hold: the minimum below max_pause x the outward peak and this x the return peak.
  float max_drift_pause = 0.80f;
  float min_end_hold_s = 0.20f;  // a stroke at the end: the hand stays slow at least this long
  float max_end_drift = 0.25f;   // ... and moves at most this x its reach meanwhile
};

struct StrokeResult {
  double stroke_time_s = 0.0;   // sub-frame
  int stroke_frame = 0;         // nearest frame
  int outward_peak_frame = 0;
  int return_peak_frame = 0;
  int extreme_frame = 0;        // wrist farthest from its start
  float outward_peak_speed = 0.0f;  // units per second, filtered
  float return_peak_speed = 0.0f;
  float stroke_speed = 0.0f;
  bool drifting_hold = false;   // accepted as a hold that drifts (step 6)
  bool at_end = false;          // accepted as a stroke at the end of the motion (step 7)
};

struct DetectStrokeJob {
  std::span<const glm::vec3> wrist_positions;  // input: one per frame, relative to the body
  float frame_rate = 30.0f;                    // input
  float arm_length = 1.0f;                     // input: scale of the thresholds
  StrokeOptions options;                       // input
  StrokeResult* out_result = nullptr;          // output
  std::string* out_reason = nullptr;           // output: why Run() failed
  std::vector<float>* out_speed = nullptr;     // optional output: filtered speed per frame

  bool Validate() const;
  // False when the input is invalid or there is no clear stroke; *out_reason says which.
  bool Run() const;

 private:
  bool Fail(std::string reason) const;
  bool StrokeAtEnd(const std::vector<float>& speed, int extreme, float reach) const;
  bool DriftingHold(const std::vector<float>& speed, StrokeResult& result) const;
  void Refine(const std::vector<float>& speed, int window, StrokeResult& result) const;
  double StrokePosition(const std::vector<float>& speed, int window, int minimum, int lo, int hi, int run_start,
                        int run_end) const;
  double TurningPoint(const std::vector<float>& speed, int window, int minimum, int lo, int hi) const;
};

// Wrist positions of `motion` relative to the root joint's position, one per frame.
std::vector<glm::vec3> wrist_track(const Skeleton& skeleton, const Motion& motion, int hand_joint);

// DetectStrokeJob on a motion; the error names the motion and the reason.
Result<StrokeResult> detect_stroke(const Skeleton& skeleton, const Motion& motion, const PointerRig& rig,
                                   const StrokeOptions& options = {});

}  // namespace dx

#pragma once
// Time warping: piecewise linear time maps start -> stroke -> end, so every example of a
// cluster shares one stroke time and one duration. Output frame k (time t = k / rate) samples
// the source at
//   t * s / T                          for t <= T (T: common stroke time, s: source stroke)
//   s + (t - T) * (d - s) / (D - T)    for t >  T (D: common duration,    d: source duration)
// so the first frame, the stroke and the last frame land exactly on the source's.
#include <span>

#include "deixis/anim/motion.hpp"
#include "deixis/core/error.hpp"
#include "deixis/gesture/cluster.hpp"

namespace dx {

// The common timing of a cluster: frame rate, frame count and the stroke's frame.
struct ClusterTiming {
  float frame_rate = 30.0f;
  size_t frame_count = 0;
  size_t stroke_frame = 0;
  double stroke_time_s() const { return stroke_frame / double(frame_rate); }
  double duration_s() const { return frame_count > 1 ? (frame_count - 1) / double(frame_rate) : 0.0; }
};

// Mean stroke time and mean post-stroke duration of the examples, rounded to frames at
// `frame_rate`. `stroke_times` and `durations` are per example, in seconds.
Result<ClusterTiming> common_timing(std::span<const double> stroke_times, std::span<const double> durations,
                                    float frame_rate);

struct TimeWarpJob {
  const Motion* motion = nullptr;     // input
  double source_stroke_time_s = 0.0;  // input: strictly inside (0, motion->duration())
  ClusterTiming timing;               // input: stroke_frame strictly inside (0, frame_count - 1)
  Motion* out_motion = nullptr;       // output: resized, same joint count and name

  bool Validate() const;
  bool Run() const;
  // Source time of output time t (the piecewise linear map above).
  double source_time(double t) const;
};

// Recomputes the cluster's timing from its examples (frame rate of the first example) and
// rewarps every example's source into `motion`.
Status align_cluster(GestureCluster& cluster);

}  // namespace dx

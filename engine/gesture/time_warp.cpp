#include "deixis/gesture/time_warp.hpp"

#include <algorithm>
#include <cmath>

namespace dx {

Result<ClusterTiming> common_timing(std::span<const double> stroke_times, std::span<const double> durations,
                                    float frame_rate) {
  if (stroke_times.empty() || stroke_times.size() != durations.size())
    return make_error("cluster timing: {} stroke times for {} durations", stroke_times.size(), durations.size());
  if (!(frame_rate > 0.0f)) return make_error("cluster timing: frame rate {} is not positive", frame_rate);
  double stroke_sum = 0.0, after_sum = 0.0;
  for (size_t i = 0; i < stroke_times.size(); ++i) {
    stroke_sum += stroke_times[i];
    after_sum += durations[i] - stroke_times[i];
  }
  const double n = double(stroke_times.size());
  ClusterTiming timing;
  timing.frame_rate = frame_rate;
  // At least one frame before and after the stroke, so both warp segments exist.
  timing.stroke_frame = std::max<size_t>(1, size_t(std::llround(stroke_sum / n * frame_rate)));
  const size_t after = std::max<size_t>(1, size_t(std::llround(after_sum / n * frame_rate)));
  timing.frame_count = timing.stroke_frame + after + 1;
  return timing;
}

double TimeWarpJob::source_time(double t) const {
  const double T = timing.stroke_time_s(), D = timing.duration_s();
  const double s = source_stroke_time_s, d = motion->duration();
  if (t <= T) return t * (s / T);
  return s + (t - T) * ((d - s) / (D - T));
}

bool TimeWarpJob::Validate() const {
  return motion && out_motion && out_motion != motion && motion->frame_count() >= 2 && timing.frame_rate > 0.0f &&
         timing.stroke_frame > 0 && timing.stroke_frame + 1 < timing.frame_count && source_stroke_time_s > 0.0 &&
         source_stroke_time_s < motion->duration() &&
         motion->rotations.size() == motion->frame_count() * motion->joint_count;
}

bool TimeWarpJob::Run() const {
  if (!Validate()) return false;
  Motion& out = *out_motion;
  out.name = motion->name;
  out.frame_rate = timing.frame_rate;
  out.root_translations.clear();
  out.rotations.clear();
  out.resize(timing.frame_count, motion->joint_count);
  const size_t last = timing.frame_count - 1;
  for (size_t k = 0; k < timing.frame_count; ++k) {
    // Exact source times at the three anchors, so no rounding moves them.
    double t_source;
    if (k == 0) t_source = 0.0;
    else if (k == timing.stroke_frame) t_source = source_stroke_time_s;
    else if (k == last) t_source = motion->duration();
    else t_source = source_time(k / double(timing.frame_rate));
    SampleMotionJob sampler{motion, t_source, &out.root_translations[k], out.frame_rotations(k)};
    sampler.Run();
  }
  return true;
}

Status align_cluster(GestureCluster& cluster) {
  if (cluster.examples.empty()) {
    cluster.frame_count = 0;
    cluster.stroke_frame = 0;
    return {};
  }
  std::vector<double> strokes, durations;
  for (const auto& example : cluster.examples) {
    strokes.push_back(example.source_stroke_time_s);
    durations.push_back(example.source.duration());
  }
  auto timing = common_timing(strokes, durations, cluster.examples.front().source.frame_rate);
  if (!timing) return timing.error();
  cluster.frame_rate = timing->frame_rate;
  cluster.frame_count = timing->frame_count;
  cluster.stroke_frame = timing->stroke_frame;
  for (auto& example : cluster.examples) {
    TimeWarpJob job{&example.source, example.source_stroke_time_s, *timing, &example.motion};
    if (!job.Run())
      return make_error("cluster '{}': example '{}' cannot be time-warped (stroke {:.3f} s of {:.3f} s)",
                        cluster.name, example.name, example.source_stroke_time_s, example.source.duration());
  }
  return {};
}

}  // namespace dx

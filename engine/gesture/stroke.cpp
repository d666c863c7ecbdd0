#include "deixis/gesture/stroke.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "deixis/anim/fk.hpp"

namespace dx {

namespace {

// Sliding median over `window` frames (shrunk at the ends): removes single-frame spikes.
std::vector<float> median_filter(const std::vector<float>& values, int window) {
  const int n = static_cast<int>(values.size());
  const int half = window / 2;
  std::vector<float> out(values.size());
  std::vector<float> scratch;
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - half), hi = std::min(n - 1, i + half);
    scratch.assign(values.begin() + lo, values.begin() + hi + 1);
    std::nth_element(scratch.begin(), scratch.begin() + scratch.size() / 2, scratch.end());
    out[i] = scratch[scratch.size() / 2];
  }
  return out;
}

// Centred moving average over `window` frames (shrunk at the ends): smooths jitter.
std::vector<float> moving_average(const std::vector<float>& values, int window) {
  const int n = static_cast<int>(values.size());
  const int half = window / 2;
  std::vector<float> out(values.size());
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - half), hi = std::min(n - 1, i + half);
    double sum = 0.0;
    for (int k = lo; k <= hi; ++k) sum += values[k];
    out[i] = static_cast<float>(sum / (hi - lo + 1));
  }
  return out;
}

std::vector<float> raw_speed(std::span<const glm::vec3> p, float frame_rate) {
  const int n = static_cast<int>(p.size());
  std::vector<float> speed(p.size());
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - 1), b = std::min(n - 1, i + 1);
    speed[i] = glm::length(p[b] - p[a]) * frame_rate / float(b - a);
  }
  return speed;
}

int argmax(const std::vector<float>& v, int lo, int hi) {
  int best = lo;
  for (int i = lo + 1; i <= hi; ++i)
    if (v[i] > v[best]) best = i;
  return best;
}

// Sub-frame time (in frames) where the wrist velocity along the outward direction (start ->
// frame `near`) turns from outward to inward, searched within `radius` frames of `near` and
// inside (lo, hi); -1 when it does not turn there (the hand slows and goes on sideways).
double velocity_reversal(std::span<const glm::vec3> p, int near, int radius, int lo, int hi) {
  const glm::vec3 out = p[near] - p[0];
  if (glm::length(out) <= 0.0f) return -1.0;
  const glm::vec3 u = glm::normalize(out);
  const int n = static_cast<int>(p.size());
  auto radial = [&](int i) {  // 3-frame average of the central-difference velocity along u
    double sum = 0.0;
    int count = 0;
    for (int k = std::max(1, i - 1); k <= std::min(n - 2, i + 1); ++k, ++count)
      sum += glm::dot(p[k + 1] - p[k - 1], u);
    return count ? sum / count : 0.0;
  };
  double best = -1.0, best_distance = 1e9;
  for (int i = std::max(lo, near - radius); i < std::min(hi, near + radius); ++i) {
    const double a = radial(i), b = radial(i + 1);
    if (a > 0.0 && b <= 0.0) {
      const double t = i + a / (a - b);
      if (std::fabs(t - near) < best_distance) {
        best = t;
        best_distance = std::fabs(t - near);
      }
    }
  }
  return best;
}

}  // namespace

bool DetectStrokeJob::Validate() const {
  return out_result && wrist_positions.size() >= 3 && frame_rate > 0.0f && std::isfinite(frame_rate) &&
         arm_length > 0.0f && options.window >= 1;
}

namespace {

// The arrival at a slow stretch: the first frame of the run of frames around `slowest`, within
// (lo, hi), whose speed is within `band` of the speed range above the minimum.
int arrival(const std::vector<float>& speed, int slowest, int lo, int hi, float peak, float band) {
  const float threshold = speed[slowest] + band * (peak - speed[slowest]);
  int first = slowest;
  while (first - 1 > lo && first - 1 <= hi && speed[first - 1] <= threshold) --first;
  return first;
}

// The speed range bands of an arrival: a hold at the end is still (as step 5's hold, within 5%
// of the range above the minimum); a drifting hold never is, so it gets a wider band.
constexpr float kHoldBand = 0.05f;
constexpr float kDriftBand = 0.15f;
// A hand that is still (a stroke at the end): slower than this x its outward peak. A hand that
// merely slows down, at a quarter of its peak when the clip ends, is still arriving.
constexpr float kStill = 0.20f;

}  // namespace

// Steps 3 and 7: no return phase. A stroke at the end when the hand stops and stays; else the
// refusal says the motion is monotonic.
bool DetectStrokeJob::StrokeAtEnd(const std::vector<float>& speed, int extreme, float reach) const {
  const int n = static_cast<int>(speed.size());
  StrokeResult result;
  result.extreme_frame = extreme;
  result.outward_peak_frame = argmax(speed, 0, std::max(extreme, 1));
  result.outward_peak_speed = speed[result.outward_peak_frame];
  const float still = kStill * result.outward_peak_speed;
  int tail = n - 1;  // the still stretch reaching the last frame
  while (tail - 1 > result.outward_peak_frame && speed[tail - 1] <= still) --tail;
  const float held_s = float(n - 1 - tail) / frame_rate;
  const float drift = glm::length(wrist_positions[n - 1] - wrist_positions[tail]);
  const float away = 100.0f * glm::length(wrist_positions[n - 1] - wrist_positions[0]) / reach;
  if (!(speed[n - 1] <= still) || held_s < options.min_end_hold_s)
    return Fail(fmt::format("no return phase and no stop: the wrist ends {:.0f}% of its reach from the start and is "
                            "still moving (monotonic motion); record until the hand has stopped at the target for "
                            "{:.1f} s or is back at rest",
                            away, options.min_end_hold_s));
  if (drift > options.max_end_drift * reach)
    return Fail(fmt::format("no return phase and no hold: the hand slows down but drifts {:.0f}% of its reach before "
                            "the motion ends (monotonic motion); hold the hand still at the target, or bring it "
                            "back to rest",
                            100.0f * drift / reach));
  int slowest = tail;
  for (int i = tail; i < n; ++i)
    if (speed[i] < speed[slowest]) slowest = i;
  result.stroke_frame = arrival(speed, slowest, result.outward_peak_frame, n - 1, result.outward_peak_speed, kHoldBand);
  result.stroke_speed = speed[slowest];
  result.return_peak_frame = n - 1;
  result.return_peak_speed = speed[n - 1];
  result.at_end = true;
  result.stroke_time_s = result.stroke_frame / frame_rate;
  *out_result = result;
  return true;
}

bool DetectStrokeJob::Fail(std::string reason) const {
  if (out_reason) *out_reason = std::move(reason);
  return false;
}

bool DetectStrokeJob::Run() const {
  if (!Validate()) return Fail(fmt::format("invalid input ({} frames, frame rate {})", wrist_positions.size(), frame_rate));
  const int n = static_cast<int>(wrist_positions.size());
  const int window = options.window | 1;  // odd
  const std::vector<float> speed = moving_average(median_filter(raw_speed(wrist_positions, frame_rate), window), window);
  if (out_speed) *out_speed = speed;

  // The extreme of the gesture: the wrist farthest from where it started.
  std::vector<float> distance(wrist_positions.size());
  for (int i = 0; i < n; ++i) distance[i] = glm::length(wrist_positions[i] - wrist_positions[0]);
  const int extreme = argmax(distance, 0, n - 1);
  const float reach = distance[extreme];
  if (reach < options.min_extent * arm_length)
    return Fail(fmt::format("no movement: the wrist moves at most {:.3g} from its start ({:.0f}% of the arm length, "
                            "need {:.0f}%); move the hand out to the target",
                            reach, 100.0f * reach / arm_length, 100.0f * options.min_extent));
  if (extreme < 1) return Fail("no outward phase: the wrist starts at its extreme; start the recording at rest");
  const float come_back = reach - distance[n - 1];
  if (come_back < options.min_return * reach || extreme >= n - 2) return StrokeAtEnd(speed, extreme, reach);

  StrokeResult result;
  result.extreme_frame = extreme;
  result.outward_peak_frame = argmax(speed, 0, extreme);
  result.return_peak_frame = argmax(speed, extreme, n - 1);
  result.outward_peak_speed = speed[result.outward_peak_frame];
  result.return_peak_speed = speed[result.return_peak_frame];
  const int lo = result.outward_peak_frame, hi = result.return_peak_frame;
  if (hi - lo < 2)
    return Fail("no stroke: the outward and return speed peaks are adjacent (the hand swings through its farthest "
                "point without slowing down); pause at the target");

  int stroke = lo;
  for (int i = lo + 1; i <= hi; ++i)
    if (speed[i] < speed[stroke]) stroke = i;
  result.stroke_frame = stroke;
  result.stroke_speed = speed[stroke];
  const float smaller_peak = std::min(result.outward_peak_speed, result.return_peak_speed);
  if (!(result.stroke_speed <= options.max_pause * smaller_peak)) return DriftingHold(speed, result);
  Refine(speed, window, result);
  *out_result = result;
  return true;
}

// Step 6: the minimum is not clearly below both peaks; a hold that drifts is still a stroke
// when the hand has slowed well below its outward speed and returns faster than it drifts.
bool DetectStrokeJob::DriftingHold(const std::vector<float>& speed, StrokeResult& result) const {
  const bool slowed = result.stroke_speed <= options.max_pause * result.outward_peak_speed;
  const bool returns_faster = result.stroke_speed <= options.max_drift_pause * result.return_peak_speed;
  if (!slowed || !returns_faster)
    return Fail(fmt::format("no clear stroke: the hand never slows down between the outward and return phases "
                            "(slowest {:.3g}/s, peaks {:.3g}/s and {:.3g}/s); pause at the target for a moment",
                            result.stroke_speed, result.outward_peak_speed, result.return_peak_speed));
  result.stroke_frame = arrival(speed, result.stroke_frame, result.outward_peak_frame, result.return_peak_frame,
                                result.outward_peak_speed, kDriftBand);
  result.stroke_time_s = result.stroke_frame / frame_rate;
  result.drifting_hold = true;
  *out_result = result;
  return true;
}

// Step 5's refinement of an accepted stroke: between the turning point (velocity reversal or
// parabola vertex) and a hold's arrival, by the length of the slow run around the minimum.
void DetectStrokeJob::Refine(const std::vector<float>& speed, int window, StrokeResult& result) const {
  const int lo = result.outward_peak_frame, hi = result.return_peak_frame;
  const int minimum = result.stroke_frame;
  const float smaller_peak = std::min(result.outward_peak_speed, result.return_peak_speed);
  // The slow run: the frames around the minimum within 5% of the speed range above it.
  const float plateau = result.stroke_speed + 0.05f * (smaller_peak - result.stroke_speed);
  int run_start = minimum, run_end = minimum;
  while (run_start - 1 > lo && speed[run_start - 1] <= plateau) --run_start;
  while (run_end + 1 < hi && speed[run_end + 1] <= plateau) ++run_end;
  const double position = StrokePosition(speed, window, minimum, lo, hi, run_start, run_end);
  result.stroke_frame = int(std::lround(position));
  result.stroke_time_s = position / frame_rate;
}

// A hold (the hand arrives, stays, returns): a run of at least two filter windows; its stroke
// is its first frame, so examples with holds of different lengths align on the moment the hand
// reaches the target (the minimum inside a hold is only noise). A turning point: a run of at
// most kTurnRun frames; its stroke is where the hand turns back. Between the two the stroke
// moves linearly with the run's length from the turning point to the run's first frame, so
// it never jumps when noise lengthens or shortens a plateau by a frame: a demonstrated take
// then aligns as the same capture imported from its file.
double DetectStrokeJob::StrokePosition(const std::vector<float>& speed, int window, int minimum, int lo, int hi,
                                       int run_start, int run_end) const {
  constexpr int kTurnRun = 3;
  const int hold_run = 2 * std::max(window, 3);
  const double hold_share =
      std::clamp(double(run_end - run_start + 1 - kTurnRun) / double(hold_run - kTurnRun), 0.0, 1.0);
  if (hold_share >= 1.0) return run_start;
  const double turn = TurningPoint(speed, window, minimum, lo, hi);
  return turn + hold_share * (run_start - turn);
}

// The filters move a minimum towards the slower side when the hand arrives faster than it
// leaves (or the reverse). Where the hand turns back, its velocity along the outward direction
// changes sign: that zero crossing near the minimum, linearly interpolated; when the hand
// slows and goes on sideways instead, the vertex of the parabola through the minimum.
double DetectStrokeJob::TurningPoint(const std::vector<float>& speed, int window, int minimum, int lo,
                                     int hi) const {
  const double reversal = velocity_reversal(wrist_positions, minimum, std::max(1, window / 2), lo, hi);
  if (reversal >= 0.0) return reversal;
  if (minimum <= lo || minimum >= hi) return minimum;
  const double a = speed[minimum - 1], b = speed[minimum], c = speed[minimum + 1];
  const double curvature = a - 2.0 * b + c;
  if (!(a > b && c > b && curvature > 0.0)) return minimum;
  return minimum + std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
}

std::vector<glm::vec3> wrist_track(const Skeleton& skeleton, const Motion& motion, int hand_joint) {
  std::vector<glm::vec3> track(motion.frame_count());
  std::vector<glm::mat4> model(skeleton.size());
  int root = 0;
  for (size_t i = 0; i < skeleton.size(); ++i)
    if (skeleton.parents[i] == Skeleton::kNoParent) {
      root = static_cast<int>(i);
      break;
    }
  for (size_t f = 0; f < motion.frame_count(); ++f) {
    LocalToModelJob fk{&skeleton, motion.frame_rotations(f), motion.root_translations[f], nullptr, model};
    fk.Run();
    // Relative to the root: the body drifting in the room is not hand movement.
    track[f] = position_of(model[hand_joint]) - position_of(model[root]);
  }
  return track;
}

Result<StrokeResult> detect_stroke(const Skeleton& skeleton, const Motion& motion, const PointerRig& rig,
                                   const StrokeOptions& options) {
  if (auto status = motion.validate(skeleton); !status) return status.error();
  const auto track = wrist_track(skeleton, motion, rig.chain.hand);
  StrokeResult result;
  std::string reason;
  DetectStrokeJob job;
  job.wrist_positions = track;
  job.frame_rate = motion.frame_rate;
  job.arm_length = rig.arm_length;
  job.options = options;
  job.out_result = &result;
  job.out_reason = &reason;
  if (!job.Run()) return make_error("motion '{}': {}", motion.name, reason);
  return result;
}

}  // namespace dx

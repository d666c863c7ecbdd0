#include "deixis/demo/segmentation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <variant>

#include <fmt/format.h>

#include "deixis/anim/fk.hpp"
#include "deixis/gesture/stroke.hpp"

namespace dx::demo {

// ---- options ------------------------------------------------------------------------------------

namespace {

struct OptionField {
  const char* name;
  std::variant<double SegmentationOptions::*, float SegmentationOptions::*, int SegmentationOptions::*> member;
  double min, max;
  bool min_exclusive;  // (min, max] instead of [min, max]
};

constexpr double kLarge = 3600.0;
const std::array<OptionField, 14> kOptionFields = {{
    {"sample_hz", &SegmentationOptions::sample_hz, 1.0, 1000.0, false},
    {"median_window", &SegmentationOptions::median_window, 1, 101, false},
    {"average_window", &SegmentationOptions::average_window, 1, 101, false},
    {"slope_s", &SegmentationOptions::slope_s, 0.0, 2.0, false},
    {"rest_speed", &SegmentationOptions::rest_speed, 0.0, 10.0, true},
    {"rest_min_s", &SegmentationOptions::rest_min_s, 0.0, 60.0, true},
    {"min_duration_s", &SegmentationOptions::min_duration_s, 0.0, kLarge, false},
    {"max_duration_s", &SegmentationOptions::max_duration_s, 0.0, kLarge, true},
    {"max_hold_s", &SegmentationOptions::max_hold_s, 0.0, kLarge, true},
    {"min_extent", &SegmentationOptions::min_extent, 0.0, 10.0, true},
    {"min_return", &SegmentationOptions::min_return, 0.0, 1.0, true},
    {"max_pause", &SegmentationOptions::max_pause, 0.0, 1.0, true},
    {"second_stroke", &SegmentationOptions::second_stroke, 0.0, 1.0, true},
    {"stroke_hz", &SegmentationOptions::stroke_hz, 5.0, 1000.0, false},
}};

std::string known_keys() {
  std::string keys;
  for (const OptionField& field : kOptionFields) keys += (keys.empty() ? "" : ", ") + std::string(field.name);
  return keys;
}

const OptionField* find_field(std::string_view key) {
  for (const OptionField& field : kOptionFields)
    if (key == field.name) return &field;
  return nullptr;
}

bool is_integer_field(const OptionField& field) {
  return std::holds_alternative<int SegmentationOptions::*>(field.member);
}

double get_field(const SegmentationOptions& options, const OptionField& field) {
  return std::visit([&](auto member) { return double(options.*member); }, field.member);
}

// Range (and, for windows, oddness) of one value; the error names the key.
Status check_field(const OptionField& field, double value) {
  const bool low = field.min_exclusive ? !(value > field.min) : !(value >= field.min);
  if (!std::isfinite(value) || low || value > field.max) {
    return make_error("segmentation: '{}' must be {} {} and at most {}, not {}", field.name,
                      field.min_exclusive ? "above" : "at least", field.min, field.max, value);
  }
  if (is_integer_field(field) && (value != std::floor(value) || std::fmod(value, 2.0) == 0.0))
    return make_error("segmentation: '{}' must be an odd whole number of samples, not {}", field.name, value);
  return {};
}

Status set_field(SegmentationOptions& options, const OptionField& field, double value) {
  if (Status status = check_field(field, value); !status) return status;
  std::visit([&](auto member) { options.*member = static_cast<std::remove_reference_t<decltype(options.*member)>>(value); },
             field.member);
  return {};
}

Status validate(const SegmentationOptions& options) {
  for (const OptionField& field : kOptionFields)
    if (Status status = check_field(field, get_field(options, field)); !status) return status;
  if (!(options.max_duration_s > options.min_duration_s))
    return make_error("segmentation: 'max_duration_s' ({}) must be above 'min_duration_s' ({})", options.max_duration_s,
                      options.min_duration_s);
  return {};
}

}  // namespace

nlohmann::ordered_json to_json(const SegmentationOptions& options) {
  nlohmann::ordered_json json = nlohmann::ordered_json::object();
  for (const OptionField& field : kOptionFields) {
    if (is_integer_field(field)) json[field.name] = int(get_field(options, field));
    else json[field.name] = get_field(options, field);
  }
  return json;
}

Result<SegmentationOptions> segmentation_from_json(const nlohmann::json& json) {
  if (!json.is_object()) return make_error("segmentation: expected a JSON object, got {}", json.type_name());
  SegmentationOptions options;
  for (const auto& [key, value] : json.items()) {
    const OptionField* field = find_field(key);
    if (!field) return make_error("segmentation: unknown key '{}' (known: {})", key, known_keys());
    if (!value.is_number()) return make_error("segmentation: '{}' must be a number, not {}", key, value.dump());
    if (Status status = set_field(options, *field, value.get<double>()); !status) return status.error();
  }
  if (Status status = validate(options); !status) return status.error();
  return options;
}

Result<SegmentationOptions> parse_segmentation(std::string_view text, SegmentationOptions base) {
  size_t at = 0;
  while (at < text.size()) {
    const size_t begin = text.find_first_not_of(" \t\n", at);
    if (begin == std::string_view::npos) break;
    const size_t end = std::min(text.find_first_of(" \t\n", begin), text.size());
    const std::string_view item = text.substr(begin, end - begin);
    at = end;
    const size_t equals = item.find('=');
    if (equals == std::string_view::npos) return make_error("segmentation: '{}' is not key=value", item);
    const std::string key(item.substr(0, equals)), value(item.substr(equals + 1));
    const OptionField* field = find_field(key);
    if (!field) return make_error("segmentation: unknown key '{}' (known: {})", key, known_keys());
    char* parsed_end = nullptr;
    const double number = std::strtod(value.c_str(), &parsed_end);
    if (value.empty() || parsed_end != value.c_str() + value.size())
      return make_error("segmentation: '{}' must be a number, not '{}'", key, value);
    if (Status status = set_field(base, *field, number); !status) return status.error();
  }
  if (Status status = validate(base); !status) return status.error();
  return base;
}

// ---- the wrist track of the stream --------------------------------------------------------------

namespace {

// The hand joint's ancestors, root first: FK of only these gives the wrist.
std::vector<int> arm_path(const Skeleton& skeleton, int hand) {
  std::vector<int> path;
  for (int joint = hand; joint != Skeleton::kNoParent; joint = skeleton.parents[size_t(joint)]) path.push_back(joint);
  std::reverse(path.begin(), path.end());
  return path;
}

// The wrist relative to the root's position (as wrist_track does): the body drifting is no
// hand movement. Same composition as LocalToModelJob, on the path only.
glm::vec3 wrist_of(const Skeleton& skeleton, const std::vector<int>& path, const Pose& pose) {
  glm::mat4 model(1.0f);
  for (int joint : path) {
    const Transform& rest = skeleton.rest_local[size_t(joint)];
    glm::mat4 local = glm::mat4_cast(pose.local_rotations[size_t(joint)]);
    local[0] *= rest.scale.x;
    local[1] *= rest.scale.y;
    local[2] *= rest.scale.z;
    const bool root = skeleton.parents[size_t(joint)] == Skeleton::kNoParent;
    local[3] = glm::vec4(root ? pose.root_translation : rest.translation, 1.0f);
    model = model * local;
  }
  return position_of(model) - pose.root_translation;
}

// The median of the first `count` values (odd, at most the array's size).
float median_of(std::array<float, 101>& values, int count) {
  const auto middle = values.begin() + count / 2;
  std::nth_element(values.begin(), middle, values.begin() + count);
  return *middle;
}

Pose interpolate(const Pose& a, const Pose& b, float u) {
  Pose pose;
  pose.root_translation = glm::mix(a.root_translation, b.root_translation, u);
  pose.local_rotations.resize(a.local_rotations.size());
  for (size_t j = 0; j < a.local_rotations.size(); ++j) {
    const glm::quat q = glm::dot(a.local_rotations[j], b.local_rotations[j]) < 0.0f ? -b.local_rotations[j]
                                                                                     : b.local_rotations[j];
    pose.local_rotations[j] = glm::normalize(glm::slerp(a.local_rotations[j], q, u));
  }
  return pose;
}

}  // namespace

// ---- the stroke analysis of a finished segment --------------------------------------------------

namespace {

struct Extreme {
  int index;
  float speed;
  bool peak;
};

// Alternating minima and maxima of `speed`, starting and ending with a minimum (the rests).
std::vector<Extreme> extremes(const std::vector<float>& speed) {
  std::vector<Extreme> out{{0, speed.front(), false}};
  for (int i = 1; i < int(speed.size()); ++i) {
    Extreme& last = out.back();
    const float v = speed[size_t(i)];
    if (last.peak ? v > last.speed : v < last.speed) last = {i, v, last.peak};         // further the same way
    else if (last.peak ? v < last.speed : v > last.speed) out.push_back({i, v, !last.peak});  // turned
  }
  if (out.back().peak) out.push_back({int(speed.size()) - 1, speed.back(), false});
  return out;
}

// Removes the peak at `p` (odd position) with the shallower of its two neighbouring minima.
void merge_peak(std::vector<Extreme>& e, size_t p) {
  const size_t drop = e[p - 1].speed > e[p + 1].speed ? p - 1 : p + 1;
  e.erase(e.begin() + std::ptrdiff_t(std::max(p, drop)));
  e.erase(e.begin() + std::ptrdiff_t(std::min(p, drop)));
}

// The clear speed minima between two movements: peaks lower than half `ratio` x the fastest
// are jitter (a hold's noise); a minimum that does not drop below `ratio` x the smaller of its neighbouring peaks
// joins them into one movement. A pointing gesture has one (its stroke); a wave has several.
std::vector<int> clear_minima(const std::vector<float>& speed, float ratio) {
  std::vector<Extreme> e = extremes(speed);
  const float fastest = *std::max_element(speed.begin(), speed.end());
  for (size_t p = 1; p + 1 < e.size();) {
    if (e[p].speed < 0.5f * ratio * fastest) merge_peak(e, p);
    else p += 2;
  }
  for (bool merged = true; merged && e.size() > 3;) {
    merged = false;
    size_t shallowest = 0;
    float worst = ratio;
    for (size_t v = 2; v + 2 < e.size(); v += 2) {
      const float depth = e[v].speed / std::min(e[v - 1].speed, e[v + 1].speed);
      if (depth > worst) worst = depth, shallowest = v;
    }
    if (shallowest) {
      const size_t smaller = e[shallowest - 1].speed < e[shallowest + 1].speed ? shallowest - 1 : shallowest + 1;
      e.erase(e.begin() + std::ptrdiff_t(std::max(smaller, shallowest)));
      e.erase(e.begin() + std::ptrdiff_t(std::min(smaller, shallowest)));
      merged = true;
    }
  }
  std::vector<int> minima;
  for (size_t v = 2; v + 2 < e.size(); v += 2) minima.push_back(e[v].index);
  return minima;
}

std::string times_of(const std::vector<int>& samples, double sample_hz) {
  std::string text;
  for (int s : samples) text += fmt::format("{}{:.2f} s", text.empty() ? "" : ", ", s / sample_hz);
  return text;
}

// The reasons a user can act on, from the shape of the segment's wrist track.
std::string shape_reason(const std::vector<glm::vec3>& track, float arm_length, const SegmentationOptions& o) {
  float reach = 0.0f;
  for (const glm::vec3& p : track) reach = std::max(reach, glm::length(p - track.front()));
  if (reach < o.min_extent * arm_length) {
    return fmt::format("the hand never leaves rest: it moves {:.0f}% of the arm length from where it started "
                       "(a gesture needs {:.0f}%)", 100.0f * reach / arm_length, 100.0f * o.min_extent);
  }
  const float away = glm::length(track.back() - track.front());
  if (reach - away < o.min_return * reach) {
    return fmt::format("no return phase: the hand stops {:.0f}% of its reach away from where it started "
                       "(bring it back to rest after pointing)", 100.0f * away / reach);
  }
  return {};
}

}  // namespace

// ---- the segmenter ------------------------------------------------------------------------------

struct StreamSegmenter::State {
  enum class Phase { kWaitRest, kRest, kMoving, kHold };

  struct Sample {
    double time_s;
    glm::vec3 wrist;
    Pose pose;
    glm::vec3 clean{0.0f};  // the wrist after the sliding median
    float raw_speed = 0.0f, median_speed = 0.0f, speed = 0.0f;  // speed: filtered
  };

  // Configuration, fixed at construction.
  const Skeleton* skeleton;
  const PointerRig* rig;
  SegmentationOptions options;
  std::vector<int> path;
  int slope_half, median_half, average_half, rest_samples;
  float rest_threshold;

  // The resampler: grid sample g sits at time_of(g); its pose is interpolated there, its wrist
  // is the mean of the input wrists within half a grid step of it (an anti-aliasing box, so
  // a stream faster than sample_hz has its noise averaged rather than dropped).
  struct Cell {
    Pose pose;
    glm::vec3 wrist_at_centre{0.0f}, wrist_sum{0.0f};
    int count = 0;
  };
  bool started = false;
  double first_time_s = 0.0, last_input_s = 0.0;
  Pose last_input_pose;
  glm::vec3 last_input_wrist{0.0f};
  long next_grid = 0;     // the oldest cell not yet finished
  std::deque<Cell> cells;  // cells[0] is grid sample next_grid

  // Grid samples; history[0] has the absolute index `base`.
  std::deque<Sample> history;
  long base = 0;

  // The rest and segment state, on the filtered speed.
  Phase phase = Phase::kWaitRest;
  long low_run = 0, low_start = 0;
  long segment_start = 0;
  long hold_start = 0, hold_exit = 0;  // the last hold of the open segment (0: none)
  float latest_speed = 0.0f;
  int segment_count = 0;
  std::vector<Segment> finished;

  State(const Skeleton& s, const PointerRig& r, const SegmentationOptions& o)
      : skeleton(&s), rig(&r), options(o), path(arm_path(s, r.chain.hand)) {
    // Options come checked (parse_segmentation); the clamps only keep bad ones in bounds.
    options.sample_hz = std::clamp(o.sample_hz, 1.0, 1000.0);
    slope_half = std::max(1, int(std::lround(0.5 * o.slope_s * options.sample_hz)));
    median_half = std::clamp(o.median_window, 1, 101) / 2;
    average_half = std::clamp(o.average_window, 1, 101) / 2;
    rest_samples = std::max(1, int(std::lround(o.rest_min_s * options.sample_hz)));
    rest_threshold = o.rest_speed * r.arm_length;
  }

  Sample& at(long index) { return history[size_t(index - base)]; }
  double time_of(long index) const { return first_time_s + double(index) / options.sample_hz; }

  void push(double time_s, const Pose& pose);
  void add_grid_sample(Sample sample);
  void filter(long newest);
  void step(long index);
  void step_moving(long index, bool low);
  void close(long end, std::string reason);
  long rest_exit(long index);
  float line_speed(long from, long to);
  long refine_start(long start);
  long refine_end(long end);
  std::vector<glm::vec3> stroke_track(long start, long end);
  Segment analyse(long start, long end);
  void trim();
};

void StreamSegmenter::State::push(double time_s, const Pose& pose) {
  if (pose.local_rotations.size() != skeleton->size() || !std::isfinite(time_s)) return;
  if (started && !(time_s > last_input_s)) return;
  const glm::vec3 wrist = wrist_of(*skeleton, path, pose);
  if (!started) {
    started = true;
    first_time_s = last_input_s = time_s;
    last_input_pose = pose;
    last_input_wrist = wrist;
  }
  // Poses at every grid time this sample passes, interpolated between the last input and it.
  const long nearest = std::lround((time_s - first_time_s) * options.sample_hz);
  for (long g = next_grid + long(cells.size()); g <= nearest; ++g) cells.emplace_back();
  for (long g = next_grid; g < next_grid + long(cells.size()); ++g) {
    const double t = time_of(g);
    if (t <= last_input_s && g != 0) continue;  // done by an earlier sample
    if (t > time_s) break;
    const double span = time_s - last_input_s;
    const float u = span > 0.0 ? float((t - last_input_s) / span) : 1.0f;
    Cell& cell = cells[size_t(g - next_grid)];
    cell.pose = interpolate(last_input_pose, pose, u);
    cell.wrist_at_centre = glm::mix(last_input_wrist, wrist, u);
  }
  Cell& mine = cells[size_t(nearest - next_grid)];
  mine.wrist_sum += wrist;
  ++mine.count;
  // Cells that no later sample can reach are finished.
  while (!cells.empty() && time_of(next_grid) + 0.5 / options.sample_hz < time_s && next_grid < nearest) {
    Cell cell = std::move(cells.front());
    cells.pop_front();
    const glm::vec3 mean = cell.count ? cell.wrist_sum / float(cell.count) : cell.wrist_at_centre;
    add_grid_sample({time_of(next_grid), mean, std::move(cell.pose)});
  }
  last_input_s = time_s;
  last_input_pose = pose;
  last_input_wrist = wrist;
}

void StreamSegmenter::State::add_grid_sample(Sample sample) {
  history.push_back(std::move(sample));
  filter(next_grid++);
  trim();
}

// Each stage runs as soon as its centred window is complete, so the filtered speed of sample
// j is known at sample j + slope_half + 2 median_half + average_half; every result is labelled
// with its own sample, which undoes the delay.
void StreamSegmenter::State::filter(long newest) {
  const long p = newest - median_half;  // 1. the sliding median of the wrist, per axis: a
  if (p - median_half < 0) return;      //    one-sample spike never reaches the speed
  std::array<float, 101> window{};
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = -median_half; k <= median_half; ++k) window[size_t(k + median_half)] = at(p + k).wrist[axis];
    at(p).clean[axis] = median_of(window, 2 * median_half + 1);
  }
  const long c = p - slope_half;  // 2. velocity: least-squares slope over [c - h, c + h]
  if (c - slope_half < median_half) return;
  at(c).raw_speed = line_speed(c - slope_half, c + slope_half);

  const long m = c - median_half;  // 3. the sliding median of the speed
  if (m - median_half < median_half + slope_half) return;
  for (int k = -median_half; k <= median_half; ++k) window[size_t(k + median_half)] = at(m + k).raw_speed;
  at(m).median_speed = median_of(window, 2 * median_half + 1);

  const long a = m - average_half;  // 4. the moving average
  if (a - average_half < 2 * median_half + slope_half) return;
  double total = 0.0;
  for (int k = -average_half; k <= average_half; ++k) total += at(a + k).median_speed;
  at(a).speed = latest_speed = float(total / (2 * average_half + 1));
  step(a);
}

// The rest / segment state machine, one filtered sample at a time.
void StreamSegmenter::State::step(long index) {
  const bool low = at(index).speed < rest_threshold;
  if (low) {
    if (low_run++ == 0) low_start = index;
  } else {
    low_run = 0;
  }
  switch (phase) {
    case Phase::kWaitRest:
      if (low_run >= rest_samples) phase = Phase::kRest;
      break;
    case Phase::kRest:
      if (!low) {  // the hand leaves rest
        segment_start = rest_exit(index);
        phase = Phase::kMoving;
      }
      break;
    case Phase::kMoving:
    case Phase::kHold:
      step_moving(index, low);
      break;
  }
}

void StreamSegmenter::State::step_moving(long index, bool low) {
  const double elapsed = at(index).time_s - at(segment_start).time_s;
  if (elapsed > options.max_duration_s) {
    close(index, fmt::format("too long: the hand did not come back to rest within {:.1f} s (max_duration_s)",
                             options.max_duration_s));
    phase = Phase::kWaitRest;
    low_run = 0;
    return;
  }
  if (phase == Phase::kHold) {
    if (!low) {
      hold_exit = rest_exit(index);
      phase = Phase::kMoving;
    } else if (at(index).time_s - at(hold_start).time_s > options.max_hold_s) {
      close(hold_start, fmt::format("no return phase: the hand stayed away from rest for more than {:.1f} s "
                                    "(bring it back to rest after pointing)", options.max_hold_s));
      phase = Phase::kRest;
    }
    return;
  }
  if (low_run < rest_samples) return;
  // At rest again. Back where an earlier hold was: that hold was a new rest (the hand went
  // somewhere and stayed, then moved from there), so it ends a segment without a return and
  // the movement since is a segment of its own.
  const glm::vec3 here = at(low_start).clean;
  if (hold_start > segment_start &&
      glm::length(here - at(hold_start).clean) < glm::length(here - at(segment_start).clean)) {
    close(hold_start, "no return phase: the hand moved away from rest and stayed there (bring it back to rest "
                      "after pointing)");
    segment_start = hold_exit;
  }
  hold_start = 0;
  // The end of the segment, unless the hand rests far from where it started (a hold at the
  // target; the return follows).
  if (shape_reason(stroke_track(segment_start, low_start), rig->arm_length, options).starts_with("no return phase")) {
    phase = Phase::kHold;
    hold_start = low_start;
    return;
  }
  close((low_start + refine_end(low_start)) / 2, {});
  phase = Phase::kRest;
}

// The rest exit near the filtered speed's threshold crossing at `index`: between that
// crossing (the centred filters see the movement early) and refine_start's (late).
long StreamSegmenter::State::rest_exit(long index) {
  const float before = at(index - 1).speed, now = at(index).speed;
  const float u = (rest_threshold - before) / std::max(now - before, 1e-12f);
  const long crossing = u < 0.5f ? index - 1 : index;
  return (crossing + refine_start(crossing) + 1) / 2;
}

// Speed of the least-squares line through the wrist positions of samples [from, to].
float StreamSegmenter::State::line_speed(long from, long to) {
  const double mid = 0.5 * double(from + to);
  glm::dvec3 sum(0.0);
  double weight = 0.0;
  for (long k = from; k <= to; ++k) {
    sum += (double(k) - mid) * glm::dvec3(at(k).clean);
    weight += (double(k) - mid) * (double(k) - mid);
  }
  return weight > 0.0 ? float(glm::length(sum) * options.sample_hz / weight) : 0.0f;
}

// The centred filters see the movement before it starts (and after it ends) by up to their
// span: the filtered speed crosses the threshold early at the rest exit and late at the rest
// entry. Within that span, the exit is where a line through the samples up to it (the past
// only: still at rest before the exit) first moves faster than the threshold.
long StreamSegmenter::State::refine_start(long start) {
  const long span = slope_half + 2L * median_half + average_half, window = 2L * slope_half;
  for (long k = start; k <= std::min(start + span, next_grid - 1 - median_half); ++k)
    if (k - window >= base && line_speed(k - window, k) >= rest_threshold) return k;
  return start;
}

// ... and the entry is where a line through the samples from it on (the future only) has
// come down below the threshold.
long StreamSegmenter::State::refine_end(long end) {
  const long span = slope_half + 2L * median_half + average_half, window = 2L * slope_half;
  for (long k = end; k >= std::max(end - span, segment_start + 1); --k)
    if (k + window < next_grid - median_half && line_speed(k, k + window) >= rest_threshold) return std::min(end, k + 1);
  return end;
}

// The segment's wrist track at stroke_hz, each sample the mean of the grid samples within one
// stroke-rate period of it: the sensors' noise averages out, the shape stays.
std::vector<glm::vec3> StreamSegmenter::State::stroke_track(long start, long end) {
  const double t0 = at(start).time_s, duration = at(end).time_s - t0;
  const long reach = std::max(0L, long(std::floor(options.sample_hz / options.stroke_hz)));
  std::vector<glm::vec3> track;
  for (long i = 0; i / options.stroke_hz <= duration + 1e-9; ++i) {
    const long centre = start + std::lround(i / options.stroke_hz * options.sample_hz);
    glm::vec3 sum(0.0f);
    int count = 0;
    for (long k = std::max(start, centre - reach); k <= std::min(end, centre + reach); ++k, ++count) sum += at(k).clean;
    track.push_back(sum / float(std::max(count, 1)));
  }
  return track;
}

void StreamSegmenter::State::close(long end, std::string reason) {
  Segment segment = reason.empty() ? analyse(segment_start, end) : Segment{};
  segment.start_s = at(segment_start).time_s;
  segment.end_s = at(end).time_s;
  if (!reason.empty()) segment.reason = std::move(reason);
  ++segment_count;
  finished.push_back(std::move(segment));
  hold_start = 0;
}

Segment StreamSegmenter::State::analyse(long start, long end) {
  Segment segment;
  const double duration = at(end).time_s - at(start).time_s;
  if (duration < options.min_duration_s) {
    segment.reason = fmt::format("too short: the hand was away from rest for {:.2f} s (a gesture takes at least "
                                 "{:.2f} s, min_duration_s)", duration, options.min_duration_s);
    return segment;
  }
  const std::vector<glm::vec3> track = stroke_track(start, end);
  if (segment.reason = shape_reason(track, rig->arm_length, options); !segment.reason.empty()) return segment;

  StrokeResult stroke;
  std::string why;
  std::vector<float> speed;
  DetectStrokeJob job{track, float(options.stroke_hz), rig->arm_length,
                      StrokeOptions{StrokeOptions{}.window, options.min_extent, options.min_return, options.max_pause},
                      &stroke, &why, &speed};
  if (!job.Run()) {
    segment.reason = why;
    return segment;
  }
  if (const std::vector<int> minima = clear_minima(speed, options.second_stroke); minima.size() > 1) {
    segment.reason = fmt::format("two strokes: the hand slows down {} times between leaving rest and coming back "
                                 "(at {} into the segment); demonstrate one movement out to the target and back",
                                 minima.size(), times_of(minima, options.stroke_hz));
    return segment;
  }
  segment.accepted = true;
  segment.stroke_time_s = stroke.stroke_time_s;
  segment.stroke_s = at(start).time_s + stroke.stroke_time_s;
  segment.motion.name = fmt::format("segment {}", segment_count + 1);
  segment.motion.frame_rate = float(options.sample_hz);
  segment.motion.resize(size_t(end - start + 1), skeleton->size());
  for (long k = start; k <= end; ++k) segment.motion.set_frame(size_t(k - start), at(k).pose);
  segment.stroke = pointing_at(*skeleton, *rig, segment.motion, segment.stroke_time_s);
  return segment;
}

// Keeps what the filters and an open segment still need.
void StreamSegmenter::State::trim() {
  const long newest = next_grid - 1;
  long keep = newest - 2L * (slope_half + 2L * median_half + average_half) - rest_samples - 2;
  if (phase == Phase::kMoving || phase == Phase::kHold) keep = std::min(keep, segment_start - 1);
  while (!history.empty() && base < keep) {
    history.pop_front();
    ++base;
  }
}

StreamSegmenter::StreamSegmenter(const Skeleton& skeleton, const PointerRig& rig, SegmentationOptions options)
    : skeleton_(&skeleton), rig_(&rig), options_(options), state_(std::make_shared<State>(skeleton, rig, options)) {}

void StreamSegmenter::push(double time_s, const Pose& pose) { state_->push(time_s, pose); }
std::vector<Segment> StreamSegmenter::take_segments() { return std::exchange(state_->finished, {}); }
void StreamSegmenter::reset() { state_ = std::make_shared<State>(*skeleton_, *rig_, options_); }
bool StreamSegmenter::at_rest() const {
  return state_->phase == State::Phase::kRest || state_->phase == State::Phase::kHold;
}
bool StreamSegmenter::in_segment() const {
  return state_->phase == State::Phase::kMoving || state_->phase == State::Phase::kHold;
}
double StreamSegmenter::filtered_speed() const { return state_->latest_speed; }

}  // namespace dx::demo

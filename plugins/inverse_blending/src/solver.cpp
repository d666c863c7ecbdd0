// The inverse blending solver: cone weights, the weight iteration, the final correction.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>

#include <time.h>

#include "deixis/core/math.hpp"
#include "deixis/core/quat.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

namespace {

// The stroke posture of a blend and what FK gives for it.
struct StrokeState {
  glm::vec3 root{0.0f};
  std::vector<glm::quat> local;
  std::vector<glm::mat4> model;
  Ray ray;
};

void blend_stroke(const PreparedCluster& cluster, std::span<const float> weights, StrokeState& state) {
  const size_t joints = cluster.skeleton->size();
  state.local.resize(joints);
  state.model.resize(joints);
  BlendPoseJob pose{cluster.motions, weights, cluster.stroke_frame, &state.root, state.local};
  pose.Run();
  LocalToModelJob fk{cluster.skeleton, state.local, state.root, nullptr, state.model};
  fk.Run();
  state.ray = pointer_ray(*cluster.skeleton, cluster.arm, state.model, cluster.tip_offset);
}

struct WristGoal {
  glm::vec3 position{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
};

// Moves the blend's wrist so that its finger ray passes through the target (see AimMode).
WristGoal aim_wrist(const StrokeState& state, const ArmJoints& arm, const glm::vec3& target,
                    const SolveOptions& options) {
  const glm::vec3 shoulder = position_of(state.model[arm.upper_arm]);
  const glm::vec3 wrist = position_of(state.model[arm.hand]);
  const glm::quat wrist_rotation = rotation_of(state.model[arm.hand]);
  const glm::vec3 f = state.ray.origin;
  const glm::vec3 d = state.ray.direction;
  if (options.aim == AimMode::Rotate) {
    // A point X on the ray as far from the shoulder as the target; the rotation about the
    // shoulder taking X to the target takes the whole ray through it.
    const float r = glm::length(target - shoulder);
    const float b = glm::dot(d, f - shoulder);
    const float disc = b * b - (glm::dot(f - shoulder, f - shoulder) - r * r);
    if (disc >= 0.0f) {
      const float s = -b + std::sqrt(disc);
      if (s > 0.0f) {
        const glm::vec3 x = f + s * d;
        const glm::quat turn = rotation_between(glm::normalize(x - shoulder), glm::normalize(target - shoulder));
        return {shoulder + turn * (wrist - shoulder), glm::normalize(turn * wrist_rotation)};
      }
    }
    // The target is nearer the shoulder than the fingertip: only bending the arm helps.
  }
  const glm::vec3 to_target = target - f;
  const float along = glm::dot(to_target, d);
  const float standoff = options.standoff_m * options.units_per_metre;
  const glm::vec3 shift = along >= standoff ? to_target - along * d : to_target - standoff * d;
  return {wrist + shift, wrist_rotation};
}

std::array<int, 3> ik_joints(const ArmJoints& arm) { return {arm.upper_arm, arm.forearm, arm.hand}; }

float posture_rms_deg(std::span<const glm::quat> a, std::span<const glm::quat> b, const ArmJoints& arm) {
  float sum = 0.0f;
  for (int j : ik_joints(arm)) {
    const float d = rotation_distance_deg(a[j], b[j]);
    sum += d * d;
  }
  return std::sqrt(sum / 3.0f);
}

// One weight update: minimise |sum_i w_i v_i|^2 + lambda |w - w_prev|^2 over the simplex of
// the support, v_i the tangent (log) offset of example i's stroke arm from the IK arm. The
// blend of the examples is, to first order, exp(sum_i w_i v_i) about the IK posture, so this is
// the least-squares step "make the blend come closer to the IK posture". Projected gradient.
void update_weights(const PreparedCluster& cluster, std::span<const glm::quat> ik_local, std::span<float> weights,
                    std::span<const char> support, float regularization) {
  const size_t n = cluster.motions.size();
  const auto joints = ik_joints(cluster.arm);
  std::vector<float> v(n * 9, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    if (!support[i]) continue;
    const auto x = cluster.motions[i]->frame_rotations(cluster.stroke_frame);
    for (size_t k = 0; k < 3; ++k) {
      const glm::vec3 t = rotation_log(glm::inverse(ik_local[joints[k]]) * x[joints[k]]);
      v[i * 9 + 3 * k + 0] = t.x;
      v[i * 9 + 3 * k + 1] = t.y;
      v[i * 9 + 3 * k + 2] = t.z;
    }
  }
  std::vector<float> gram(n * n, 0.0f);
  float trace = 0.0f;
  size_t active = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!support[i]) continue;
    ++active;
    for (size_t k = 0; k < n; ++k) {
      if (!support[k]) continue;
      float dot = 0.0f;
      for (size_t c = 0; c < 9; ++c) dot += v[i * 9 + c] * v[k * 9 + c];
      gram[i * n + k] = dot;
    }
    trace += gram[i * n + i];
  }
  if (active < 2) return;  // one example: nothing to move
  const float lambda = regularization * (trace / float(active) + 1e-8f);
  float lipschitz = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    float row = 0.0f;
    for (size_t k = 0; k < n; ++k) row += std::fabs(gram[i * n + k]);
    lipschitz = std::max(lipschitz, row);
  }
  const float step = 1.0f / (lipschitz + lambda);
  const std::vector<float> previous(weights.begin(), weights.end());
  std::vector<float> gradient(n);
  for (int it = 0; it < 60; ++it) {
    for (size_t i = 0; i < n; ++i) {
      float g = lambda * (weights[i] - previous[i]);
      for (size_t k = 0; k < n; ++k) g += gram[i * n + k] * weights[k];
      gradient[i] = g;
    }
    for (size_t i = 0; i < n; ++i) weights[i] -= step * gradient[i];
    project_to_simplex(weights, support);
  }
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

float to_mm(float units, const SolveOptions& options) { return units / options.units_per_metre * 1000.0f; }

// The final error, measured on the synthesized motion itself by FK at the stroke (sets
// final_ray and the final errors); returns the shoulder's position there.
glm::vec3 measure_final_error(const PreparedCluster& cluster, const glm::vec3& target, const SolveOptions& options,
                              SolveResult& result) {
  std::vector<glm::mat4> model(cluster.skeleton->size());
  LocalToModelJob fk{cluster.skeleton, result.motion.frame_rotations(cluster.stroke_frame),
                     result.motion.root_translations[cluster.stroke_frame], nullptr, model};
  fk.Run();
  result.final_ray = pointer_ray(*cluster.skeleton, cluster.arm, model, cluster.tip_offset);
  const PointingError after = pointing_error(result.final_ray, target);
  result.final_error_mm = to_mm(after.distance, options);
  result.final_error_deg = after.angle_deg;
  return position_of(model[cluster.arm.upper_arm]);
}

}  // namespace

glm::vec3 rotation_log(glm::quat q) {
  if (q.w < 0.0f) q = -q;
  const glm::vec3 v(q.x, q.y, q.z);
  const float s = glm::length(v);
  if (s < 1e-9f) return 2.0f * v;
  return v * (2.0f * std::atan2(s, q.w) / s);
}

void project_to_simplex(std::span<float> v, std::span<const char> support) {
  // Duchi et al. 2008: sort, find the threshold theta, clip.
  std::vector<float> u;
  u.reserve(v.size());
  for (size_t i = 0; i < v.size(); ++i)
    if (support[i]) u.push_back(v[i]);
  if (u.empty()) return;
  std::sort(u.begin(), u.end(), std::greater<float>());
  float cumulative = 0.0f;
  float theta = 0.0f;
  for (size_t k = 0; k < u.size(); ++k) {
    cumulative += u[k];
    const float t = (cumulative - 1.0f) / float(k + 1);
    if (u[k] - t > 0.0f) theta = t;
  }
  for (size_t i = 0; i < v.size(); ++i) v[i] = support[i] ? std::max(v[i] - theta, 0.0f) : 0.0f;
}

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::Ok: return "ok";
    case SolveStatus::Unreachable: return "unreachable";
    case SolveStatus::InsufficientExamples: return "insufficient_examples";
  }
  return "unknown";
}

Result<PreparedCluster> prepare_cluster(const Skeleton& skeleton, const ArmJoints& arm,
                                        std::vector<const Motion*> motions, size_t stroke_frame, float tip_offset) {
  if (Status s = skeleton.validate(); !s) return s.error();
  if (Status s = arm.validate(skeleton); !s) return s.error();
  if (motions.empty()) return make_error("cluster: no examples");
  PreparedCluster cluster;
  cluster.skeleton = &skeleton;
  cluster.arm = arm;
  cluster.stroke_frame = stroke_frame;
  cluster.tip_offset = tip_offset;
  cluster.frame_count = motions[0] ? motions[0]->frame_count() : 0;
  for (size_t i = 0; i < motions.size(); ++i) {
    if (!motions[i]) return make_error("cluster: example {} is missing", i);
    if (Status s = motions[i]->validate(skeleton); !s) return make_error("cluster: example {}: {}", i, s.message());
    if (motions[i]->frame_count() != cluster.frame_count)
      return make_error("cluster: example {} ('{}') has {} frames, example 0 has {}: examples must be time-aligned", i,
                        motions[i]->name, motions[i]->frame_count(), cluster.frame_count);
  }
  if (stroke_frame >= cluster.frame_count)
    return make_error("cluster: stroke frame {} is past the last frame {}", stroke_frame, cluster.frame_count - 1);
  cluster.motions = std::move(motions);
  std::vector<glm::mat4> model(skeleton.size());
  for (const Motion* m : cluster.motions) {
    LocalToModelJob fk{&skeleton, m->frame_rotations(stroke_frame), m->root_translations[stroke_frame], nullptr, model};
    fk.Run();
    cluster.stroke_wrist.push_back(position_of(model[arm.hand]));
    cluster.stroke_wrist_rot.push_back(rotation_of(model[arm.hand]));
    cluster.stroke_ray.push_back(pointer_ray(skeleton, arm, model, tip_offset));
    cluster.shoulder_at_stroke += position_of(model[arm.upper_arm]);
    if (arm.head >= 0) cluster.head_at_stroke += position_of(model[arm.head]);
  }
  cluster.shoulder_at_stroke /= float(cluster.motions.size());
  cluster.head_at_stroke /= float(cluster.motions.size());
  for (const Motion* m : cluster.motions) cluster.turn_pivot += m->root_translations[0];
  cluster.turn_pivot /= float(cluster.motions.size());
  cluster.turn_pivot.y = 0.0f;
  cluster.gaze = find_gaze_joints(skeleton, arm);
  cluster.steps = find_step_joints(skeleton);
  return cluster;
}

SolveResult synthesize_with_weights(const PreparedCluster& cluster, const glm::vec3& target,
                                    std::span<const float> weights, const SolveOptions& options) {
  SolveResult result;
  result.weights.assign(weights.begin(), weights.end());
  BlendMotionJob blend{cluster.motions, weights, &result.motion};
  blend.Run();
  result.motion.name = "point";

  StrokeState state;
  blend_stroke(cluster, weights, state);
  const PointingError before = pointing_error(state.ray, target);
  result.blend_error_mm = to_mm(before.distance, options);
  result.blend_error_deg = before.angle_deg;

  bool ik_reached = true;
  std::string ik_limit;  // the joint limit that kept the wrist from its goal, if one did
  const bool no_solver = options.apply_ik && !options.ik;  // a caller's bug: said, never silent
  if (options.apply_ik && options.ik) {
    const WristGoal goal = aim_wrist(state, cluster.arm, target, options);
    std::vector<glm::quat> ik_local = state.local;
    ArmIkRequest request{cluster.skeleton, cluster.arm, state.root, ik_local, goal.position, goal.rotation};
    request.explain = true;  // an unreachable result names the joint limit that stops the arm
    const ArmIkOutcome outcome = options.ik(request);
    ik_reached = outcome.reached;
    ik_limit = outcome.limit;
    const auto joints = ik_joints(cluster.arm);
    std::array<glm::quat, 3> corrections;
    for (size_t k = 0; k < 3; ++k) {
      corrections[k] = glm::normalize(glm::inverse(state.local[joints[k]]) * ik_local[joints[k]]);
      result.max_correction_deg =
          std::max(result.max_correction_deg, rotation_distance_deg(state.local[joints[k]], ik_local[joints[k]]));
    }
    const float fps = result.motion.frame_rate;
    const size_t last = result.motion.frame_count() - 1;
    CorrectionFadeJob fade;
    fade.joints = joints;
    fade.corrections = corrections;
    fade.stroke_frame = cluster.stroke_frame;
    fade.hold_before = std::min<size_t>(static_cast<size_t>(std::lround(options.hold_before_s * fps)), cluster.stroke_frame);
    fade.hold_after =
        std::min<size_t>(static_cast<size_t>(std::lround(options.hold_after_s * fps)), last - cluster.stroke_frame);
    const size_t plateau_start = cluster.stroke_frame - fade.hold_before;
    const size_t plateau_end = cluster.stroke_frame + fade.hold_after;
    fade.fade_in = options.fade_in_s < 0.0f ? plateau_start : static_cast<size_t>(std::lround(options.fade_in_s * fps));
    fade.fade_out =
        options.fade_out_s < 0.0f ? last - plateau_end : static_cast<size_t>(std::lround(options.fade_out_s * fps));
    fade.motion = &result.motion;
    fade.Run();
  }

  const glm::vec3 shoulder = measure_final_error(cluster, target, options, result);
  if (no_solver) {
    result.status = SolveStatus::Unreachable;
    result.reason = std::string(kNoIkSolver);
  } else if (result.final_error_mm > options.tolerance_mm) {
    result.status = SolveStatus::Unreachable;
    result.reason = fmt::format(
        "target ({:.3f}, {:.3f}, {:.3f}) at {:.2f} m from the shoulder: the finger ray misses it by {:.1f} mm "
        "(tolerance {:.1f} mm){}",
        target.x, target.y, target.z, glm::length(target - shoulder) / options.units_per_metre, result.final_error_mm,
        options.tolerance_mm,
        !options.apply_ik ? ", no IK applied"
        : ik_reached      ? ""
        : ik_limit.empty() ? "; the arm cannot reach the wrist goal"
                           : "; " + ik_limit);  // which limit to change (the reason has 255 bytes)
  }
  return result;
}

bool InverseBlendJob::Validate() const {
  return cluster && out && cluster->skeleton && !cluster->motions.empty() &&
         cluster->stroke_wrist.size() == cluster->motions.size() && options.units_per_metre > 0.0f &&
         options.cone_half_angle_deg > 0.0f && (options.ik || !options.apply_ik) && std::isfinite(target.x) && std::isfinite(target.y) &&
         std::isfinite(target.z);
}

namespace {

// The direction of every example at the target's distance from the apex: the point its finger
// ray reaches there (an example "points towards" it; its wrist alone can sit far off the
// apex-target line: a raised hand near the shoulder points up while its wrist is level with it).
std::vector<glm::vec3> example_aims(const PreparedCluster& c, const glm::vec3& apex, const glm::vec3& target) {
  const float reach = glm::length(target - apex);
  std::vector<glm::vec3> aims(c.motions.size());
  for (size_t i = 0; i < aims.size(); ++i) aims[i] = c.stroke_ray[i].origin + reach * c.stroke_ray[i].direction;
  return aims;
}

glm::vec3 cone_apex(const PreparedCluster& c, const SolveOptions& options) {
  const bool eyes = options.origin == ConeOrigin::Eyes && c.arm.head >= 0;
  return eyes ? c.head_at_stroke : c.shoulder_at_stroke;
}

// The reason of insufficient_examples: where the target is and what would help.
void refuse_direction(const glm::vec3& axis, float nearest_deg, const SolveOptions& options, size_t n,
                      SolveResult& result) {
  const std::string label = direction_label(axis);
  result.status = SolveStatus::InsufficientExamples;
  result.reason = fmt::format(
      "{}: no example within {:.0f} deg of the target direction (nearest at {:.0f} deg); demonstrate more "
      "gestures towards {}",
      label, options.max_direction_gap_deg, nearest_deg, label);
  result.weights.assign(n, 0.0f);
}

// The cone's initial weights, or false with result set to insufficient_examples when no
// example points near the target's direction.
bool coverage_weights(const PreparedCluster& c, const glm::vec3& target, const SolveOptions& options,
                      std::vector<float>& weights, SolveResult& result) {
  const size_t n = c.motions.size();
  const glm::vec3 apex = result.cone_apex;
  const glm::vec3 axis = result.cone_axis;
  const std::vector<glm::vec3> aims = example_aims(c, apex, target);
  float nearest_deg = 180.0f;
  for (size_t i = 0; i < n; ++i)
    for (const glm::vec3& v : {aims[i] - apex, c.stroke_wrist[i] - apex}) {
      if (glm::length(v) < 1e-9f) continue;
      nearest_deg =
          std::min(nearest_deg, degrees(std::acos(std::clamp(glm::dot(glm::normalize(v), axis), -1.0f, 1.0f))));
    }
  weights.assign(n, 0.0f);
  ConeWeightsJob cone;
  cone.apex = apex;
  cone.target = target;
  cone.half_angle_deg = options.cone_half_angle_deg;
  cone.widen_step_deg = options.cone_widen_step_deg;
  cone.max_half_angle_deg = std::max(options.cone_max_half_angle_deg, options.cone_half_angle_deg);
  cone.positions = options.cone_points == ConePoints::Aim ? std::span<const glm::vec3>(aims)
                                                          : std::span<const glm::vec3>(c.stroke_wrist);
  cone.out_weights = weights;
  cone.out_half_angle_deg = &result.cone_half_angle_deg;
  cone.out_widened = &result.cone_widened;
  const bool any_inside = cone.Run();
  if (nearest_deg <= options.max_direction_gap_deg && any_inside) return true;
  refuse_direction(axis, nearest_deg, options, n, result);
  return false;
}

// The weight iteration: blend the stroke posture only; the whole motion is blended once.
void iterate_weights(const PreparedCluster& c, const glm::vec3& target, const SolveOptions& options,
                     std::vector<float>& weights, SolveResult& result) {
  const size_t n = c.motions.size();
  std::vector<char> support(n);
  for (size_t i = 0; i < n; ++i) support[i] = weights[i] > 0.0f;
  StrokeState state;
  std::vector<glm::quat> ik_local;
  for (int it = 0; it < options.max_iterations; ++it) {
    blend_stroke(c, weights, state);
    IterationRecord record;
    const PointingError e = pointing_error(state.ray, target);
    record.pointing_error_mm = to_mm(e.distance, options);
    record.pointing_error_deg = e.angle_deg;
    const WristGoal goal = aim_wrist(state, c.arm, target, options);
    ik_local = state.local;
    const ArmIkRequest request{c.skeleton, c.arm, state.root, ik_local, goal.position, goal.rotation};
    options.ik(request);
    record.posture_error_deg = posture_rms_deg(state.local, ik_local, c.arm);
    std::vector<float> updated = weights;
    update_weights(c, ik_local, updated, support, options.regularization);
    for (size_t i = 0; i < n; ++i) record.weight_change += std::fabs(updated[i] - weights[i]);
    weights = std::move(updated);
    result.history.push_back(record);
    ++result.iterations;
    if (record.weight_change < options.weight_tolerance) break;
  }
}

// WeightMethod::Directions: kernel weights in the plane of stroke directions (w0), then the
// weights whose plain blend points at the target, nearest w0: each step measures the blend's own
// ray by FK and corrects the linear model sum_i w_i x_i by the difference (a secant step), so the
// final IK correction is left with what blending cannot do. False: outside the coverage.
bool direction_weights(const PreparedCluster& c, const glm::vec3& target, const SolveOptions& options,
                       std::vector<float>& weights, SolveResult& result) {
  const size_t n = c.motions.size();
  const glm::vec3 apex = result.cone_apex;
  const float reach = glm::length(target - apex);
  const DirectionPlane plane(apex, target);
  const std::vector<glm::vec2> points = example_directions(c, apex, target, plane);
  float nearest_deg = 180.0f;
  for (const glm::vec2& p : points) nearest_deg = std::min(nearest_deg, degrees(glm::length(p)));
  // Inside the cone of the examples' own directions a target is always solved; outside it, a
  // target near an example still is (a little extrapolation), one far from every example not.
  const Coverage coverage = coverage_of(c, apex, reach);
  const float from_axis = degrees(std::acos(std::clamp(glm::dot(coverage.axis, result.cone_axis), -1.0f, 1.0f)));
  if (from_axis > coverage.half_angle_deg && nearest_deg > options.max_direction_gap_deg) {
    refuse_direction(result.cone_axis, nearest_deg, options, n, result);
    return false;
  }
  float bandwidth = 0.0f;
  const std::vector<float> w0 = kernel_weights(points, options.kernel, &bandwidth);
  result.cone_half_angle_deg = degrees(options.kernel.support * bandwidth);  // the cone adapted to the spread
  weights = w0;
  if (!options.iterate) return true;
  std::vector<char> support(n);
  float variance = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    support[i] = w0[i] > 0.0f;
    variance += w0[i] * glm::dot(points[i], points[i]);
  }
  const float mu = options.kernel.regularization * (variance + 1e-8f);
  StrokeState state;
  for (int it = 0; it < options.kernel.pointing_iterations; ++it) {
    blend_stroke(c, weights, state);
    glm::vec2 predicted(0.0f);
    for (size_t i = 0; i < n; ++i) predicted += weights[i] * points[i];
    const glm::vec2 bias = plane.point(state.ray.origin + reach * state.ray.direction - apex) - predicted;
    IterationRecord record;
    const PointingError e = pointing_error(state.ray, target);
    record.pointing_error_mm = to_mm(e.distance, options);
    record.pointing_error_deg = e.angle_deg;
    std::vector<float> updated = weights;
    pointing_weights(points, bias, w0, support, mu, updated);
    for (size_t i = 0; i < n; ++i) record.weight_change += std::fabs(updated[i] - weights[i]);
    weights = std::move(updated);
    result.history.push_back(record);
    ++result.iterations;
    if (record.weight_change < options.weight_tolerance) break;
  }
  return true;
}

// Inverse blending towards `target` in the body's frame as the examples stand (no turn).
void solve_in_place(const PreparedCluster& c, const glm::vec3& target, const SolveOptions& options,
                    SolveResult& result) {
  const size_t n = c.motions.size();
  result = SolveResult{};
  const glm::vec3 apex = cone_apex(c, options);
  result.cone_apex = apex;
  if (glm::length(target - apex) < 1e-6f * options.units_per_metre) {
    result.status = SolveStatus::Unreachable;
    result.reason = "the target is at the pointing origin: no direction to point in";
    result.weights.assign(n, 0.0f);
    return;
  }
  result.cone_axis = glm::normalize(target - apex);
  std::vector<float> weights;
  if (options.weight_method == WeightMethod::Directions) {
    if (!direction_weights(c, target, options, weights, result)) return;
  } else {
    if (!coverage_weights(c, target, options, weights, result)) return;
    if (options.iterate && options.apply_ik && options.ik) iterate_weights(c, target, options, weights, result);
  }

  SolveResult final = synthesize_with_weights(c, target, weights, options);
  final.iterations = result.iterations;
  final.history = std::move(result.history);
  final.cone_widened = result.cone_widened;
  final.cone_half_angle_deg = result.cone_half_angle_deg;
  final.cone_apex = result.cone_apex;
  final.cone_axis = result.cone_axis;
  if (final.cone_widened && final.status == SolveStatus::Ok)
    final.reason = fmt::format("cone widened from {:.0f} to {:.0f} deg to find examples", options.cone_half_angle_deg,
                               final.cone_half_angle_deg);
  result = std::move(final);
}

// The head looks at `target` (body frame) around the stroke of a synthesized motion.
void look_at(const PreparedCluster& c, const glm::vec3& target, const SolveOptions& options, SolveResult& result) {
  if (!options.gaze.enabled || !c.gaze.has_head() || result.motion.frame_count() == 0) return;
  GazeJob gaze{c.skeleton, c.gaze, target, c.stroke_frame, options.gaze, &result.motion, &result.gaze};
  gaze.Run();
}

float wrap_deg(float a) { return degrees(std::atan2(std::sin(radians(a)), std::cos(radians(a)))); }

// The yaw that brings the target into the examples' coverage: halfway between the azimuth of
// the example pointing nearest the target (the smallest turn) and the azimuth of the coverage's
// centre (the mean of the examples' directions), so the cone holds several examples.
float coverage_yaw(const PreparedCluster& c, const glm::vec3& target, const SolveOptions& options) {
  const glm::vec3 apex = cone_apex(c, options);
  const glm::vec3 seen = target - apex;
  const float target_az = degrees(std::atan2(seen.x, seen.z));
  glm::vec2 centre(0.0f);
  float nearest_az = target_az, nearest_gap = 360.0f;
  for (const glm::vec3& aim : example_aims(c, apex, target)) {
    const glm::vec2 flat(aim.x - apex.x, aim.z - apex.z);
    if (glm::length(flat) < 1e-9f) continue;
    centre += glm::normalize(flat);
    const float az = degrees(std::atan2(flat.x, flat.y));
    if (std::fabs(wrap_deg(az - target_az)) < nearest_gap) {
      nearest_gap = std::fabs(wrap_deg(az - target_az));
      nearest_az = az;
    }
  }
  if (glm::length(centre) < 1e-9f) return 0.0f;
  const float centre_az = degrees(std::atan2(centre.x, centre.y));
  const float goal_az = nearest_az + 0.5f * wrap_deg(centre_az - nearest_az);
  return yaw_towards(c.turn_pivot, apex, target, goal_az);
}

// Turns the body so the target lies in the coverage, solves there and turns the result (motion,
// cone, ray) back into the model frame; the final error is measured again on the turned motion.
void solve_turned(const PreparedCluster& c, const glm::vec3& target, const SolveOptions& options, SolveResult& result) {
  const float yaw = coverage_yaw(c, target, options);
  if (std::fabs(yaw) < 1e-3f) return;
  const glm::vec3 pivot = c.turn_pivot;
  const glm::vec3 body_target = turn_point(target, pivot, -yaw);
  SolveResult turned;
  solve_in_place(c, body_target, options, turned);
  if (turned.motion.frame_count() == 0) {  // still no examples there, or no direction to point in
    result.reason += fmt::format("; turned by {:.0f} deg: {}", yaw, turned.reason);
    return;
  }
  look_at(c, body_target, options, turned);
  const float fps = turned.motion.frame_rate > 0.0f ? turned.motion.frame_rate : 30.0f;
  const size_t settle = size_t(std::lround(options.turn.settle_s * fps));
  const size_t last = turned.motion.frame_count() - 1;
  const Motion unturned = turned.motion;
  TurnJob turn{c.skeleton, pivot, yaw, c.stroke_frame > settle ? c.stroke_frame - settle : c.stroke_frame / 2,
               std::min(c.stroke_frame + settle, last), options.turn.turn_back, &turned.motion};
  turn.Run();
  if (options.turn.step && c.steps.valid() && options.ik) {
    StepJob step;
    step.skeleton = c.skeleton;
    step.joints = c.steps;
    step.unturned = &unturned;
    step.turn = &turn;
    step.ik = options.ik;
    step.lift = 0.05f * options.units_per_metre;
    step.dip = 0.02f * options.units_per_metre;
    step.motion = &turned.motion;
    step.out_slide = &turned.foot_slide_mm;
    turned.stepped = step.Run();
    turned.foot_slide_mm = to_mm(turned.foot_slide_mm, options);
  }
  const glm::quat q = glm::angleAxis(radians(yaw), glm::vec3(0.0f, 1.0f, 0.0f));
  turned.cone_apex = turn_point(turned.cone_apex, pivot, yaw);
  turned.cone_axis = q * turned.cone_axis;
  const glm::vec3 shoulder = measure_final_error(c, target, options, turned);
  if (turned.status == SolveStatus::Ok && turned.final_error_mm > options.tolerance_mm) {
    turned.status = SolveStatus::Unreachable;
    turned.reason = fmt::format("after turning {:.0f} deg the finger ray misses the target by {:.1f} mm (shoulder {:.2f} m away)",
                                yaw, turned.final_error_mm, glm::length(target - shoulder) / options.units_per_metre);
  }
  turned.turn_deg = yaw;
  turned.turn_pivot = pivot;
  result = std::move(turned);
}

}  // namespace

bool InverseBlendJob::Run() const {
  if (!Validate()) return false;
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_ms();
  SolveResult& result = *out;
  solve_in_place(*cluster, target, options, result);
  result.turn_pivot = cluster->turn_pivot;
  if (options.turn.enabled && result.status == SolveStatus::InsufficientExamples)
    solve_turned(*cluster, target, options, result);
  else
    look_at(*cluster, target, options, result);
  result.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  result.solve_cpu_ms = thread_cpu_ms() - cpu_start;
  return true;
}

Result<SolveResult> solve(const PreparedCluster& cluster, const glm::vec3& target, const SolveOptions& options) {
  SolveResult result;
  InverseBlendJob job{&cluster, target, options, &result};
  if (!job.Validate()) {
    if (!std::isfinite(target.x) || !std::isfinite(target.y) || !std::isfinite(target.z))
      return make_error("target: not a finite point");
    if (!(options.units_per_metre > 0.0f)) return make_error("options: units_per_metre must be positive");
    if (!(options.cone_half_angle_deg > 0.0f)) return make_error("options: cone half-angle must be positive");
    if (options.apply_ik && !options.ik) return make_error("options: {}", kNoIkSolver);
    return make_error("cluster: not prepared (call prepare_cluster first)");
  }
  job.Run();
  return result;
}

std::string elbow_limit_text(float limited_deg, float needed_deg, float given_min_deg, float given_max_deg) {
  if (std::fabs(needed_deg - limited_deg) < 0.5f) return "";
  const bool too_bent = needed_deg > limited_deg;
  const char* field = too_bent ? "elbow_flexion_max_deg" : "elbow_flexion_min_deg";
  const float given = too_bent ? given_max_deg : given_min_deg;
  const std::string bound = std::isnan(given) ? fmt::format("{} of the humanoid table", field)
                            : std::fabs(given - limited_deg) < 0.5f ? std::string(field)
                                : fmt::format("{} {:g}, widened to the blend's own", field, given);
  return fmt::format("elbow flexion limited to {:.0f} deg ({}), the goal needs {:.0f} deg", limited_deg, bound, needed_deg);
}

}  // namespace dx::blend

// Leave-one-out evaluation and the baselines.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "deixis/core/quat.hpp"
#include "deixis/inverse_blending/evaluation.hpp"

namespace dx::blend {

namespace {

double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

float angle_deg(const glm::vec3& a, const glm::vec3& b) {
  return degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

// Angle (degrees) of each example's stroke wrist from the axis apex -> target.
std::vector<float> angles_from_axis(const PreparedCluster& cluster, const glm::vec3& target) {
  const glm::vec3 apex = cluster.shoulder_at_stroke;
  const glm::vec3 axis = glm::normalize(target - apex);
  std::vector<float> angles;
  for (const glm::vec3& p : cluster.stroke_wrist)
    angles.push_back(degrees(std::acos(std::clamp(glm::dot(glm::normalize(p - apex), axis), -1.0f, 1.0f))));
  return angles;
}

float blend_pointing_error(const PreparedCluster& cluster, const glm::vec3& target, std::span<const float> weights,
                           std::vector<glm::quat>& local, std::vector<glm::mat4>& model) {
  glm::vec3 root;
  BlendPoseJob pose{cluster.motions, weights, cluster.stroke_frame, &root, local};
  pose.Run();
  LocalToModelJob fk{cluster.skeleton, local, root, nullptr, model};
  fk.Run();
  const Ray ray = pointer_ray(*cluster.skeleton, cluster.arm, model, cluster.tip_offset);
  return pointing_error(ray, target).distance;
}

}  // namespace

double frame_rms_deg(const Motion& a, const Motion& b, std::span<const int> joints, size_t frame) {
  double sum = 0.0;
  const auto ra = a.frame_rotations(frame);
  const auto rb = b.frame_rotations(frame);
  for (int j : joints) {
    const double d = rotation_distance_deg(ra[j], rb[j]);
    sum += d * d;
  }
  return joints.empty() ? 0.0 : std::sqrt(sum / double(joints.size()));
}

double jerk_rms(const Motion& motion, std::span<const int> joints) {
  const size_t frames = motion.frame_count();
  if (frames < 4 || joints.empty()) return 0.0;
  const double fps = motion.frame_rate > 0.0f ? motion.frame_rate : 30.0;
  double sum = 0.0;
  size_t count = 0;
  std::vector<glm::dvec3> velocity(frames - 1);
  for (int j : joints) {
    for (size_t f = 0; f + 1 < frames; ++f) {
      const glm::quat step = glm::inverse(motion.frame_rotations(f)[j]) * motion.frame_rotations(f + 1)[j];
      velocity[f] = glm::dvec3(rotation_log(step)) * fps;
    }
    for (size_t f = 0; f + 3 < frames; ++f) {
      // Second difference of the angular velocity: the jerk at frame f + 1.5.
      const glm::dvec3 jerk = (velocity[f + 2] - 2.0 * velocity[f + 1] + velocity[f]) * (fps * fps);
      sum += glm::dot(jerk, jerk);
      ++count;
    }
  }
  return count == 0 ? 0.0 : std::sqrt(sum / double(count));
}

double rms_deg(const Motion& a, const Motion& b, std::span<const int> joints) {
  const size_t frames = std::min(a.frame_count(), b.frame_count());
  double sum = 0.0;
  for (size_t f = 0; f < frames; ++f) {
    const double r = frame_rms_deg(a, b, joints, f);
    sum += r * r;
  }
  return frames == 0 ? 0.0 : std::sqrt(sum / double(frames));
}

void coordinate_search(const PreparedCluster& cluster, const glm::vec3& target, std::span<float> weights) {
  const size_t n = weights.size();
  std::vector<glm::quat> local(cluster.skeleton->size());
  std::vector<glm::mat4> model(cluster.skeleton->size());
  std::vector<float> trial(weights.begin(), weights.end());
  float best = blend_pointing_error(cluster, target, weights, local, model);
  float step = 0.25f;
  // Each coordinate moves by +-step, the others rescale to keep the sum 1; the step halves when
  // a sweep improves nothing.
  for (int sweep = 0; sweep < 200 && step > 1e-3f; ++sweep) {
    bool improved = false;
    for (size_t i = 0; i < n; ++i) {
      for (float sign : {1.0f, -1.0f}) {
        const float wi = std::clamp(weights[i] + sign * step, 0.0f, 1.0f);
        const float rest = 1.0f - weights[i];
        const float new_rest = 1.0f - wi;
        for (size_t k = 0; k < n; ++k)
          trial[k] = k == i ? wi : rest > 1e-9f ? weights[k] * new_rest / rest : new_rest / float(n - 1);
        const float e = blend_pointing_error(cluster, target, trial, local, model);
        if (e < best) {
          best = e;
          std::copy(trial.begin(), trial.end(), weights.begin());
          improved = true;
        }
      }
    }
    if (!improved) step *= 0.5f;
  }
}

Status LeaveOneOutJob::Run() const {
  if (!skeleton || !out) return make_error("eval loo: no skeleton or output");
  if (motions.size() < 3) return make_error("eval loo: {} examples; leave-one-out needs at least 3", motions.size());
  if (options.apply_ik && !options.ik) return make_error("eval loo: {}", kNoIkSolver);
  auto full = prepare_cluster(*skeleton, arm, motions, stroke_frame, options.tip_offset);
  if (!full) return full.error();
  out->clear();
  for (const char* m : kLooMethods) (*out)[m];
  if (out_coverage) *out_coverage = coverage_of(*full, full->shoulder_at_stroke, distance);
  std::vector<double> example_jerk;
  for (const Motion* m : motions) example_jerk.push_back(jerk_rms(*m, compare_joints));
  for (size_t k = 0; k < motions.size(); ++k) {
    std::vector<const Motion*> others;
    for (size_t i = 0; i < motions.size(); ++i)
      if (i != k) others.push_back(motions[i]);
    auto rest = prepare_cluster(*skeleton, arm, others, stroke_frame, options.tip_offset);
    if (!rest) return make_error("eval loo: without example {}: {}", k, rest.error().message);
    const Ray ray = full->stroke_ray[k];
    const glm::vec3 target = ray.origin + distance * ray.direction;
    const Motion& truth = *motions[k];
    const size_t n = others.size();

    // The examples' own jerk: the mean over those the methods blend (all but k).
    const double others_jerk =
        (std::accumulate(example_jerk.begin(), example_jerk.end(), 0.0) - example_jerk[k]) / double(n);
    const Coverage coverage = coverage_of(*rest, rest->shoulder_at_stroke, glm::length(target - rest->shoulder_at_stroke));
    const bool in_coverage = angle_deg(target - rest->shoulder_at_stroke, coverage.axis) <= coverage.half_angle_deg;

    auto record = [&](const char* method, const SolveResult& r, double ms) {
      MethodScores& s = (*out)[method];
      s.rms_deg.push_back(rms_deg(r.motion, truth, compare_joints));
      s.stroke_rms_deg.push_back(frame_rms_deg(r.motion, truth, compare_joints, stroke_frame));
      s.final_error_mm.push_back(r.final_error_mm);
      s.solve_ms.push_back(ms);
      s.max_correction_deg.push_back(r.max_correction_deg);
      s.jerk_ratio.push_back(others_jerk > 0.0 ? jerk_rms(r.motion, compare_joints) / others_jerk : 0.0);
      s.failed += r.status != SolveStatus::Ok;
      s.failed_in_coverage += r.status != SolveStatus::Ok && in_coverage;
    };

    {
      // The examples are compared as they are: no turn (every target lies on a real example's
      // ray) and no gaze (the left-out example's own head motion is the reference).
      SolveOptions o = options;
      o.turn.enabled = false;
      o.gaze.enabled = false;
      const auto start = std::chrono::steady_clock::now();
      auto r = solve(*rest, target, o);
      if (!r) return make_error("eval loo: example {}: {}", k, r.error().message);
      // A direction with no nearby example still gets a motion: fall back to the cone-free blend.
      if (r->status == SolveStatus::InsufficientExamples) {
        std::vector<float> uniform(n, 1.0f / float(n));
        *r = synthesize_with_weights(*rest, target, uniform, o);
        r->status = SolveStatus::InsufficientExamples;
      }
      record("inverse_blending", *r, elapsed_ms(start));
    }
    {
      const auto start = std::chrono::steady_clock::now();
      std::vector<float> uniform(n, 1.0f / float(n));
      record("ik_only", synthesize_with_weights(*rest, target, uniform, options), elapsed_ms(start));
    }
    const std::vector<float> angles = angles_from_axis(*rest, target);
    std::vector<size_t> order(n);
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return angles[a] < angles[b]; });
    {
      const auto start = std::chrono::steady_clock::now();
      std::vector<float> w(n, 0.0f);
      w[order[0]] = 1.0f;
      record("nearest_ik", synthesize_with_weights(*rest, target, w, options), elapsed_ms(start));
    }
    {
      const auto start = std::chrono::steady_clock::now();
      const size_t knn = std::min<size_t>(3, n);
      std::vector<float> w(n, 0.0f);
      // Kovar & Gleicher: w_i = 1/d_i - 1/d_(k+1), so the weights reach zero at the first
      // neighbour left out (with no such neighbour, plain 1/d_i).
      const double cutoff = knn < n ? 1.0 / std::max(angles[order[knn]], 1e-3f) : 0.0;
      float sum = 0.0f;
      for (size_t r = 0; r < knn; ++r) {
        const double d = std::max(angles[order[r]], 1e-3f);
        w[order[r]] = static_cast<float>(std::max(1.0 / d - cutoff, 0.0));
        sum += w[order[r]];
      }
      if (sum <= 0.0f) w[order[0]] = sum = 1.0f;
      for (float& x : w) x /= sum;
      record("knn_ik", synthesize_with_weights(*rest, target, w, options), elapsed_ms(start));
    }
    {
      const auto start = std::chrono::steady_clock::now();
      std::vector<float> w(n, 1.0f / float(n));
      coordinate_search(*rest, target, w);
      SolveOptions o = options;
      o.apply_ik = false;
      record("coordinate_search", synthesize_with_weights(*rest, target, w, o), elapsed_ms(start));
    }
  }
  return {};
}

}  // namespace dx::blend

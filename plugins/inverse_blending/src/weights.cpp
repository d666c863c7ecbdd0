// The examples' coverage (the cone of their stroke directions) and the weights of the solver:
// kernel interpolation in the space of stroke directions, refined on the blend's own pointing.
#include <algorithm>
#include <cmath>

#include "deixis/core/math.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

namespace {

float angle_between_deg(const glm::vec3& a, const glm::vec3& b) {
  return degrees(std::acos(std::clamp(glm::dot(a, b), -1.0f, 1.0f)));
}

}  // namespace

Coverage coverage_of(const PreparedCluster& cluster, const glm::vec3& apex, float reach) {
  Coverage c;
  std::vector<glm::vec3> directions;
  glm::vec3 sum(0.0f);
  for (const Ray& ray : cluster.stroke_ray) {
    const glm::vec3 v = ray.origin + reach * ray.direction - apex;
    if (glm::length(v) < 1e-9f) continue;
    directions.push_back(glm::normalize(v));
    sum += directions.back();
  }
  if (directions.empty() || glm::length(sum) < 1e-9f) return c;
  c.axis = glm::normalize(sum);
  double squares = 0.0;
  for (const glm::vec3& d : directions) {
    const float a = angle_between_deg(d, c.axis);
    c.half_angle_deg = std::max(c.half_angle_deg, a);
    squares += double(a) * a;
  }
  c.spread_deg = float(std::sqrt(squares / double(directions.size())));
  return c;
}

DirectionPlane::DirectionPlane(const glm::vec3& apex, const glm::vec3& target) {
  const glm::vec3 v = target - apex;
  if (glm::length(v) > 1e-12f) t = glm::normalize(v);
  // Any basis of the plane normal to t: distances in the plane do not depend on it.
  const glm::vec3 helper = std::fabs(t.y) < 0.9f ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(0.0f, 0.0f, 1.0f);
  e1 = glm::normalize(glm::cross(helper, t));
  e2 = glm::cross(t, e1);
}

glm::vec2 DirectionPlane::point(const glm::vec3& direction) const {
  const float length = glm::length(direction);
  if (length < 1e-12f) return glm::vec2(0.0f);
  const glm::vec3 u = direction / length;
  const glm::vec2 across(glm::dot(u, e1), glm::dot(u, e2));
  const float sine = glm::length(across);
  if (sine < 1e-9f) return glm::vec2(0.0f);  // on t (or opposite it: no direction to prefer)
  const float angle = std::atan2(sine, glm::dot(u, t));
  return across * (angle / sine);
}

std::vector<glm::vec2> example_directions(const PreparedCluster& cluster, const glm::vec3& apex,
                                          const glm::vec3& target, const DirectionPlane& plane) {
  const float reach = glm::length(target - apex);
  std::vector<glm::vec2> points;
  for (const Ray& ray : cluster.stroke_ray) points.push_back(plane.point(ray.origin + reach * ray.direction - apex));
  return points;
}

std::vector<float> kernel_weights(std::span<const glm::vec2> points, const DirectionKernel& kernel,
                                  float* out_bandwidth) {
  const size_t n = points.size();
  std::vector<float> distance(n);
  for (size_t i = 0; i < n; ++i) distance[i] = glm::length(points[i]);
  std::vector<float> sorted = distance;
  std::sort(sorted.begin(), sorted.end());
  // Adaptive bandwidth (the k-th nearest neighbour's distance, as in k-NN density estimates):
  // wide in a dense cluster of repetitions, narrow among examples spread over the workspace.
  const size_t k = std::clamp<size_t>(size_t(std::max(kernel.neighbours, 1)), 1, n) - 1;
  const float h = std::max(kernel.scale * sorted[k], radians(kernel.min_bandwidth_deg));
  std::vector<float> w(n, 0.0f);
  float sum = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    if (distance[i] > kernel.support * h) continue;
    const float x = distance[i] / h;
    w[i] = std::exp(-0.5f * x * x);
    sum += w[i];
  }
  if (sum <= 0.0f) {  // nothing within the support (cannot happen with k >= 1; kept for safety)
    w[size_t(std::min_element(distance.begin(), distance.end()) - distance.begin())] = sum = 1.0f;
  }
  for (float& x : w) x /= sum;
  if (out_bandwidth) *out_bandwidth = h;
  return w;
}

void pointing_weights(std::span<const glm::vec2> points, const glm::vec2& bias, std::span<const float> w0,
                      std::span<const char> support, float mu, std::span<float> weights) {
  // Closed form on the set S of free weights (the others 0), by the Lagrange conditions of
  // min 1/2 |sum_S w_i x_i + b|^2 + mu/2 sum_S (w_i - w0_i)^2 with sum_S w_i = 1: the residual
  // g = sum_S w_i x_i + b solves the 2x2 system (mu I + M - s s^T / m) g = mu (b + sum_S w0_i x_i
  // - (W0 - 1) / m s), with M = sum_S x_i x_i^T, s = sum_S x_i, W0 = sum_S w0_i, m = |S|; then
  // w_i = w0_i - (x_i . g + nu) / mu. Weights that come out negative leave S and S is solved again
  // (an active set: at most n passes of O(n), so a solve stays well under its millisecond).
  const size_t n = points.size();
  if (!(mu > 0.0f)) return;
  std::vector<char> free(support.begin(), support.end());
  for (size_t pass = 0; pass < n; ++pass) {
    double m = 0.0, w0_sum = 0.0;
    glm::dvec2 s(0.0), blended(bias);
    glm::dmat2 moment(0.0);
    for (size_t i = 0; i < n; ++i) {
      if (!free[i]) continue;
      const glm::dvec2 x(points[i]);
      m += 1.0;
      w0_sum += w0[i];
      s += x;
      blended += double(w0[i]) * x;
      moment += glm::outerProduct(x, x);
    }
    if (m == 0.0) return;
    const glm::dmat2 system = double(mu) * glm::dmat2(1.0) + moment - glm::outerProduct(s, s) / m;
    const glm::dvec2 g = glm::inverse(system) * (double(mu) * (blended - (w0_sum - 1.0) / m * s));
    const double nu = (double(mu) * (w0_sum - 1.0) - glm::dot(s, g)) / m;
    bool negative = false;
    for (size_t i = 0; i < n; ++i) {
      const double w = free[i] ? w0[i] - (glm::dot(glm::dvec2(points[i]), g) + nu) / mu : 0.0;
      weights[i] = float(std::max(w, 0.0));
      if (w < 0.0) free[i] = 0, negative = true;
    }
    if (!negative) return;
  }
}

}  // namespace dx::blend

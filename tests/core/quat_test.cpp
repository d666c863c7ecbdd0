#include <gtest/gtest.h>

#include <random>

#include "deixis/core/quat.hpp"

namespace dx {
namespace {

glm::quat axis_angle_deg(glm::vec3 axis, float degrees_) {
  return glm::angleAxis(radians(degrees_), glm::normalize(axis));
}

glm::quat random_rotation(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  return glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
}

TEST(RotationDistance, IsTheFullRotationAngle) {
  const glm::quat a = axis_angle_deg({0, 1, 0}, 10.0f);
  const glm::quat b = axis_angle_deg({0, 1, 0}, 70.0f);
  EXPECT_NEAR(rotation_distance_deg(a, b), 60.0f, 1e-3f);
  // The paper's arccos(q1 . q2) gives half of it.
  EXPECT_NEAR(degrees(std::acos(glm::dot(a, b))), 30.0f, 1e-3f);
}

TEST(RotationDistance, IsSignInvariant) {
  const glm::quat q = axis_angle_deg({1, 2, 3}, 42.0f);
  EXPECT_NEAR(rotation_distance_deg(q, -q), 0.0f, 1e-3f);
  // arccos(q . -q) would say 180 degrees for the same rotation.
  EXPECT_NEAR(degrees(std::acos(std::clamp(glm::dot(q, -q), -1.0f, 1.0f))), 180.0f, 0.1f);
}

TEST(RotationDistance, SmallAnglesAreAccurate) {
  const glm::quat a = axis_angle_deg({0, 0, 1}, 0.0f);
  const glm::quat b = axis_angle_deg({0, 0, 1}, 0.001f);
  EXPECT_NEAR(rotation_distance_deg(a, b), 0.001f, 2e-5f);
}

TEST(RotationDistance, MatchesAxisAngleForRandomPairs) {
  std::mt19937 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const glm::quat a = random_rotation(rng);
    const glm::quat b = random_rotation(rng);
    const glm::quat delta = glm::inverse(a) * b;
    const float expected = degrees(glm::angle(canonical(delta)));
    EXPECT_NEAR(rotation_distance_deg(a, b), expected, 0.05f);
  }
}

TEST(BlendRotations, SingleWeightReturnsThatRotation) {
  const glm::quat q[] = {axis_angle_deg({1, 0, 0}, 30.0f), axis_angle_deg({0, 1, 0}, 80.0f)};
  const float w[] = {0.0f, 1.0f};
  EXPECT_LT(rotation_distance_deg(blend_rotations(q, w), q[1]), 1e-3f);
}

TEST(BlendRotations, EqualWeightsOnOneAxisGiveTheMidpoint) {
  const glm::quat q[] = {axis_angle_deg({0, 1, 0}, 20.0f), axis_angle_deg({0, 1, 0}, 60.0f)};
  const float w[] = {1.0f, 1.0f};
  EXPECT_LT(rotation_distance_deg(blend_rotations(q, w), axis_angle_deg({0, 1, 0}, 40.0f)), 1e-3f);
}

TEST(BlendRotations, IsHemisphereConsistent) {
  // The same rotations with flipped signs must blend to the same result.
  const glm::quat q[] = {axis_angle_deg({0, 1, 0}, 20.0f), axis_angle_deg({0, 1, 0}, 60.0f)};
  const glm::quat flipped[] = {q[0], -q[1]};
  const float w[] = {0.3f, 0.7f};
  EXPECT_LT(rotation_distance_deg(blend_rotations(q, w), blend_rotations(flipped, w)), 1e-3f);
}

TEST(BlendRotations, AllZeroWeightsGiveIdentity) {
  const glm::quat q[] = {axis_angle_deg({0, 1, 0}, 20.0f)};
  const float w[] = {0.0f};
  EXPECT_LT(rotation_distance_deg(blend_rotations(q, w), glm::quat(1, 0, 0, 0)), 1e-4f);
}

// Geodesic (Karcher) weighted mean by fixed-point iteration in double precision.
glm::dquat karcher_mean(std::span<const glm::quat> q, std::span<const float> w) {
  glm::dquat mean = glm::dquat(q[0]);
  for (int iteration = 0; iteration < 100; ++iteration) {
    glm::dvec3 tangent(0.0);
    double total = 0.0;
    for (size_t i = 0; i < q.size(); ++i) {
      glm::dquat d = glm::inverse(mean) * glm::dquat(q[i]);
      if (d.w < 0) d = -d;
      const double angle = glm::angle(d);
      const glm::dvec3 axis = angle > 1e-12 ? glm::axis(d) : glm::dvec3(1, 0, 0);
      tangent += double(w[i]) * angle * axis;
      total += w[i];
    }
    tangent /= total;
    const double step = glm::length(tangent);
    if (step < 1e-12) break;
    mean = glm::normalize(mean * glm::angleAxis(step, tangent / step));
  }
  return mean;
}

// Measures the documented accuracy: nlerp against the geodesic mean, by spread of the inputs.
float worst_blend_error_deg(float spread_deg, int trials) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  float worst = 0.0f;
  for (int t = 0; t < trials; ++t) {
    const glm::quat center = random_rotation(rng);
    std::vector<glm::quat> q;
    std::vector<float> w;
    for (int i = 0; i < 5; ++i) {
      const glm::vec3 axis(unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f);
      q.push_back(center * axis_angle_deg(axis, spread_deg * 0.5f * unit(rng)));
      w.push_back(0.05f + unit(rng));
    }
    const glm::quat blended = blend_rotations(q, w);
    const glm::quat reference = glm::quat(karcher_mean(q, w));
    worst = std::max(worst, rotation_distance_deg(blended, reference));
  }
  return worst;
}

TEST(BlendRotations, AccuracyAgainstGeodesicMeanAsDocumented) {
  EXPECT_LT(worst_blend_error_deg(30.0f, 200), 0.1f);
  EXPECT_LT(worst_blend_error_deg(60.0f, 200), 1.0f);
}

TEST(SwingTwist, RecomposesAndSeparatesAxes) {
  std::mt19937 rng(3);
  const glm::vec3 axis = glm::normalize(glm::vec3(0.2f, 1.0f, -0.3f));
  for (int i = 0; i < 200; ++i) {
    const glm::quat q = random_rotation(rng);
    const SwingTwist st = swing_twist(q, axis);
    EXPECT_LT(rotation_distance_deg(st.swing * st.twist, q), 1e-2f);
    // The twist's rotation axis is `axis`; the swing keeps `axis` perpendicular to its own axis.
    const glm::vec3 twist_vector(st.twist.x, st.twist.y, st.twist.z);
    EXPECT_NEAR(glm::length(glm::cross(twist_vector, axis)), 0.0f, 1e-4f);
    const glm::vec3 swing_vector(st.swing.x, st.swing.y, st.swing.z);
    EXPECT_NEAR(glm::dot(swing_vector, axis), 0.0f, 1e-4f);
  }
}

TEST(RotationBetween, MapsFromOntoTo) {
  const glm::vec3 cases[][2] = {{{1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}, {0, 0, -1}}, {{1, 0, 0}, {1, 0, 0}}};
  for (const auto& c : cases) {
    const glm::vec3 mapped = rotation_between(c[0], c[1]) * c[0];
    EXPECT_NEAR(glm::length(mapped - c[1]), 0.0f, 1e-5f);
  }
}

}  // namespace
}  // namespace dx

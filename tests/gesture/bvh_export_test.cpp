// BVH export: Euler extraction, and export -> dx::load_bvh gives the same FK.
#include <gtest/gtest.h>

#include "deixis/anim/fk.hpp"
#include "deixis/asset/bvh_import.hpp"
#include "deixis/core/quat.hpp"
#include "deixis/gesture/bvh_export.hpp"
#include "gesture/gesture_test_util.hpp"

namespace dx {
namespace {

TEST(BvhExport, EulerZxyRebuildsTheRotation) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 1000; ++i) {
    const glm::quat q = glm::normalize(glm::quat(u(rng), u(rng), u(rng), u(rng)));
    const glm::vec3 e = euler_zxy_deg(q);
    const glm::quat rebuilt = glm::angleAxis(radians(e.x), glm::vec3(0, 0, 1)) *
                              glm::angleAxis(radians(e.y), glm::vec3(1, 0, 0)) *
                              glm::angleAxis(radians(e.z), glm::vec3(0, 1, 0));
    EXPECT_LT(rotation_distance_deg(q, rebuilt), 0.01f) << i;
  }
  // Gimbal lock (x = 90 degrees) still rebuilds.
  const glm::quat locked = glm::angleAxis(radians(30.0f), glm::vec3(0, 0, 1)) * glm::angleAxis(radians(90.0f), glm::vec3(1, 0, 0));
  const glm::vec3 e = euler_zxy_deg(locked);
  const glm::quat rebuilt = glm::angleAxis(radians(e.x), glm::vec3(0, 0, 1)) * glm::angleAxis(radians(e.y), glm::vec3(1, 0, 0)) *
                            glm::angleAxis(radians(e.z), glm::vec3(0, 1, 0));
  EXPECT_LT(rotation_distance_deg(locked, rebuilt), 0.05f);
}

TEST(BvhExport, RoundTripThroughTheImporter) {
  const Skeleton skeleton = test::make_arm_skeleton();
  const Motion motion = test::make_gesture_motion(skeleton, test::GestureSpec{});
  const auto path = (test::temp_dir("bvh_export") / "wave.bvh").string();
  ASSERT_TRUE(save_bvh(path, skeleton, motion));
  auto loaded = load_bvh(path);
  ASSERT_TRUE(loaded) << loaded.error().message;
  ASSERT_EQ(loaded->skeleton.size(), skeleton.size());
  ASSERT_EQ(loaded->motion.frame_count(), motion.frame_count());
  EXPECT_NEAR(loaded->motion.frame_rate, motion.frame_rate, 1e-3f);
  for (size_t f = 0; f < motion.frame_count(); f += 7) {
    const auto a = model_matrices(skeleton, motion.frame(f));
    const auto b = model_matrices(loaded->skeleton, loaded->motion.frame(f));
    for (size_t j = 0; j < skeleton.size(); ++j) {
      const int k = *loaded->skeleton.find(skeleton.joint_names[j]);
      EXPECT_LT(glm::length(position_of(a[j]) - position_of(b[k])), 1e-5f) << skeleton.joint_names[j] << " frame " << f;
    }
  }
}

TEST(BvhExport, BadOutputPathIsReported) {
  const Skeleton skeleton = test::make_arm_skeleton();
  const Motion motion = test::make_gesture_motion(skeleton, test::GestureSpec{});
  const Status status = save_bvh("/nonexistent-folder/x.bvh", skeleton, motion);
  ASSERT_FALSE(status);
  EXPECT_NE(status.message().find("/nonexistent-folder/x.bvh"), std::string::npos);
}

}  // namespace
}  // namespace dx

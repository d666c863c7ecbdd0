#pragma once
// Synthetic skeletons and pointing-like motions with a known stroke, for the gesture tests.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/math.hpp"

namespace dx::test {

// A small humanoid in metres, T-pose, facing +Z, right arm along -X, with a right index finger.
inline Skeleton make_arm_skeleton(bool fingers = true) {
  Skeleton s;
  auto add = [&](const char* name, int parent, glm::vec3 offset) {
    s.joint_names.push_back(name);
    s.parents.push_back(parent);
    Transform t;
    t.translation = offset;
    s.rest_local.push_back(t);
    return int(s.joint_names.size()) - 1;
  };
  const int hips = add("Hips", -1, {0.0f, 1.0f, 0.0f});
  const int spine = add("Spine", hips, {0.0f, 0.1f, 0.0f});
  const int chest = add("Chest", spine, {0.0f, 0.2f, 0.0f});
  const int neck = add("Neck", chest, {0.0f, 0.2f, 0.0f});
  add("Head", neck, {0.0f, 0.1f, 0.0f});
  const int rs = add("RightShoulder", chest, {-0.05f, 0.15f, 0.0f});
  const int ru = add("RightUpperArm", rs, {-0.12f, 0.0f, 0.0f});
  const int rl = add("RightLowerArm", ru, {-0.28f, 0.0f, 0.0f});
  const int rh = add("RightHand", rl, {-0.25f, 0.0f, 0.0f});
  if (fingers) {
    const int i1 = add("RightIndexProximal", rh, {-0.09f, 0.0f, 0.02f});
    const int i2 = add("RightIndexIntermediate", i1, {-0.04f, 0.0f, 0.0f});
    add("RightIndexDistal", i2, {-0.025f, 0.0f, 0.0f});
  }
  const int ls = add("LeftShoulder", chest, {0.05f, 0.15f, 0.0f});
  const int lu = add("LeftUpperArm", ls, {0.12f, 0.0f, 0.0f});
  const int ll = add("LeftLowerArm", lu, {0.28f, 0.0f, 0.0f});
  add("LeftHand", ll, {0.25f, 0.0f, 0.0f});
  return s;
}

// Minimum-jerk position profile on [0, 1].
inline double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

// Timing of a synthetic gesture, in seconds.
struct GestureSpec {
  std::string name = "synthetic";
  float frame_rate = 30.0f;
  int frames = 90;
  double rise_start = 0.4;
  double stroke = 1.3;     // the hand arrives (known stroke)
  double hold = 0.0;       // then stays this long
  double return_end = 2.5; // and is back at rest
  float raise_deg = 100.0f;  // upper arm lift from hanging down
  float forward_deg = 40.0f; // swing forward (about Y) at the stroke
};

// Phase of the arm in [0, 1]: 0 at rest, 1 at the stroke and through the hold.
inline double phase_at(const GestureSpec& g, double t) {
  if (t <= g.stroke) return min_jerk((t - g.rise_start) / (g.stroke - g.rise_start));
  const double back = g.stroke + g.hold;
  if (t <= back) return 1.0;
  return 1.0 - min_jerk((t - back) / (g.return_end - back));
}

// The right upper arm hangs down at rest (rotated +90 degrees about Z from the T-pose) and
// lifts and swings forward with the phase; the elbow bends a little.
inline Motion make_gesture_motion(const Skeleton& skeleton, const GestureSpec& g) {
  Motion m;
  m.name = g.name;
  m.frame_rate = g.frame_rate;
  m.resize(size_t(g.frames), skeleton.size());
  const int upper = *skeleton.find("RightUpperArm");
  const int lower = *skeleton.find("RightLowerArm");
  const int left_upper = *skeleton.find("LeftUpperArm");
  for (int f = 0; f < g.frames; ++f) {
    const double p = phase_at(g, f / double(g.frame_rate));
    m.root_translations[f] = {0.0f, 1.0f, 0.0f};
    auto r = m.frame_rotations(f);
    const float down = radians(90.0f - float(p) * g.raise_deg);
    const glm::quat swing = glm::angleAxis(radians(float(p) * g.forward_deg), glm::vec3(0, 1, 0));
    r[upper] = swing * glm::angleAxis(down, glm::vec3(0, 0, 1));
    r[lower] = glm::angleAxis(radians(20.0f * float(1.0 - p)), glm::vec3(0, 1, 0));
    r[left_upper] = glm::angleAxis(radians(-90.0f), glm::vec3(0, 0, 1));
  }
  return m;
}

// A fresh temporary folder for one test.
inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::path(DEIXIS_TEST_BINARY_DIR) / "gesture_tmp" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace dx::test

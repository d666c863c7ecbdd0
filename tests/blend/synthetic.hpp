#pragma once
// Synthetic pointing clusters for the inverse blending tests and benchmark: a small humanoid
// (metres, Y up, faces +Z, left is +X) with a right arm and an index finger, and pointing
// motions towards a grid of directions: rest, a minimum-jerk rise to the stroke, a hold and
// the return, with the chest and head turning towards the target. Built from plain rotations
// (no solver of the code under test is used to make the data).
#include <cmath>
#include <random>
#include <vector>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/motion.hpp"
#include "deixis/core/quat.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend::test {

struct SyntheticCluster {
  Skeleton skeleton;
  ArmJoints arm;
  std::vector<Motion> motions;
  size_t stroke_frame = 45;
  std::vector<const Motion*> pointers() const {
    std::vector<const Motion*> p;
    for (const Motion& m : motions) p.push_back(&m);
    return p;
  }
};

enum Joint { kHips, kSpine, kChest, kNeck, kHead, kClavicle, kUpperArm, kForearm, kHand, kIndex1, kIndex2, kIndexTip,
             kJointCount };

inline Skeleton make_skeleton(bool fingers = true, float scale = 1.0f) {
  Skeleton s;
  auto add = [&](const char* name, int parent, glm::vec3 t) {
    s.joint_names.push_back(name);
    s.parents.push_back(parent);
    Transform tr;
    tr.translation = t * scale;
    s.rest_local.push_back(tr);
  };
  add("hips", -1, {0, 1.0f, 0});
  add("spine", kHips, {0, 0.15f, 0});
  add("chest", kSpine, {0, 0.2f, 0});
  add("neck", kChest, {0, 0.2f, 0});
  add("head", kNeck, {0, 0.1f, 0});
  add("clavicle_r", kChest, {-0.05f, 0.15f, 0});
  add("upper_arm_r", kClavicle, {-0.12f, 0, 0});
  add("forearm_r", kUpperArm, {-0.28f, 0, 0});
  add("hand_r", kForearm, {-0.25f, 0, 0});
  if (fingers) {
    add("index1_r", kHand, {-0.09f, 0, 0.01f});
    add("index2_r", kIndex1, {-0.04f, 0, 0});
    add("index_tip_r", kIndex2, {-0.025f, 0, 0});
  }
  return s;
}

inline ArmJoints make_arm(bool fingers = true) {
  ArmJoints arm;
  arm.clavicle = kClavicle;
  arm.upper_arm = kUpperArm;
  arm.forearm = kForearm;
  arm.hand = kHand;
  arm.head = kHead;
  if (fingers) {
    arm.pointer_base = kIndex1;
    arm.pointer_tip = kIndexTip;
  }
  return arm;
}

// Style of one example.
struct Style {
  float elbow_bend = 0.3f;   // radians
  float twist = 0.0f;        // about the pointing direction
  float wrist_bend = 0.1f;
  float speed = 1.0f;        // scales the rise: < 1 slower
};

inline float min_jerk(float t) {
  t = std::fmin(std::fmax(t, 0.0f), 1.0f);
  return t * t * t * (10.0f - 15.0f * t + 6.0f * t * t);
}

// The stroke posture pointing roughly along `dir` (unit, from the shoulder).
inline std::vector<glm::quat> stroke_posture(const Skeleton& skeleton, glm::vec3 dir, const Style& style) {
  const glm::quat id(1, 0, 0, 0);
  std::vector<glm::quat> local(skeleton.size(), id);
  const float azimuth = std::atan2(dir.x, dir.z);
  const float elevation = std::asin(dir.y);
  local[kChest] = glm::angleAxis(0.15f * azimuth, glm::vec3(0, 1, 0));
  local[kHead] = glm::angleAxis(0.4f * azimuth, glm::vec3(0, 1, 0)) * glm::angleAxis(-0.3f * elevation, glm::vec3(1, 0, 0));
  local[kForearm] = glm::angleAxis(style.elbow_bend, glm::vec3(0, 1, 0));
  local[kHand] = glm::angleAxis(style.wrist_bend, glm::vec3(0, 0, 1));
  // Aim the shoulder-to-fingertip line along dir, then twist about it.
  std::vector<glm::mat4> model(skeleton.size());
  LocalToModelJob fk{&skeleton, local, skeleton.rest_local[0].translation, nullptr, model};
  fk.Run();
  const int tip = skeleton.size() > kIndexTip ? kIndexTip : kHand;
  const glm::vec3 shoulder = position_of(model[kUpperArm]);
  const glm::quat parent = rotation_of(model[kClavicle]);
  const glm::vec3 reach = glm::normalize(position_of(model[tip]) - shoulder);
  const glm::quat aim = glm::angleAxis(style.twist, dir) * rotation_between(reach, dir);
  local[kUpperArm] = glm::normalize(glm::inverse(parent) * aim * parent * local[kUpperArm]);
  return local;
}

inline std::vector<glm::quat> rest_posture(const Skeleton& skeleton) {
  std::vector<glm::quat> local(skeleton.size(), glm::quat(1, 0, 0, 0));
  local[kUpperArm] = glm::angleAxis(radians(80.0f), glm::vec3(0, 0, 1));  // arm hanging down
  local[kForearm] = glm::angleAxis(0.2f, glm::vec3(0, 1, 0));
  return local;
}

// 90 frames at 30 fps: rest, rise (min-jerk), stroke at stroke_frame, hold, return.
inline Motion make_motion(const Skeleton& skeleton, glm::vec3 dir, const Style& style, size_t frames = 90,
                          size_t stroke = 45) {
  Motion m;
  m.name = "example";
  m.frame_rate = 30.0f;
  m.resize(frames, skeleton.size());
  const auto rest = rest_posture(skeleton);
  const auto peak = stroke_posture(skeleton, dir, style);
  const float rise_start = float(stroke) * (1.0f - 0.8f * style.speed);
  const size_t hold_end = std::min(frames - 1, stroke + 8);
  for (size_t f = 0; f < frames; ++f) {
    float s;
    if (f <= stroke) s = min_jerk((float(f) - rise_start) / (float(stroke) - rise_start));
    else if (f <= hold_end) s = 1.0f;
    else s = 1.0f - min_jerk(float(f - hold_end) / float(frames - 1 - hold_end));
    m.root_translations[f] = skeleton.rest_local[0].translation + glm::vec3(0, 0, 0.02f * s);
    auto r = m.frame_rotations(f);
    for (size_t j = 0; j < skeleton.size(); ++j) {
      glm::quat b = peak[j];
      if (glm::dot(rest[j], b) < 0.0f) b = -b;
      r[j] = glm::normalize(glm::slerp(rest[j], b, s));
    }
  }
  return m;
}

inline glm::vec3 direction(float azimuth_deg, float elevation_deg) {
  const float a = radians(azimuth_deg), e = radians(elevation_deg);
  return {std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e)};
}

// `count` examples on a grid of directions on the right-hand side and in front (azimuth
// -75..+15 deg, elevation -30..+40 deg), each with its own style.
inline SyntheticCluster make_cluster(size_t count = 20, unsigned seed = 7, bool fingers = true, float scale = 1.0f) {
  SyntheticCluster c;
  c.skeleton = make_skeleton(fingers, scale);
  c.arm = make_arm(fingers);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-1.0f, 1.0f);
  const float azimuths[] = {-75, -45, -15, 15, -60, -30, 0};
  const float elevations[] = {-30, 5, 40};
  for (size_t i = 0; i < count; ++i) {
    const float az = azimuths[i % 7] + 5.0f * jitter(rng);
    const float el = elevations[(i / 7 + i) % 3] + 5.0f * jitter(rng);
    Style style;
    style.elbow_bend = 0.25f + 0.15f * jitter(rng);
    style.twist = 0.2f * jitter(rng);
    style.wrist_bend = 0.1f * jitter(rng);
    style.speed = 0.9f + 0.1f * jitter(rng);
    c.motions.push_back(make_motion(c.skeleton, direction(az, el), style));
    c.motions.back().name = "example" + std::to_string(i);
  }
  return c;
}

}  // namespace dx::blend::test

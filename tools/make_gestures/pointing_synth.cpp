#include "pointing_synth.hpp"

#include <algorithm>
#include <cmath>

#include "deixis/anim/fk.hpp"
#include "deixis/core/quat.hpp"

namespace dx::gestures {

namespace {

constexpr int kRight = 0, kLeft = 1;

double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

// 0 at rest, minimum-jerk rise on [start, start + rise], 1 until `back_start`, then a
// minimum-jerk return over `back`.
double phase(double t, double start, double rise, double back_start, double back) {
  if (t < back_start) return min_jerk((t - start) / rise);
  return 1.0 - min_jerk((t - back_start) / back);
}

glm::quat axis_deg(float degrees_value, glm::vec3 axis) { return glm::angleAxis(radians(degrees_value), axis); }

// Sets joint `j`'s local rotation so that its model rotation becomes `model_rotation`.
void set_model_rotation(const Skeleton& s, Pose& pose, int j, const glm::quat& model_rotation) {
  const int parent = s.parents[j];
  glm::quat parent_rotation(1, 0, 0, 0);
  if (parent >= 0) parent_rotation = rotation_of(model_matrices(s, pose)[parent]);
  pose.local_rotations[j] = glm::normalize(glm::inverse(parent_rotation) * model_rotation);
}

// The side sign: right-arm bones run along -X, left along +X in the T-pose.
float side_sign(int side) { return side == kRight ? 1.0f : -1.0f; }

Pose rest_pose(const Skeleton& s, const TrainerJoints& j, const PointingSpec& spec) {
  Pose pose = Pose::rest(s);
  for (int side : {kRight, kLeft}) {
    const float k = side_sign(side);
    pose.local_rotations[j.upper_arm[side]] = axis_deg(k * spec.arm_hang_deg, {0, 0, 1});
    pose.local_rotations[j.lower_arm[side]] = axis_deg(k * 12.0f, {0, 1, 0});  // elbow bends forward
    // Relaxed hand: every finger a little curled towards the palm (-Y in the T-pose).
    for (int f : j.index[side]) pose.local_rotations[f] = axis_deg(k * 12.0f, {0, 0, 1});
    for (int f : j.curled_fingers[side]) pose.local_rotations[f] = axis_deg(k * 18.0f, {0, 0, 1});
    for (int f : j.thumb[side]) pose.local_rotations[f] = axis_deg(k * 8.0f, {0, 0, 1});
  }
  return pose;
}

// Torso: a fraction of the turn towards the target and a slight lean, spread over the spine.
void pose_torso(const Skeleton& s, const TrainerJoints& j, const PointingSpec& spec, Pose& pose) {
  const glm::vec3 chest = position_of(model_matrices(s, pose)[j.upper_chest]);
  const glm::vec3 to = spec.target - chest;
  const float azimuth = degrees(std::atan2(to.x, to.z));  // + towards the character's left
  const float elevation = degrees(std::atan2(to.y, glm::length(glm::vec2(to.x, to.z))));
  const float yaw = spec.torso * std::clamp(0.25f * azimuth, -18.0f, 18.0f);
  const float lean = spec.torso * std::clamp(-0.15f * elevation, -4.0f, 8.0f);  // forward for low targets
  const float share[3] = {0.3f, 0.3f, 0.4f};
  const int spine[3] = {j.spine, j.chest, j.upper_chest};
  for (int i = 0; i < 3; ++i)
    if (spine[i] >= 0) pose.local_rotations[spine[i]] = axis_deg(share[i] * yaw, {0, 1, 0}) * axis_deg(share[i] * lean, {1, 0, 0});
}

// Right clavicle: rises for high targets, comes forward for targets across the body.
void pose_clavicle(const Skeleton& s, const TrainerJoints& j, const PointingSpec& spec, Pose& pose) {
  const glm::vec3 shoulder = position_of(model_matrices(s, pose)[j.upper_arm[kRight]]);
  const glm::vec3 to = spec.target - shoulder;
  const float elevation = degrees(std::atan2(to.y, glm::length(glm::vec2(to.x, to.z))));
  const float azimuth = degrees(std::atan2(to.x, to.z));
  const float raise = spec.clavicle * 15.0f * std::clamp(elevation / 70.0f, 0.0f, 1.0f);
  const float forward = spec.clavicle * (3.0f + 10.0f * std::clamp(azimuth / 60.0f, 0.0f, 1.0f));
  pose.local_rotations[j.shoulder[kRight]] = axis_deg(forward, {0, 1, 0}) * axis_deg(-raise, {0, 0, 1});
}

// Right arm: the forearm line (elbow -> wrist -> straight index finger) passes through the
// target, with the elbow bent by spec.elbow_flexion_deg and hanging down and out (swivel).
void pose_arm(const Skeleton& s, const TrainerJoints& j, const PointingSpec& spec, Pose& pose) {
  const auto model = model_matrices(s, pose);
  const glm::vec3 S = position_of(model[j.upper_arm[kRight]]);
  const float a = glm::length(s.rest_local[j.lower_arm[kRight]].translation);
  const float phi = radians(spec.elbow_flexion_deg);
  const glm::vec3 to = spec.target - S;
  const float D = glm::length(to);
  const glm::vec3 axis = to / D;
  // Triangle shoulder S, elbow E, target T: |SE| = a, interior angle at E = 180 - phi.
  const float b = -a * std::cos(phi) + std::sqrt(std::max(0.0f, D * D - a * a * std::sin(phi) * std::sin(phi)));
  const float at_shoulder = std::asin(std::clamp(b * std::sin(phi) / D, -1.0f, 1.0f));
  glm::vec3 hang = glm::angleAxis(radians(spec.swivel_deg), axis) * glm::vec3(-0.35f, -1.0f, -0.1f);
  glm::vec3 n = hang - glm::dot(hang, axis) * axis;
  if (glm::length(n) < 1e-4f) n = glm::vec3(-1, 0, 0) - axis.x * axis;
  n = glm::normalize(n);
  const glm::vec3 E = S + a * (std::cos(at_shoulder) * axis + std::sin(at_shoulder) * n);
  const glm::vec3 d1 = (E - S) / a;
  const glm::vec3 u = glm::normalize(spec.target - E);
  glm::vec3 hinge = glm::cross(d1, u);
  if (glm::length(hinge) < 1e-6f) hinge = glm::cross(d1, n);
  hinge = glm::normalize(hinge);
  // Upper arm frame: local -X along the bone, local +Y the elbow hinge.
  const glm::vec3 ex = -d1, ey = hinge, ez = glm::cross(ex, ey);
  set_model_rotation(s, pose, j.upper_arm[kRight], glm::normalize(glm::quat_cast(glm::mat3(ex, ey, ez))));
  const float bend = std::acos(std::clamp(glm::dot(d1, u), -1.0f, 1.0f));
  pose.local_rotations[j.lower_arm[kRight]] = glm::angleAxis(bend, glm::vec3(0, 1, 0));
  pose.local_rotations[j.hand[kRight]] = glm::quat(1, 0, 0, 0);
}

// Pointing hand shape: index straight, the other fingers curled, the thumb tucked.
void pose_hand(const TrainerJoints& j, Pose& pose) {
  for (int f : j.index[kRight]) pose.local_rotations[f] = glm::quat(1, 0, 0, 0);
  const float curl[3] = {75.0f, 95.0f, 60.0f};
  for (size_t i = 0; i < j.curled_fingers[kRight].size(); ++i)
    pose.local_rotations[j.curled_fingers[kRight][i]] = axis_deg(curl[i % 3], {0, 0, 1});
  const float thumb[3] = {20.0f, 35.0f, 30.0f};
  for (size_t i = 0; i < j.thumb[kRight].size(); ++i)
    pose.local_rotations[j.thumb[kRight][i]] = axis_deg(thumb[i % 3], {0, 0, 1}) * axis_deg(-10.0f, {0, 1, 0});
}

// Turns the wrist until the finger ray passes through the target (the finger sits off the
// forearm line, so the arm solve alone misses by a few centimetres). Returns the miss.
float aim_finger(const Skeleton& s, const TrainerJoints& j, const PointerRig& rig, const glm::vec3& target, Pose& pose) {
  float miss = 0.0f;
  for (int iteration = 0; iteration < 20; ++iteration) {
    const auto model = model_matrices(s, pose);
    const PointingFrame f = rig.evaluate(model);
    const glm::vec3 want = glm::normalize(target - f.fingertip);
    miss = glm::length(glm::cross(target - f.fingertip, f.direction));
    if (miss < 1e-5f) break;
    const glm::quat hand = rotation_between(f.direction, want) * rotation_of(model[j.hand[kRight]]);
    pose.local_rotations[j.hand[kRight]] =
        glm::normalize(glm::inverse(rotation_of(model[j.lower_arm[kRight]])) * hand);
  }
  return miss;
}

// The head looks at the target; the neck takes part of the turn.
void pose_head(const Skeleton& s, const TrainerJoints& j, const glm::vec3& target, Pose& pose) {
  const auto model = model_matrices(s, pose);
  const glm::vec3 to = target - position_of(model[j.head]);
  const float yaw = std::atan2(to.x, to.z);
  const float pitch = std::atan2(to.y, glm::length(glm::vec2(to.x, to.z)));
  const glm::quat look = glm::angleAxis(yaw, glm::vec3(0, 1, 0)) * glm::angleAxis(-pitch, glm::vec3(1, 0, 0));
  const glm::quat base = rotation_of(model[s.parents[j.neck]]);
  set_model_rotation(s, pose, j.neck, glm::slerp(base, look, 0.35f));
  set_model_rotation(s, pose, j.head, glm::slerp(base, look, 0.9f));
}

enum Group { kStill, kTorso, kHead, kArm, kFingers };

}  // namespace

Result<TrainerJoints> TrainerJoints::find(const Skeleton& s) {
  TrainerJoints j;
  auto need = [&](const char* name, int& slot) -> Status {
    auto found = s.find(name);
    if (!found) return make_error("character: no joint '{}'", name);
    slot = *found;
    return {};
  };
  for (auto [name, slot] : {std::pair{"Hips", &j.hips}, {"Spine", &j.spine}, {"Chest", &j.chest},
                            {"UpperChest", &j.upper_chest}, {"Neck", &j.neck}, {"Head", &j.head}})
    if (auto st = need(name, *slot); !st) return st.error();
  const char* sides[2] = {"Right", "Left"};
  for (int side : {kRight, kLeft}) {
    const std::string p = sides[side];
    for (auto [part, slot] : {std::pair{"Shoulder", &j.shoulder[side]}, {"UpperArm", &j.upper_arm[side]},
                              {"LowerArm", &j.lower_arm[side]}, {"Hand", &j.hand[side]}})
      if (auto st = need((p + part).c_str(), *slot); !st) return st.error();
    for (const char* phalanx : {"Proximal", "Intermediate", "Distal"}) {
      if (auto f = s.find(p + "Index" + phalanx)) j.index[side].push_back(*f);
      for (const char* finger : {"Middle", "Ring", "Little"})
        if (auto f = s.find(p + finger + phalanx)) j.curled_fingers[side].push_back(*f);
    }
    for (const char* phalanx : {"Metacarpal", "Proximal", "Distal"})
      if (auto f = s.find(p + "Thumb" + phalanx)) j.thumb[side].push_back(*f);
  }
  // curled_fingers was filled phalanx-major; order it finger-major (proximal, intermediate, distal).
  for (int side : {kRight, kLeft}) {
    auto& c = j.curled_fingers[side];
    if (c.size() == 9) c = {c[0], c[3], c[6], c[1], c[4], c[7], c[2], c[5], c[8]};
  }
  return j;
}

bool SynthesizePointingJob::Validate() const {
  return skeleton && joints && rig && out_motion && spec.frame_rate > 0.0f && spec.rise > 0.1 && spec.back > 0.1 &&
         spec.lead >= spec.head_lead && spec.hold >= 0.0;
}

bool SynthesizePointingJob::Run() const {
  if (!Validate()) return false;
  const Skeleton& s = *skeleton;
  const TrainerJoints& j = *joints;
  const Pose rest = rest_pose(s, j, spec);
  Pose stroke = rest;
  pose_torso(s, j, spec, stroke);
  pose_clavicle(s, j, spec, stroke);
  pose_arm(s, j, spec, stroke);
  pose_hand(j, stroke);
  const float miss = aim_finger(s, j, *rig, spec.target, stroke);
  if (out_ray_miss_m) *out_ray_miss_m = miss;
  pose_head(s, j, spec.target, stroke);

  std::vector<Group> group(s.size(), kStill);
  for (int t : {j.spine, j.chest, j.upper_chest}) group[t] = kTorso;
  for (int h : {j.neck, j.head}) group[h] = kHead;
  for (int a : {j.shoulder[kRight], j.upper_arm[kRight], j.lower_arm[kRight], j.hand[kRight]}) group[a] = kArm;
  for (const auto* list : {&j.index[kRight], &j.curled_fingers[kRight], &j.thumb[kRight]})
    for (int f : *list) group[f] = kFingers;

  const double arrive = spec.lead + spec.rise, leave = arrive + spec.hold;
  const double duration = leave + spec.back + spec.tail;
  const size_t frames = size_t(std::lround(duration * spec.frame_rate)) + 1;
  Motion& m = *out_motion;
  m.name = spec.name;
  m.frame_rate = spec.frame_rate;
  m.root_translations.clear();
  m.rotations.clear();
  m.resize(frames, s.size());
  for (size_t f = 0; f < frames; ++f) {
    const double t = f / double(spec.frame_rate);
    double w[5];
    w[kStill] = 0.0;
    w[kArm] = phase(t, spec.lead, spec.rise, leave, spec.back);
    // The head leads the arm; the torso starts a little later and arrives with it.
    w[kHead] = phase(t, spec.lead - spec.head_lead, spec.rise, leave - 0.5 * spec.head_lead, spec.back);
    w[kTorso] = phase(t, spec.lead + 0.15 * spec.rise, 0.85 * spec.rise, leave + 0.05 * spec.back, 0.95 * spec.back);
    // The hand takes its pointing shape during the rise and relaxes during the return.
    w[kFingers] = phase(t, spec.lead + 0.15 * spec.rise, 0.7 * spec.rise, leave + 0.1 * spec.back, 0.6 * spec.back);
    m.root_translations[f] = rest.root_translation;
    auto out = m.frame_rotations(f);
    for (size_t k = 0; k < s.size(); ++k) {
      glm::quat to = stroke.local_rotations[k];
      if (glm::dot(rest.local_rotations[k], to) < 0.0f) to = -to;
      out[k] = glm::normalize(glm::slerp(rest.local_rotations[k], to, float(w[group[k]])));
    }
  }
  return true;
}

}  // namespace dx::gestures

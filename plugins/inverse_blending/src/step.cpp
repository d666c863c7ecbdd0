// Stepping during a turn in place: the feet stay planted and step, lifted, instead of sliding.
#include <algorithm>
#include <cmath>

#include "deixis/anim/humanoid.hpp"
#include "deixis/core/math.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

namespace {

// Where one foot is at progress p of a turn of the body from `from` to `to` (degrees).
struct FootPhase {
  float yaw_deg = 0.0f;  // the foot's place: the unturned foot turned by this yaw
  float lift = 0.0f;     // 0..1 of the step height
  bool planted = true;
};

// The steps of a turn: n alternating steps of delta/n each (the foot on the turn's side first),
// then the other foot closes up. Step j takes the interval [j, j+1] of p * (n + 1).
FootPhase foot_phase(int leg, float from, float to, float p, float max_step_deg) {
  const float delta = to - from;
  const int n = std::max(1, int(std::ceil(std::fabs(delta) / max_step_deg)));
  const int lead = delta > 0.0f ? 0 : 1;  // + turns to the left: the left foot leads
  auto foot_of = [&](int j) {
    const int alternating = j % 2 == 0 ? lead : 1 - lead;
    const int last = (n - 1) % 2 == 0 ? lead : 1 - lead;
    return j < n ? alternating : 1 - last;
  };
  auto target_of = [&](int j) { return j < n ? from + delta * float(j + 1) / float(n) : to; };
  const float x = std::clamp(p, 0.0f, 1.0f) * float(n + 1);
  float yaw = from;
  for (int j = 0; j <= n; ++j) {
    if (foot_of(j) != leg) continue;
    if (x >= float(j + 1)) {
      yaw = target_of(j);
      continue;
    }
    if (x > float(j)) {
      const float u = x - float(j);
      return {yaw + (target_of(j) - yaw) * smootherstep(u), std::sin(kPi * u), false};
    }
    break;
  }
  return {yaw, 0.0f, true};
}

LegJoints leg_of(const Skeleton& skeleton, const HumanoidMapping& mapping, const char* side) {
  const std::string s(side);
  LegJoints leg{mapping.joint(s + "UpperLeg").value_or(-1), mapping.joint(s + "LowerLeg").value_or(-1),
                mapping.joint(s + "Foot").value_or(-1)};
  const bool chain = leg.valid() && skeleton.parents[size_t(leg.lower)] == leg.upper &&
                     skeleton.parents[size_t(leg.foot)] == leg.lower;
  return chain ? leg : LegJoints{};
}

glm::quat yaw_rotation(float yaw_deg) { return glm::angleAxis(radians(yaw_deg), glm::vec3(0.0f, 1.0f, 0.0f)); }

float horizontal_distance(const glm::vec3& a, const glm::vec3& b) { return glm::length(glm::vec2(a.x - b.x, a.z - b.z)); }

// One leg as a skeleton of its own: the foot's ancestors from the root down (upper leg, lower
// leg and foot last). Model space is the same, and the IK (which copies the skeleton it is
// given on every call) solves on a handful of joints instead of the whole character.
struct LegChain {
  Skeleton skeleton;
  std::vector<int> joints;  // chain index -> joint of the full skeleton
  std::vector<glm::quat> local;

  LegChain(const Skeleton& full, const LegJoints& leg) {
    for (int j = leg.foot; j >= 0; j = full.parents[size_t(j)]) joints.insert(joints.begin(), j);
    for (size_t i = 0; i < joints.size(); ++i) {
      skeleton.joint_names.push_back(full.joint_names[size_t(joints[i])]);
      skeleton.parents.push_back(int(i) - 1);
      skeleton.rest_local.push_back(full.rest_local[size_t(joints[i])]);
    }
    local.resize(joints.size());
  }
  ArmJoints arm() const {
    ArmJoints a;
    const int n = int(joints.size());
    a.upper_arm = n - 3;
    a.forearm = n - 2;
    a.hand = n - 1;
    return a;
  }
  void take(std::span<const glm::quat> full) {
    for (size_t i = 0; i < joints.size(); ++i) local[i] = full[size_t(joints[i])];
  }
  void give(std::span<glm::quat> full) const {
    for (size_t i = joints.size() - 3; i < joints.size(); ++i) full[size_t(joints[i])] = local[i];
  }
};

}  // namespace

StepJoints find_step_joints(const Skeleton& skeleton) {
  auto mapping = map_humanoid(skeleton);
  if (!mapping.ok()) return {};
  StepJoints joints{{leg_of(skeleton, *mapping, "left"), leg_of(skeleton, *mapping, "right")}};
  return joints.valid() ? joints : StepJoints{};
}

bool StepJob::Validate() const {
  return skeleton && joints.valid() && unturned && turn && motion && ik && max_step_deg > 0.0f &&
         unturned->frame_count() == motion->frame_count() && motion->joint_count == skeleton->size() &&
         unturned->joint_count == skeleton->size();
}

bool StepJob::Run() const {
  if (!Validate()) return false;
  const TurnJob& t = *turn;
  const size_t joint_count = skeleton->size();
  std::vector<glm::mat4> before(joint_count), after(joint_count);
  LegChain chains[2] = {LegChain(*skeleton, joints.legs[0]), LegChain(*skeleton, joints.legs[1])};
  float slide = 0.0f;
  for (size_t f = 0; f < motion->frame_count(); ++f) {
    const bool turning_in = f < t.turn_in_end;
    const bool turning_back = t.turn_back && f > t.turn_out_start;
    if (!turning_in && !turning_back) continue;  // standing turned (or not yet turning): feet together
    const float w = t.weight(f);
    const float from = turning_in ? 0.0f : t.turn_deg, to = turning_in ? t.turn_deg : 0.0f;
    const float p = turning_in ? w : 1.0f - w;
    // The hips dip while the feet are apart (zero slope at both ends of the turn).
    const float bell = std::sin(kPi * p);
    motion->root_translations[f].y -= dip * bell * bell;
    LocalToModelJob fk_before{skeleton, unturned->frame_rotations(f), unturned->root_translations[f], nullptr, before};
    fk_before.Run();
    const auto local = motion->frame_rotations(f);
    for (int k = 0; k < 2; ++k) {
      const LegJoints& leg = joints.legs[k];
      const FootPhase phase = foot_phase(k, from, to, p, max_step_deg);
      // A planted foot keeps the examples' own foot motion, turned by its last step's yaw (feet
      // that stand still in the examples stand still here; the turn adds no drift).
      const glm::mat4& foot = before[size_t(leg.foot)];
      LegChain& chain = chains[k];
      chain.take(local);
      ArmIkRequest request;
      request.skeleton = &chain.skeleton;
      request.arm = chain.arm();
      request.root_translation = motion->root_translations[f];
      request.local_rotations = chain.local;
      request.wrist_position =
          turn_point(position_of(foot), t.pivot, phase.yaw_deg) + glm::vec3(0.0f, lift * phase.lift, 0.0f);
      request.wrist_rotation = glm::normalize(yaw_rotation(phase.yaw_deg) * rotation_of(foot));
      request.unlimited = true;
      ik(request);
      chain.give(local);
      if (!phase.planted) continue;
      LocalToModelJob fk_after{skeleton, local, motion->root_translations[f], nullptr, after};
      fk_after.Run();
      slide = std::max(slide, horizontal_distance(position_of(after[size_t(leg.foot)]), request.wrist_position));
    }
  }
  if (out_slide) *out_slide = slide;
  return true;
}

}  // namespace dx::blend

#include "trainer_rig.hpp"

namespace dx::trainer {
namespace {

// One side's joints, described for the left side (+X); the right side mirrors x.
struct SideJoint {
  const char* name;    // without the "Left"/"Right" prefix
  const char* parent;  // same-side parent without prefix, or a centre joint (prefixed with '=')
  glm::vec3 position;
};

// Fingers: palms face down (-Y) in the T-pose, so the thumb points forward (+Z).
const SideJoint kSide[] = {
    {"Shoulder", "=UpperChest", {0.030f, 1.435f, 0.000f}},
    {"UpperArm", "Shoulder", {0.175f, 1.430f, 0.000f}},
    {"LowerArm", "UpperArm", {0.460f, 1.430f, 0.000f}},
    {"Hand", "LowerArm", {0.720f, 1.430f, 0.000f}},
    {"ThumbMetacarpal", "Hand", {0.738f, 1.418f, 0.024f}},
    {"ThumbProximal", "ThumbMetacarpal", {0.772f, 1.414f, 0.052f}},
    {"ThumbDistal", "ThumbProximal", {0.797f, 1.411f, 0.070f}},
    {"ThumbTip", "ThumbDistal", {0.820f, 1.409f, 0.085f}},
    {"IndexProximal", "Hand", {0.815f, 1.431f, 0.032f}},
    {"IndexIntermediate", "IndexProximal", {0.857f, 1.431f, 0.034f}},
    {"IndexDistal", "IndexIntermediate", {0.883f, 1.431f, 0.035f}},
    {"IndexTip", "IndexDistal", {0.905f, 1.431f, 0.036f}},
    {"MiddleProximal", "Hand", {0.820f, 1.432f, 0.011f}},
    {"MiddleIntermediate", "MiddleProximal", {0.866f, 1.432f, 0.011f}},
    {"MiddleDistal", "MiddleIntermediate", {0.895f, 1.432f, 0.011f}},
    {"MiddleTip", "MiddleDistal", {0.918f, 1.432f, 0.011f}},
    {"RingProximal", "Hand", {0.815f, 1.431f, -0.010f}},
    {"RingIntermediate", "RingProximal", {0.858f, 1.431f, -0.011f}},
    {"RingDistal", "RingIntermediate", {0.885f, 1.431f, -0.012f}},
    {"RingTip", "RingDistal", {0.906f, 1.431f, -0.013f}},
    {"LittleProximal", "Hand", {0.805f, 1.429f, -0.030f}},
    {"LittleIntermediate", "LittleProximal", {0.838f, 1.429f, -0.033f}},
    {"LittleDistal", "LittleIntermediate", {0.858f, 1.429f, -0.035f}},
    {"LittleTip", "LittleDistal", {0.876f, 1.429f, -0.036f}},
    {"UpperLeg", "=Hips", {0.090f, 0.920f, 0.000f}},
    {"LowerLeg", "UpperLeg", {0.090f, 0.500f, 0.005f}},
    {"Foot", "LowerLeg", {0.090f, 0.080f, -0.005f}},
    {"Toes", "Foot", {0.090f, 0.020f, 0.130f}},
};

struct CentreJoint {
  const char* name;
  const char* parent;  // nullptr for the root
  glm::vec3 position;
};

const CentreJoint kCentre[] = {
    {"Hips", nullptr, {0.0f, 0.950f, 0.0f}},
    {"Spine", "Hips", {0.0f, 1.050f, -0.005f}},
    {"Chest", "Spine", {0.0f, 1.170f, -0.005f}},
    {"UpperChest", "Chest", {0.0f, 1.300f, -0.005f}},
    {"Neck", "UpperChest", {0.0f, 1.500f, -0.010f}},
    {"Head", "Neck", {0.0f, 1.600f, 0.000f}},
};

// Eyes hang off the head; added per side after the centre chain.
constexpr glm::vec3 kLeftEye{0.032f, 1.665f, 0.086f};

std::vector<RigJoint> build() {
  std::vector<RigJoint> joints;
  auto index_of = [&](const std::string& name) {
    for (size_t i = 0; i < joints.size(); ++i)
      if (joints[i].name == name) return static_cast<int>(i);
    return -1;
  };
  for (const CentreJoint& c : kCentre)
    joints.push_back({c.name, c.parent ? index_of(c.parent) : -1, c.position});
  for (const char* side : {"Left", "Right"}) {
    const float sx = std::string(side) == "Left" ? 1.0f : -1.0f;
    joints.push_back({std::string(side) + "Eye", index_of("Head"), kLeftEye * glm::vec3(sx, 1, 1)});
  }
  // Left side (arm, fingers, leg), then the right side: each limb's chain stays contiguous.
  for (const char* side : {"Left", "Right"}) {
    const float sx = std::string(side) == "Left" ? 1.0f : -1.0f;
    for (const SideJoint& s : kSide) {
      const std::string parent = s.parent[0] == '=' ? std::string(s.parent + 1) : side + std::string(s.parent);
      joints.push_back({side + std::string(s.name), index_of(parent), s.position * glm::vec3(sx, 1, 1)});
    }
  }
  return joints;
}

}  // namespace

const std::vector<RigJoint>& rig_joints() {
  static const std::vector<RigJoint> joints = build();
  return joints;
}

int rig_find(const std::string& name) {
  const auto& joints = rig_joints();
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

Skeleton rig_skeleton() {
  Skeleton skeleton;
  for (const RigJoint& j : rig_joints()) {
    skeleton.joint_names.push_back(j.name);
    skeleton.parents.push_back(j.parent);
    Transform t;
    t.translation = j.parent < 0 ? j.position : j.position - rig_joints()[j.parent].position;
    skeleton.rest_local.push_back(t);
  }
  return skeleton;
}

}  // namespace dx::trainer

#pragma once
// Synthetic humanoid skeletons for the IK and mirroring tests and benchmarks: a trainer-like
// body (identity rest rotations, T-pose, arms along +-X, metres) and the same body with random
// rest rotations (joint frames not symmetric, rest positions still mirror images) at any scale.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/math.hpp"

namespace dx::test {

inline glm::quat random_rotation(std::mt19937& rng) {
  // Shoemake's uniform random unit quaternion.
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float u1 = u(rng), u2 = u(rng) * 2.0f * kPi, u3 = u(rng) * 2.0f * kPi;
  const float a = std::sqrt(1.0f - u1), b = std::sqrt(u1);
  return glm::normalize(glm::quat(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3)));
}

// A skeleton whose rest pose puts joint i at model position positions[i] with model rotation
// model_rotations[i] (parents first).
inline Skeleton skeleton_from_model(const std::vector<std::string>& names, const std::vector<int>& parents,
                                    const std::vector<glm::vec3>& positions,
                                    const std::vector<glm::quat>& model_rotations) {
  Skeleton s;
  s.joint_names = names;
  s.parents = parents;
  s.rest_local.resize(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    const int p = parents[i];
    Transform& t = s.rest_local[i];
    if (p == Skeleton::kNoParent) {
      t.translation = positions[i];
      t.rotation = model_rotations[i];
    } else {
      const glm::quat inv = glm::inverse(model_rotations[p]);
      t.translation = inv * (positions[i] - positions[p]);
      t.rotation = glm::normalize(inv * model_rotations[i]);
    }
  }
  return s;
}

struct HumanoidSpec {
  float scale = 1.0f;         // 100: centimetres
  bool random_rest = false;   // random rest rotations on every joint
  unsigned seed = 1;
  std::string left = "_L";    // side suffixes of the joint names
  std::string right = "_R";
};

// Trainer-like humanoid: hips, spine, chest, neck, head, then per side clavicle (shoulder),
// upperArm, lowerArm, hand, index, then legs. Arm: upper 0.28, forearm 0.25 (times scale).
inline Skeleton make_humanoid(const HumanoidSpec& spec = {}) {
  std::vector<std::string> names = {"hips", "spine", "chest", "neck", "head"};
  std::vector<int> parents = {-1, 0, 1, 2, 3};
  std::vector<glm::vec3> pos = {{0, 1.0f, 0}, {0, 1.15f, 0}, {0, 1.35f, 0}, {0, 1.55f, 0}, {0, 1.65f, 0}};
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? 1.0f : -1.0f;
    const std::string& suffix = side == 0 ? spec.left : spec.right;
    const int base = int(names.size());
    names.insert(names.end(), {"shoulder" + suffix, "upperArm" + suffix, "lowerArm" + suffix, "hand" + suffix,
                               "index" + suffix});
    parents.insert(parents.end(), {2, base, base + 1, base + 2, base + 3});
    pos.insert(pos.end(), {{x * 0.04f, 1.5f, 0.0f}, {x * 0.17f, 1.5f, 0.0f}, {x * 0.45f, 1.5f, 0.0f},
                           {x * 0.70f, 1.5f, 0.0f}, {x * 0.78f, 1.5f, 0.01f}});
  }
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? 1.0f : -1.0f;
    const std::string& suffix = side == 0 ? spec.left : spec.right;
    const int base = int(names.size());
    names.insert(names.end(), {"upperLeg" + suffix, "lowerLeg" + suffix});
    parents.insert(parents.end(), {0, base});
    pos.insert(pos.end(), {{x * 0.1f, 0.95f, 0.0f}, {x * 0.1f, 0.5f, 0.02f}});
  }
  for (glm::vec3& p : pos) p *= spec.scale;
  std::vector<glm::quat> rotations(names.size(), glm::quat(1, 0, 0, 0));
  if (spec.random_rest) {
    std::mt19937 rng(spec.seed);
    for (glm::quat& q : rotations) q = random_rotation(rng);
  }
  return skeleton_from_model(names, parents, pos, rotations);
}

// Model-space position and rotation of joint j in a pose (float FK of the engine).
struct JointWorld {
  glm::vec3 position;
  glm::quat rotation;
};
inline JointWorld joint_world(const Skeleton& skeleton, const std::vector<glm::quat>& local, glm::vec3 root, int j) {
  Pose pose;
  pose.root_translation = root;
  pose.local_rotations = local;
  const std::vector<glm::mat4> model = model_matrices(skeleton, pose);
  return {position_of(model[j]), rotation_of(model[j])};
}

}  // namespace dx::test

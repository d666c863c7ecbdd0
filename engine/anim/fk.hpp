#pragma once
// Forward kinematics: local joint rotations to model-space matrices.
#include <span>

#include "deixis/anim/motion.hpp"

namespace dx {

// Model-space matrix of every joint: model[i] = model[parent] * T(rest or root) * R(local) * S(rest).
struct LocalToModelJob {
  const Skeleton* skeleton = nullptr;            // input
  std::span<const glm::quat> local_rotations;    // input, one per joint
  glm::vec3 root_translation{0.0f};              // input, replaces the roots' rest translation
  const glm::mat4* root_matrix = nullptr;        // optional input: parent of the roots (character placement)
  std::span<glm::mat4> out_model;                // output, one per joint

  bool Validate() const;
  bool Run() const;
};

// Convenience wrapper: model matrices of a pose.
std::vector<glm::mat4> model_matrices(const Skeleton& skeleton, const Pose& pose);

inline glm::vec3 position_of(const glm::mat4& m) { return glm::vec3(m[3]); }
// Rotation part of a model matrix (assumes no shear; scale is divided out).
glm::quat rotation_of(const glm::mat4& m);

}  // namespace dx

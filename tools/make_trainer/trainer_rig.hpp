#pragma once
// The default trainer's skeleton: joint names, parents and rest positions. The generated
// content/characters/trainer.glb is the source of truth at run time; this table is what the
// generator writes and what its tests check the file against.
//
// Conventions: metres, Y up, the trainer faces +Z, its left is +X. T-pose rest (arms along
// +-X, palms down, thumbs forward). Every rest rotation is identity, so each joint frame is
// aligned with the model axes: mirroring is x -> -x and IK needs no per-joint frame fix-ups.
#include <string>
#include <vector>

#include "deixis/anim/skeleton.hpp"
#include "deixis/core/math.hpp"

namespace dx::trainer {

struct RigJoint {
  std::string name;
  int parent = -1;          // index into the joint table, -1 for the root (Hips)
  glm::vec3 position{0.0f}; // rest position in model space
};

// Joints parents first (parent < index), left side before right side for each limb.
const std::vector<RigJoint>& rig_joints();
// Index of the named joint in rig_joints(), -1 when absent.
int rig_find(const std::string& name);
// rig_joints() as a dx::Skeleton (translation-only rest transforms).
Skeleton rig_skeleton();

constexpr float kHeight = 1.75f;

}  // namespace dx::trainer

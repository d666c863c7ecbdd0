#pragma once
// The arm IK the library tests (and benchmarks) give SolveOptions::ik: the ik plugin's solver
// (deixis_ik, the code behind the operation "ik.arm"), called as blend.inverse calls ik.arm:
// the blended posture's swivel and elbow bend kept, limits optional. The library has no IK.
#include "arm_ik.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend::test {

inline ArmIkSolver arm_ik(bool limits = false) {
  return [limits](const ArmIkRequest& request) {
    Result<dx::ArmChain> chain =
        dx::ArmChain::build(*request.skeleton, {request.arm.upper_arm, request.arm.forearm, request.arm.hand});
    if (!chain) return ArmIkOutcome{false, 1e30f};
    dx::ArmIkOutput out;
    dx::ArmIkJob job;
    job.chain = &*chain;
    job.limits = limits && !request.unlimited ? dx::ArmLimits::humanoid() : dx::ArmLimits::unlimited();
    job.local_rotations = request.local_rotations;
    job.root_translation = request.root_translation;
    job.goal_position = request.wrist_position;
    job.goal_rotation = request.wrist_rotation;
    job.keep_reference_swivel = true;
    job.elbow_hinge = dx::ArmElbowHinge::kReference;
    job.widen_limits_to_reference = true;
    job.output = &out;
    if (!job.Run()) return ArmIkOutcome{false, 1e30f};
    dx::apply_arm_ik(*chain, out, request.local_rotations);
    return ArmIkOutcome{out.status != dx::ArmIkStatus::kUnreachable, out.position_error};
  };
}

// `options` with the IK set.
inline SolveOptions with_ik(SolveOptions options = {}) {
  options.ik = arm_ik();
  return options;
}

}  // namespace dx::blend::test

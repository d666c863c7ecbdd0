// ArmIkSolver on top of deixis_ik (when it is built).
#include "deixis/inverse_blending/limited_ik.hpp"

#include <memory>

#if DEIXIS_HAVE_IK
#include "arm_ik.hpp"
#endif

namespace dx::blend {

#if DEIXIS_HAVE_IK

bool have_limited_ik() { return true; }

Result<ArmIkSolver> make_limited_ik_solver(const Skeleton& skeleton, const ArmJoints& arm, bool limits) {
  auto chain = dx::ArmChain::build(skeleton, dx::ArmJoints{arm.upper_arm, arm.forearm, arm.hand});
  if (!chain) return make_error("ik: {}", chain.error().message);
  auto shared = std::make_shared<dx::ArmChain>(std::move(*chain));
  const dx::ArmLimits table = limits ? dx::ArmLimits::humanoid() : dx::ArmLimits::unlimited();
  return ArmIkSolver([shared, table](const ArmIkRequest& request) {
    dx::ArmIkOutput output;
    dx::ArmIkJob job;
    job.chain = shared.get();
    job.limits = table;
    job.local_rotations = request.local_rotations;
    job.root_translation = request.root_translation;
    job.goal_position = request.wrist_position;
    job.goal_rotation = request.wrist_rotation;
    job.keep_reference_swivel = true;
    job.output = &output;
    ArmIkOutcome outcome;
    if (!job.Run()) return outcome;
    dx::apply_arm_ik(*shared, output, request.local_rotations);
    outcome.reached = output.status != dx::ArmIkStatus::kUnreachable;
    outcome.position_error = output.position_error;
    return outcome;
  });
}

#else

bool have_limited_ik() { return false; }

Result<ArmIkSolver> make_limited_ik_solver(const Skeleton&, const ArmJoints&, bool) {
  return make_error("ik: the ik plugin's library (deixis_ik) was not built");
}

#endif

}  // namespace dx::blend

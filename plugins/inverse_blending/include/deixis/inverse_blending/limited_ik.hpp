#pragma once
// Adapter: the ik plugin's analytical solver (deixis_ik, plugins/ik/arm_ik.hpp, with joint
// limits) as an ArmIkSolver for inverse blending. Its own header and translation unit because
// arm_ik.hpp and the gesture module both declare a dx::ArmChain.
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

// Whether the library was built with deixis_ik.
bool have_limited_ik();

// A solver that keeps the reference posture's swivel (limits may move it) and applies the
// humanoid default limits when `limits` is true. Fails, naming the joint, when the chain
// cannot be built (or when deixis_ik was not built in).
Result<ArmIkSolver> make_limited_ik_solver(const Skeleton& skeleton, const ArmJoints& arm, bool limits);

}  // namespace dx::blend

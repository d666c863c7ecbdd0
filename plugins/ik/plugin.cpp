// The `ik` plugin: registers operation "ik.arm" (version 2; args dx_ik_arm_args, results dx_ik_arm_result,
// plugin.h). Each call builds the arm chain from the skeleton view, so in-process callers that
// solve many times should link deixis_ik and keep an ArmChain instead.
#include <deixis/plugin.h>
#include <deixis/plugin_helpers.hpp>

#include <cstdio>
#include <cstring>
#include <exception>

#include "arm_ik.hpp"

namespace {

glm::quat to_glm(const dx_quat& q) { return glm::quat(q.w, q.x, q.y, q.z); }
glm::vec3 to_glm(const dx_vec3& v) { return {v.x, v.y, v.z}; }
dx_quat to_dx(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }

// A dx::Skeleton copy of the plain-data view; the error names the field.
dx::Result<dx::Skeleton> skeleton_from_view(const dx_skeleton_view& view) {
  if (view.joint_count == 0 || !view.parents || !view.rest_translations || !view.rest_rotations)
    return dx::make_error("skeleton: joint_count, parents, rest_translations and rest_rotations are required");
  dx::Skeleton skeleton;
  for (uint32_t i = 0; i < view.joint_count; ++i) {
    skeleton.joint_names.push_back(view.joint_names && view.joint_names[i] ? view.joint_names[i]
                                                                           : "joint" + std::to_string(i));
    skeleton.parents.push_back(view.parents[i]);
    dx::Transform t;
    t.translation = to_glm(view.rest_translations[i]);
    t.rotation = glm::normalize(to_glm(view.rest_rotations[i]));
    if (view.rest_scales) t.scale = to_glm(view.rest_scales[i]);
    skeleton.rest_local.push_back(t);
  }
  if (dx::Status s = skeleton.validate(); !s) return s.error();
  return skeleton;
}

dx::ArmLimits limits_from(const dx_ik_limits* l) {
  if (l == nullptr) return dx::ArmLimits::humanoid();
  dx::ArmLimits out;
  out.enabled = l->enabled != 0;
  out.shoulder_swing_max_deg = l->shoulder_swing_max_deg;
  out.shoulder_swing_forward_deg = l->shoulder_swing_forward_deg;
  out.shoulder_swing_up_deg = l->shoulder_swing_up_deg;
  out.shoulder_twist_min_deg = l->shoulder_twist_min_deg;
  out.shoulder_twist_max_deg = l->shoulder_twist_max_deg;
  out.elbow_flexion_min_deg = l->elbow_flexion_min_deg;
  out.elbow_flexion_max_deg = l->elbow_flexion_max_deg;
  out.wrist_swing_max_deg = l->wrist_swing_max_deg;
  out.wrist_twist_min_deg = l->wrist_twist_min_deg;
  out.wrist_twist_max_deg = l->wrist_twist_max_deg;
  return out;
}

dx_result solve(const dx_ik_arm_args& args, dx_ik_arm_result& result, std::string* error) {
  dx::Result<dx::Skeleton> skeleton = skeleton_from_view(args.skeleton);
  if (!skeleton) return *error = skeleton.error().message, DX_INVALID_ARGUMENT;
  if (!args.local_rotations) return *error = "local_rotations is null", DX_INVALID_ARGUMENT;
  if (args.limits && args.limits->struct_size < sizeof(dx_ik_limits))
    return *error = "limits: struct_size too small", DX_INVALID_ARGUMENT;
  const dx::ArmLimits limits = limits_from(args.limits);
  if (dx::Status s = limits.validate(); !s) return *error = s.message(), DX_INVALID_ARGUMENT;
  dx::Result<dx::ArmChain> chain =
      dx::ArmChain::build(*skeleton, {args.shoulder, args.elbow, args.wrist});
  if (!chain) return *error = chain.error().message, DX_INVALID_ARGUMENT;

  std::vector<glm::quat> pose(args.skeleton.joint_count);
  for (size_t i = 0; i < pose.size(); ++i) pose[i] = to_glm(args.local_rotations[i]);
  dx::ArmIkOutput out;
  dx::ArmIkJob job;
  job.chain = &*chain;
  job.limits = limits;
  job.local_rotations = pose;
  job.root_translation = to_glm(args.root_translation);
  job.goal_position = to_glm(args.goal_position);
  job.goal_rotation = glm::normalize(to_glm(args.goal_rotation));
  job.use_goal_rotation = args.use_goal_rotation != 0;
  job.swivel = args.swivel;
  job.keep_reference_swivel = args.keep_reference_swivel != 0;
  const bool v2 = args.struct_size >= sizeof(dx_ik_arm_args);
  const uint32_t hinge = v2 ? args.elbow_hinge : DX_IK_HINGE_CHAIN;
  if (hinge != DX_IK_HINGE_CHAIN && hinge != DX_IK_HINGE_REFERENCE)
    return *error = "elbow_hinge " + std::to_string(hinge) + " is not DX_IK_HINGE_CHAIN or DX_IK_HINGE_REFERENCE",
           DX_INVALID_ARGUMENT;
  job.elbow_hinge = hinge == DX_IK_HINGE_REFERENCE ? dx::ArmElbowHinge::kReference : dx::ArmElbowHinge::kChain;
  job.widen_limits_to_reference = v2 && args.widen_limits_to_reference != 0;
  job.output = &out;
  if (!job.Run()) return *error = "invalid job", DX_ERROR;

  result.status = out.status == dx::ArmIkStatus::kReached       ? DX_IK_REACHED
                  : out.status == dx::ArmIkStatus::kUnreachable ? DX_IK_UNREACHABLE
                                                                : DX_IK_LIMITED;
  result.shoulder_rotation = to_dx(out.shoulder);
  result.elbow_rotation = to_dx(out.elbow);
  result.wrist_rotation = to_dx(out.wrist);
  result.position_error = out.position_error;
  result.orientation_error_deg = out.orientation_error_deg;
  result.swivel = out.swivel;
  result.swivel_requested = out.swivel_requested;
  result.swivel_adjusted = out.swivel_adjusted ? 1u : 0u;
  result.elbow_flexion_deg = out.elbow_flexion_deg;
  result.limit_violation_deg = out.limit_violation_deg;
  return DX_OK;
}

struct IkArm {
  static constexpr const char* name = "ik.arm";
  static constexpr uint32_t version = 2;
  static constexpr size_t min_args_size = DX_IK_ARM_ARGS_V1_SIZE;  // version 1 callers: no elbow_hinge
  using Args = dx_ik_arm_args;
  using Results = dx_ik_arm_result;
  static dx_result run(void*, const Args& args, Results& result, std::string& error) { return solve(args, result, &error); }
};

}  // namespace

extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request,
                                                          dx_plugin_info* out_info) {
  return dx::plugin::negotiate(request, out_info, {DX_PLUGIN_KIND_ANIMATION, "ik", "1.0.0",
                                                   dx::plugin::init_stateless<IkArm>, nullptr});
}

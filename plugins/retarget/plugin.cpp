// The `retarget` plugin: registers operation "motion.retarget" (args dx_retarget_args, results
// dx_retarget_result, plugin.h). The outputs go into the caller's dx_motion_buffers.
#include <deixis/plugin.h>
#include <deixis/plugin_helpers.hpp>

#include <string>
#include <vector>

#include <fmt/format.h>

#include "motion_retarget.hpp"

namespace {

glm::quat to_glm(const dx_quat& q) { return glm::quat(q.w, q.x, q.y, q.z); }
glm::vec3 to_glm(const dx_vec3& v) { return {v.x, v.y, v.z}; }

dx::Result<dx::Skeleton> skeleton_from_view(const dx_skeleton_view& view, const char* which) {
  if (view.joint_count == 0 || !view.parents || !view.rest_translations || !view.rest_rotations || !view.joint_names)
    return dx::make_error("{}: joint_count, parents, rest_translations, rest_rotations and joint_names are required", which);
  dx::Skeleton skeleton;
  for (uint32_t i = 0; i < view.joint_count; ++i) {
    if (!view.joint_names[i]) return dx::make_error("{}: joint_names[{}] is null", which, i);
    skeleton.joint_names.push_back(view.joint_names[i]);
    skeleton.parents.push_back(view.parents[i]);
    dx::Transform t;
    t.translation = to_glm(view.rest_translations[i]);
    t.rotation = glm::normalize(to_glm(view.rest_rotations[i]));
    if (view.rest_scales) t.scale = to_glm(view.rest_scales[i]);
    skeleton.rest_local.push_back(t);
  }
  if (dx::Status s = skeleton.validate(); !s) return dx::make_error("{}: {}", which, s.message());
  return skeleton;
}

dx::Result<dx::Motion> motion_from_view(const dx_motion_view& view, uint32_t joints, uint32_t index) {
  if (view.joint_count != joints)
    return dx::make_error("motions[{}]: joint_count {} differs from the source skeleton's {}", index, view.joint_count, joints);
  if (view.frame_count == 0 || !view.root_translations || !view.rotations)
    return dx::make_error("motions[{}]: frame_count, root_translations and rotations are required", index);
  dx::Motion motion;
  motion.frame_rate = view.frame_rate;
  motion.resize(view.frame_count, view.joint_count);
  for (uint32_t f = 0; f < view.frame_count; ++f) motion.root_translations[f] = to_glm(view.root_translations[f]);
  for (size_t i = 0; i < motion.rotations.size(); ++i) motion.rotations[i] = glm::normalize(to_glm(view.rotations[i]));
  return motion;
}

dx::Result<std::vector<dx::RetargetRole>> roles_from_args(const dx_retarget_args& args) {
  if (args.role_count > 0 && !args.roles) return dx::make_error("roles is null with role_count {}", args.role_count);
  std::vector<dx::RetargetRole> roles;
  for (uint32_t i = 0; i < args.role_count; ++i) {
    const dx_retarget_role& r = args.roles[i];
    if (!r.role) return dx::make_error("roles[{}].role is null", i);
    roles.push_back({r.role, r.source_joint, r.target_joint});
  }
  return roles;
}

// Checks every output buffer before anything is written.
dx_result check_outputs(const dx_retarget_args& args, const dx_retarget_result& result, std::string& error) {
  if (args.motion_count > 0 && (!args.motions || !result.out))
    return error = "motions and result.out are required with motion_count > 0", DX_INVALID_ARGUMENT;
  for (uint32_t i = 0; i < args.motion_count; ++i) {
    const dx_motion_buffer& out = result.out[i];
    if (!out.root_translations || !out.rotations) return error = fmt::format("result.out[{}]: buffers missing", i), DX_INVALID_ARGUMENT;
    if (out.joint_count != args.target.joint_count)
      return error = fmt::format("result.out[{}].joint_count differs from the target skeleton's", i), DX_INVALID_ARGUMENT;
    if (out.frame_capacity < args.motions[i].frame_count)
      return error = fmt::format("result.out[{}] holds fewer frames than motions[{}]", i, i), DX_BUFFER_TOO_SMALL;
  }
  return DX_OK;
}

void write_motion(const dx::Motion& motion, dx_motion_buffer& out) {
  for (size_t f = 0; f < motion.frame_count(); ++f) {
    const glm::vec3 t = motion.root_translations[f];
    out.root_translations[f] = {t.x, t.y, t.z};
  }
  for (size_t i = 0; i < motion.rotations.size(); ++i) {
    const glm::quat q = motion.rotations[i];
    out.rotations[i] = {q.x, q.y, q.z, q.w};
  }
  out.frame_count = uint32_t(motion.frame_count());
  out.frame_rate = motion.frame_rate;
}

dx_result retarget_run(const dx_retarget_args& args, dx_retarget_result& result, std::string& error) {
  auto source = skeleton_from_view(args.source, "source");
  if (!source) return error = source.error().message, DX_INVALID_ARGUMENT;
  auto target = skeleton_from_view(args.target, "target");
  if (!target) return error = target.error().message, DX_INVALID_ARGUMENT;
  auto roles = roles_from_args(args);
  if (!roles) return error = roles.error().message, DX_INVALID_ARGUMENT;
  if (dx_result r = check_outputs(args, result, error); r != DX_OK) return r;
  auto plan = dx::plan_retarget(*source, *target, *roles);
  if (!plan) return error = plan.error().message, DX_INVALID_ARGUMENT;
  for (uint32_t i = 0; i < args.motion_count; ++i) {
    auto motion = motion_from_view(args.motions[i], args.source.joint_count, i);
    if (!motion) return error = motion.error().message, DX_INVALID_ARGUMENT;
    write_motion(dx::retarget_motion(*plan, *source, *target, *motion), result.out[i]);
  }
  result.translation_scale = plan->translation_scale;
  result.roles_used = uint32_t(plan->drive.size());
  return DX_OK;
}

struct MotionRetarget {
  static constexpr const char* name = "motion.retarget";
  static constexpr uint32_t version = 1;
  using Args = dx_retarget_args;
  using Results = dx_retarget_result;
  static dx_result run(void*, const Args& args, Results& result, std::string& error) { return retarget_run(args, result, error); }
};

}  // namespace

extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request,
                                                          dx_plugin_info* out_info) {
  return dx::plugin::negotiate(request, out_info, {DX_PLUGIN_KIND_ANIMATION, "retarget", "1.0.0",
                                                   dx::plugin::init_stateless<MotionRetarget>, nullptr});
}

// The `mirror` plugin: registers operation "motion.mirror" (args dx_mirror_args, results
// dx_mirror_result, plugin.h). The output goes into the caller's dx_motion_buffer.
#include <deixis/plugin.h>
#include <deixis/plugin_helpers.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "motion_mirror.hpp"

namespace {

glm::quat to_glm(const dx_quat& q) { return glm::quat(q.w, q.x, q.y, q.z); }
glm::vec3 to_glm(const dx_vec3& v) { return {v.x, v.y, v.z}; }

dx::Result<dx::Skeleton> skeleton_from_view(const dx_skeleton_view& view) {
  if (view.joint_count == 0 || !view.parents || !view.rest_translations || !view.rest_rotations || !view.joint_names)
    return dx::make_error("skeleton: joint_count, parents, rest_translations, rest_rotations and joint_names are required");
  dx::Skeleton skeleton;
  for (uint32_t i = 0; i < view.joint_count; ++i) {
    if (!view.joint_names[i]) return dx::make_error("skeleton: joint_names[{}] is null", i);
    skeleton.joint_names.push_back(view.joint_names[i]);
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

dx_result mirror_run(const dx_mirror_args& args, dx_mirror_result& result, std::string* error) {
  dx::Result<dx::Skeleton> skeleton = skeleton_from_view(args.skeleton);
  if (!skeleton) return *error = skeleton.error().message, DX_INVALID_ARGUMENT;
  const dx_motion_view& view = args.motion;
  if (view.joint_count != args.skeleton.joint_count)
    return *error = "motion.joint_count differs from skeleton.joint_count", DX_INVALID_ARGUMENT;
  if (view.frame_count == 0 || !view.root_translations || !view.rotations)
    return *error = "motion: frame_count, root_translations and rotations are required", DX_INVALID_ARGUMENT;
  dx_motion_buffer* out = result.out;
  if (!out || !out->root_translations || !out->rotations) return *error = "result.out buffer missing", DX_INVALID_ARGUMENT;
  if (out->joint_count != view.joint_count) return *error = "result.out.joint_count differs from the skeleton's", DX_INVALID_ARGUMENT;
  if (out->frame_capacity < view.frame_count) return *error = "result.out holds fewer frames than the motion", DX_BUFFER_TOO_SMALL;
  if (args.method > DX_MIRROR_REST_DELTA) return *error = "method must be DX_MIRROR_AUTO, _SWAP or _REST_DELTA", DX_INVALID_ARGUMENT;

  dx::Motion motion;
  motion.name = "motion";
  motion.frame_rate = view.frame_rate;
  motion.resize(view.frame_count, view.joint_count);
  for (uint32_t f = 0; f < view.frame_count; ++f) motion.root_translations[f] = to_glm(view.root_translations[f]);
  for (size_t i = 0; i < motion.rotations.size(); ++i) motion.rotations[i] = to_glm(view.rotations[i]);

  dx::MirrorOptions options;
  options.method = args.method == DX_MIRROR_SWAP         ? dx::MirrorMethod::kSwap
                   : args.method == DX_MIRROR_REST_DELTA ? dx::MirrorMethod::kRestDelta
                                                         : dx::MirrorMethod::kAuto;
  options.allow_asymmetric_rest = args.allow_asymmetric_rest != 0;
  dx::Result<dx::JointPairing> pairing = dx::pair_joints(*skeleton);
  if (!pairing) return *error = pairing.error().message, DX_INVALID_ARGUMENT;
  options.pairing = &*pairing;
  dx::MirrorMethod used = dx::MirrorMethod::kAuto;
  dx::Result<dx::Motion> mirrored = dx::mirror_motion(*skeleton, motion, options, &used);
  if (!mirrored) return *error = mirrored.error().message, DX_ERROR;

  for (uint32_t f = 0; f < view.frame_count; ++f) {
    const glm::vec3 t = mirrored->root_translations[f];
    out->root_translations[f] = {t.x, t.y, t.z};
  }
  for (size_t i = 0; i < mirrored->rotations.size(); ++i) {
    const glm::quat q = mirrored->rotations[i];
    out->rotations[i] = {q.x, q.y, q.z, q.w};
  }
  out->frame_count = view.frame_count;
  out->frame_rate = view.frame_rate;
  result.method_used = used == dx::MirrorMethod::kSwap ? DX_MIRROR_SWAP : DX_MIRROR_REST_DELTA;
  result.pair_count = uint32_t(pairing->pair_count);
  return DX_OK;
}

struct MotionMirror {
  static constexpr const char* name = "motion.mirror";
  static constexpr uint32_t version = 1;
  using Args = dx_mirror_args;
  using Results = dx_mirror_result;
  static dx_result run(void*, const Args& args, Results& result, std::string& error) { return mirror_run(args, result, &error); }
};

}  // namespace

extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request,
                                                          dx_plugin_info* out_info) {
  return dx::plugin::negotiate(request, out_info, {DX_PLUGIN_KIND_ANIMATION, "mirror", "1.0.0",
                                                   dx::plugin::init_stateless<MotionMirror>, nullptr});
}

// The `mirror` plugin: registers operation "motion.mirror" (args dx_mirror_args, results
// dx_mirror_result, plugin.h). The output goes into the caller's dx_motion_buffer.
#include <deixis/plugin.h>

#include <cstdio>
#include <exception>
#include <string>

#include "motion_mirror.hpp"

namespace {

void copy_text(char* out, size_t capacity, const std::string& text) {
  if (out == nullptr || capacity == 0) return;
  std::snprintf(out, capacity, "%s", text.c_str());
}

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

dx_result run(const dx_mirror_args& args, dx_mirror_result& result, std::string* error) {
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

dx_result motion_mirror(void*, const void* args_ptr, void* results_ptr, char* error, size_t error_capacity) {
  const auto* args = static_cast<const dx_mirror_args*>(args_ptr);
  auto* result = static_cast<dx_mirror_result*>(results_ptr);
  if (!args || args->struct_size < sizeof(dx_mirror_args)) {
    copy_text(error, error_capacity, "motion.mirror: args missing or struct_size too small");
    return DX_INVALID_ARGUMENT;
  }
  if (!result || result->struct_size < sizeof(dx_mirror_result)) {
    copy_text(error, error_capacity, "motion.mirror: result missing or struct_size too small");
    return DX_INVALID_ARGUMENT;
  }
  try {
    std::string message;
    const dx_result code = run(*args, *result, &message);
    if (code != DX_OK) copy_text(error, error_capacity, "motion.mirror: " + message);
    return code;
  } catch (const std::exception& e) {  // never across the ABI
    copy_text(error, error_capacity, std::string("motion.mirror: ") + e.what());
    return DX_ERROR;
  }
}

dx_result mirror_init(const dx_host_info* host, void** out_state, char* error, size_t error_capacity) {
  if (host == nullptr || host->struct_size < sizeof(dx_host_info) || out_state == nullptr || !host->get_host_proc) {
    copy_text(error, error_capacity, "host info missing or too small");
    return DX_INVALID_ARGUMENT;
  }
  auto reg = reinterpret_cast<dx_register_operation_fn>(host->get_host_proc("dx_register_operation"));
  if (!reg) {
    copy_text(error, error_capacity, "host has no dx_register_operation");
    return DX_ERROR;
  }
  dx_operation_desc desc{};
  desc.struct_size = sizeof(desc);
  desc.name = "motion.mirror";
  desc.version = 1;
  desc.invoke = motion_mirror;
  desc.user_data = nullptr;
  const dx_result r = reg(host->host, &desc);
  if (r != DX_OK) {
    copy_text(error, error_capacity, "could not register operation motion.mirror");
    return r;
  }
  *out_state = nullptr;
  return DX_OK;
}

void mirror_shutdown(void*) {}

}  // namespace

extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request,
                                                          dx_plugin_info* out_info) {
  if (request == nullptr || out_info == nullptr || request->struct_size < sizeof(dx_negotiate_request) ||
      out_info->struct_size < sizeof(dx_plugin_info)) {
    return DX_INVALID_ARGUMENT;
  }
  out_info->abi_version = DX_ABI_VERSION;
  if (request->min_abi_version > DX_ABI_VERSION || request->max_abi_version < DX_ABI_VERSION) return DX_ABI_MISMATCH;
  out_info->kind = DX_PLUGIN_KIND_ANIMATION;
  out_info->name = "mirror";
  out_info->version = "1.0.0";
  out_info->init = mirror_init;
  out_info->shutdown = mirror_shutdown;
  out_info->device = nullptr;
  return DX_OK;
}

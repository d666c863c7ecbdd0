// The inverse_blending plugin module: registers "blend.inverse" (plugins/include/deixis/plugin.h).
#include <deixis/plugin.h>

#include <cstdio>
#include <cstring>
#include <new>

#include "deixis/inverse_blending/inverse_blending.hpp"

namespace {

struct PluginState {
  dx_host host = nullptr;
};

void write_error(char* error, size_t capacity, const std::string& message) {
  if (error && capacity > 0) std::snprintf(error, capacity, "%s", message.c_str());
}

glm::vec3 to_glm(const dx_vec3& v) { return {v.x, v.y, v.z}; }
glm::quat to_glm(const dx_quat& q) { return glm::quat(q.w, q.x, q.y, q.z); }

dx_result invoke_blend_inverse(void*, const void* args_ptr, void* results_ptr, char* error, size_t capacity) {
  try {
    const auto* args = static_cast<const dx_blend_inverse_args*>(args_ptr);
    auto* results = static_cast<dx_blend_inverse_results*>(results_ptr);
    if (!args || !results || args->struct_size < sizeof(dx_blend_inverse_args) ||
        results->struct_size < sizeof(dx_blend_inverse_results)) {
      write_error(error, capacity, "blend.inverse: args or results missing or too small (struct_size)");
      return DX_INVALID_ARGUMENT;
    }
    const dx_skeleton_view& sv = args->skeleton;
    if (sv.joint_count == 0 || !sv.parents || !sv.rest_translations || !sv.rest_rotations || !args->examples ||
        args->example_count == 0) {
      write_error(error, capacity, "blend.inverse: skeleton or examples missing");
      return DX_INVALID_ARGUMENT;
    }
    dx::Skeleton skeleton;
    for (uint32_t j = 0; j < sv.joint_count; ++j) {
      skeleton.joint_names.push_back(sv.joint_names && sv.joint_names[j] ? sv.joint_names[j] : "joint" + std::to_string(j));
      skeleton.parents.push_back(sv.parents[j]);
      dx::Transform t;
      t.translation = to_glm(sv.rest_translations[j]);
      t.rotation = to_glm(sv.rest_rotations[j]);
      if (sv.rest_scales) t.scale = to_glm(sv.rest_scales[j]);
      skeleton.rest_local.push_back(t);
    }
    std::vector<dx::Motion> motions(args->example_count);
    std::vector<const dx::Motion*> pointers;
    for (uint32_t i = 0; i < args->example_count; ++i) {
      const dx_motion_view& mv = args->examples[i];
      if (mv.joint_count != sv.joint_count || !mv.rotations || !mv.root_translations) {
        write_error(error, capacity, "blend.inverse: example " + std::to_string(i) + " does not match the skeleton");
        return DX_INVALID_ARGUMENT;
      }
      dx::Motion& m = motions[i];
      m.name = "example" + std::to_string(i);
      m.frame_rate = mv.frame_rate;
      m.resize(mv.frame_count, mv.joint_count);
      for (uint32_t f = 0; f < mv.frame_count; ++f) m.root_translations[f] = to_glm(mv.root_translations[f]);
      for (size_t k = 0; k < m.rotations.size(); ++k) m.rotations[k] = to_glm(mv.rotations[k]);
      pointers.push_back(&m);
    }
    dx::blend::ArmJoints arm{args->clavicle, args->upper_arm, args->forearm, args->hand,
                             args->pointer_base, args->pointer_tip, args->head};
    auto prepared = dx::blend::prepare_cluster(skeleton, arm, pointers, args->stroke_frame, args->tip_offset);
    if (!prepared) {
      write_error(error, capacity, "blend.inverse: " + prepared.error().message);
      return DX_INVALID_ARGUMENT;
    }
    dx::blend::SolveOptions options;
    if (args->units_per_metre > 0.0f) options.units_per_metre = args->units_per_metre;
    if (args->cone_half_angle_deg > 0.0f) options.cone_half_angle_deg = args->cone_half_angle_deg;
    if (args->max_iterations > 0) options.max_iterations = static_cast<int>(args->max_iterations);
    options.origin = args->origin == 1 ? dx::blend::ConeOrigin::Eyes : dx::blend::ConeOrigin::Shoulder;
    options.tip_offset = args->tip_offset;
    auto solved = dx::blend::solve(*prepared, to_glm(args->target), options);
    if (!solved) {
      write_error(error, capacity, "blend.inverse: " + solved.error().message);
      return DX_INVALID_ARGUMENT;
    }
    const dx::blend::SolveResult& r = *solved;
    const size_t frames = r.motion.frame_count();
    dx_motion_buffer& out = results->motion;
    if (out.frame_capacity < frames || out.joint_count != sv.joint_count || !out.rotations || !out.root_translations) {
      write_error(error, capacity,
                  "blend.inverse: motion buffer holds " + std::to_string(out.frame_capacity) + " frames, " +
                      std::to_string(frames) + " needed");
      return DX_BUFFER_TOO_SMALL;
    }
    for (size_t f = 0; f < frames; ++f) {
      const glm::vec3 t = r.motion.root_translations[f];
      out.root_translations[f] = {t.x, t.y, t.z};
    }
    for (size_t k = 0; k < r.motion.rotations.size(); ++k) {
      const glm::quat q = r.motion.rotations[k];
      out.rotations[k] = {q.x, q.y, q.z, q.w};
    }
    out.frame_count = static_cast<uint32_t>(frames);
    out.frame_rate = r.motion.frame_rate;
    if (results->weights)
      for (uint32_t i = 0; i < args->example_count; ++i) results->weights[i] = r.weights[i];
    results->status = static_cast<uint32_t>(r.status);
    std::snprintf(results->reason, sizeof(results->reason), "%s", r.reason.c_str());
    results->iterations = static_cast<uint32_t>(r.iterations);
    results->cone_widened = r.cone_widened ? 1u : 0u;
    results->cone_half_angle_deg = r.cone_half_angle_deg;
    results->blend_error_mm = r.blend_error_mm;
    results->blend_error_deg = r.blend_error_deg;
    results->final_error_mm = r.final_error_mm;
    results->final_error_deg = r.final_error_deg;
    results->max_correction_deg = r.max_correction_deg;
    results->solve_ms = static_cast<float>(r.solve_ms);
    return DX_OK;
  } catch (const std::bad_alloc&) {
    write_error(error, capacity, "blend.inverse: out of memory");
    return DX_ERROR;
  } catch (...) {
    write_error(error, capacity, "blend.inverse: internal error");
    return DX_ERROR;
  }
}

dx_result plugin_init(const dx_host_info* host, void** out_state, char* error, size_t capacity) {
  if (!host || !out_state || !host->get_host_proc) {
    write_error(error, capacity, "inverse_blending: no host info");
    return DX_INVALID_ARGUMENT;
  }
  auto reg = reinterpret_cast<dx_register_operation_fn>(host->get_host_proc("dx_register_operation"));
  if (!reg) {
    write_error(error, capacity, "inverse_blending: host has no dx_register_operation");
    return DX_ERROR;
  }
  auto* state = new (std::nothrow) PluginState{host->host};
  if (!state) {
    write_error(error, capacity, "inverse_blending: out of memory");
    return DX_ERROR;
  }
  dx_operation_desc desc{};
  desc.struct_size = sizeof(desc);
  desc.name = "blend.inverse";
  desc.version = 1;
  desc.invoke = invoke_blend_inverse;
  desc.user_data = state;
  const dx_result r = reg(host->host, &desc);
  if (r != DX_OK) {
    write_error(error, capacity, "inverse_blending: could not register blend.inverse");
    delete state;
    return r;
  }
  *out_state = state;
  return DX_OK;
}

void plugin_shutdown(void* state) { delete static_cast<PluginState*>(state); }

}  // namespace

extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request, dx_plugin_info* info) {
  if (!request || !info || request->struct_size < sizeof(dx_negotiate_request) ||
      info->struct_size < sizeof(dx_plugin_info))
    return DX_INVALID_ARGUMENT;
  if (request->min_abi_version > DX_ABI_VERSION || request->max_abi_version < DX_ABI_VERSION) return DX_ABI_MISMATCH;
  info->abi_version = DX_ABI_VERSION;
  info->kind = DX_PLUGIN_KIND_ANIMATION;
  info->name = "inverse_blending";
  info->version = "0.1.0";
  info->init = plugin_init;
  info->shutdown = plugin_shutdown;
  info->device = nullptr;
  return DX_OK;
}

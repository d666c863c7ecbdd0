// The inverse_blending plugin module: registers "blend.inverse" (version 4), "blend.prepare",
// "blend.release", "blend.loo" and "gaze.look"
// (plugins/include/deixis/plugin.h). The arm IK is the operation "ik.arm" (plugin ik, version
// 2 or newer) of whichever plugin provides it, found with dx_find_operation at call time.
#include <deixis/plugin.h>
#include <deixis/plugin_helpers.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <stdexcept>
#include <unordered_map>

#include "deixis/inverse_blending/evaluation.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace {

using dx::blend::ArmIkOutcome;
using dx::blend::ArmIkRequest;
using dx::blend::ArmIkSolver;

struct PreparedHandle;

struct PluginState {
  dx::plugin::Host host;
  // The clusters of blend.prepare not yet released (freed with the state at shutdown). A
  // handle is looked up here before use, so a stale or foreign one is refused, not followed;
  // blend.inverse holds a reference for its call, so a concurrent release cannot free it.
  std::mutex clusters_mutex;
  std::unordered_map<dx_blend_cluster, std::shared_ptr<const PreparedHandle>> clusters;

  std::shared_ptr<const PreparedHandle> find_cluster(dx_blend_cluster handle) {
    std::lock_guard lock(clusters_mutex);
    auto it = clusters.find(handle);
    return it == clusters.end() ? nullptr : it->second;
  }
};

glm::vec3 to_glm(const dx_vec3& v) { return {v.x, v.y, v.z}; }
glm::quat to_glm(const dx_quat& q) { return glm::quat(q.w, q.x, q.y, q.z); }
dx_vec3 to_dx(const glm::vec3& v) { return {v.x, v.y, v.z}; }
dx_quat to_dx(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }
dx_ray to_dx(const dx::blend::Ray& r) { return {to_dx(r.origin), to_dx(r.direction)}; }

// The plain-data cluster of an operation's args as the library's types.
struct Cluster {
  dx::Skeleton skeleton;
  std::vector<dx::Motion> motions;
  dx::blend::ArmJoints arm;

  std::vector<const dx::Motion*> pointers() const {
    std::vector<const dx::Motion*> p;
    for (const dx::Motion& m : motions) p.push_back(&m);
    return p;
  }
};

// A skeleton view over a dx::Skeleton (which must outlive it). Points into itself: never moved.
struct SkeletonViewData {
  std::vector<int32_t> parents;
  std::vector<dx_vec3> rest_translations, rest_scales;
  std::vector<dx_quat> rest_rotations;
  std::vector<const char*> joint_names;
  dx_skeleton_view view{};

  SkeletonViewData() = default;
  SkeletonViewData(const SkeletonViewData&) = delete;
  SkeletonViewData& operator=(const SkeletonViewData&) = delete;

  void make_view(const dx::Skeleton& s) {
    for (size_t j = 0; j < s.size(); ++j) {
      parents.push_back(s.parents[j]);
      rest_translations.push_back(to_dx(s.rest_local[j].translation));
      rest_rotations.push_back(to_dx(s.rest_local[j].rotation));
      rest_scales.push_back(to_dx(s.rest_local[j].scale));
      joint_names.push_back(s.joint_names[j].c_str());
    }
    view = {uint32_t(s.size()), parents.data(), rest_translations.data(), rest_rotations.data(), rest_scales.data(),
            joint_names.data()};
  }
};

// A cluster read from the views and prepared, with its own skeleton view (for ik.arm). It
// points into itself: built in place, never moved.
struct PreparedHandle {
  Cluster cluster;
  dx::blend::PreparedCluster prepared;
  SkeletonViewData skeleton_view;
  dx_skeleton_view view{};

  PreparedHandle() = default;
  PreparedHandle(const PreparedHandle&) = delete;
  PreparedHandle& operator=(const PreparedHandle&) = delete;

  // The skeleton view over this handle's own copy of the skeleton.
  void make_view() {
    skeleton_view.make_view(cluster.skeleton);
    view = skeleton_view.view;
  }
};

dx_result read_cluster(const dx_skeleton_view& sv, uint32_t example_count, const dx_motion_view* examples,
                       Cluster& out, std::string& error) {
  if (sv.joint_count == 0 || !sv.parents || !sv.rest_translations || !sv.rest_rotations || !examples ||
      example_count == 0)
    return error = "skeleton or examples missing", DX_INVALID_ARGUMENT;
  for (uint32_t j = 0; j < sv.joint_count; ++j) {
    out.skeleton.joint_names.push_back(sv.joint_names && sv.joint_names[j] ? sv.joint_names[j] : "joint" + std::to_string(j));
    out.skeleton.parents.push_back(sv.parents[j]);
    dx::Transform t;
    t.translation = to_glm(sv.rest_translations[j]);
    t.rotation = to_glm(sv.rest_rotations[j]);
    if (sv.rest_scales) t.scale = to_glm(sv.rest_scales[j]);
    out.skeleton.rest_local.push_back(t);
  }
  out.motions.resize(example_count);
  for (uint32_t i = 0; i < example_count; ++i) {
    const dx_motion_view& mv = examples[i];
    if (mv.joint_count != sv.joint_count || !mv.rotations || !mv.root_translations)
      return error = "example " + std::to_string(i) + " does not match the skeleton", DX_INVALID_ARGUMENT;
    dx::Motion& m = out.motions[i];
    m.name = "example" + std::to_string(i);
    m.frame_rate = mv.frame_rate;
    m.resize(mv.frame_count, mv.joint_count);
    for (uint32_t f = 0; f < mv.frame_count; ++f) m.root_translations[f] = to_glm(mv.root_translations[f]);
    for (size_t k = 0; k < m.rotations.size(); ++k) m.rotations[k] = to_glm(mv.rotations[k]);
  }
  return DX_OK;
}

// Reads and prepares the cluster of blend.inverse / blend.prepare args into `out` (in place).
dx_result prepare_from_views(const dx_skeleton_view& sv, uint32_t example_count, const dx_motion_view* examples,
                             uint32_t stroke_frame, const dx::blend::ArmJoints& arm, float tip_offset,
                             PreparedHandle& out, std::string& error) {
  if (dx_result r = read_cluster(sv, example_count, examples, out.cluster, error); r != DX_OK) return r;
  out.cluster.arm = arm;
  auto prepared = dx::blend::prepare_cluster(out.cluster.skeleton, arm, out.cluster.pointers(), stroke_frame, tip_offset);
  if (!prepared) return error = prepared.error().message, DX_INVALID_ARGUMENT;
  out.prepared = std::move(*prepared);
  return DX_OK;
}

// The version of "ik.arm" whose args have elbow_hinge: older ones bend about the rest-pose
// hinge guess, which flips the arm of skeletons whose elbows bend the other way.
constexpr uint32_t kIkArmVersion = 2;

dx_ik_arm_result invoke_ik_arm(const dx_operation_desc& op, const dx_ik_arm_args& args) {
  dx_ik_arm_result result{};
  result.struct_size = sizeof(result);
  char error[256] = "";
  if (op.invoke(op.user_data, &args, &result, error, sizeof(error)) != DX_OK)
    throw std::runtime_error(std::string("ik.arm: ") + error);  // the caller names what it called
  return result;
}

// Why a limited solve left the wrist short, from ik.arm's plain results: with limits its only
// unreachable case that the arm's length does not explain is the elbow's flexion range (the
// other limits choose the swivel, which never moves the wrist), so the same goal is solved
// without limits and the two bends compared. `character`: the limits given, null for the
// humanoid table. "" when the unlimited arm cannot reach either (too far: no limit to blame).
std::string elbow_limit_reason(const dx_operation_desc& op, dx_ik_arm_args args, const dx_ik_arm_result& limited,
                               const dx_ik_limits* unlimited, const dx_ik_limits* character) {
  args.limits = unlimited;
  const dx_ik_arm_result free = invoke_ik_arm(op, args);
  if (free.status == DX_IK_UNREACHABLE) return "";
  return dx::blend::elbow_limit_text(limited.elbow_flexion_deg, free.elbow_flexion_deg,
                          character ? character->elbow_flexion_min_deg : NAN, character ? character->elbow_flexion_max_deg : NAN);
}

// "ik.arm" as an ArmIkSolver: the reference (blended) posture's swivel and elbow bend, the
// humanoid limits or none. The skeleton view must outlive the solver (it lives for the call).
// `character`: the caller's arm limits (copied), or null for the humanoid table.
ArmIkSolver abi_ik_solver(const dx_operation_desc& op, const dx_skeleton_view& skeleton, bool limits,
                          const dx_ik_limits* character = nullptr) {
  auto none = std::make_shared<dx_ik_limits>();
  none->struct_size = sizeof(dx_ik_limits);
  none->enabled = 0;
  std::shared_ptr<const dx_ik_limits> own;
  if (character) {
    auto copy = std::make_shared<dx_ik_limits>(*character);
    copy->struct_size = sizeof(dx_ik_limits);  // the fields this plugin knows, as ik.arm reads them
    own = std::move(copy);
  }
  return [op, skeleton, none, own, limits](const ArmIkRequest& request) {
    std::vector<dx_quat> local(request.local_rotations.size());
    for (size_t j = 0; j < local.size(); ++j) local[j] = to_dx(request.local_rotations[j]);
    dx_ik_arm_args args{};
    args.struct_size = sizeof(args);
    args.skeleton = skeleton;
    // A request on another skeleton than the cluster's (a leg's chain: StepJob) brings its own view.
    SkeletonViewData other;
    if (request.skeleton && request.skeleton->size() != skeleton.joint_count) {
      other.make_view(*request.skeleton);
      args.skeleton = other.view;
    }
    args.shoulder = request.arm.upper_arm;
    args.elbow = request.arm.forearm;
    args.wrist = request.arm.hand;
    args.local_rotations = local.data();
    args.root_translation = to_dx(request.root_translation);
    args.goal_position = to_dx(request.wrist_position);
    args.goal_rotation = to_dx(request.wrist_rotation);
    args.use_goal_rotation = 1;
    args.keep_reference_swivel = 1;
    args.elbow_hinge = DX_IK_HINGE_REFERENCE;
    args.widen_limits_to_reference = 1;  // the blend of real examples is a posture the body takes
    const bool limited = limits && !request.unlimited;
    args.limits = limited ? own.get() : none.get();
    const dx_ik_arm_result result = invoke_ik_arm(op, args);
    request.local_rotations[request.arm.upper_arm] = to_glm(result.shoulder_rotation);
    request.local_rotations[request.arm.forearm] = to_glm(result.elbow_rotation);
    request.local_rotations[request.arm.hand] = to_glm(result.wrist_rotation);
    ArmIkOutcome outcome{result.status != DX_IK_UNREACHABLE, result.position_error, ""};
    if (!outcome.reached && limited && request.explain)
      outcome.limit = elbow_limit_reason(op, args, result, none.get(), own.get());
    return outcome;
  };
}

// The arm IK for args.ik_solver: always the operation "ik.arm" of the ik plugin (this plugin
// has no solver of its own); `operation` names the caller in the error.
// args.ik_limits (since 5) must hold every field this plugin copies; the values themselves are
// ik.arm's to check (ArmLimits::validate, its error names the field and comes back prefixed).
dx_result check_limits(const dx_ik_limits& l, std::string& error) {
  if (l.struct_size >= sizeof(dx_ik_limits)) return DX_OK;
  return error = "args.ik_limits: struct_size " + std::to_string(l.struct_size) + " is smaller than " +
                 std::to_string(sizeof(dx_ik_limits)),
         DX_INVALID_ARGUMENT;
}

dx_result choose_ik(const PluginState& state, const char* operation, uint32_t ik_solver,
                    const dx_skeleton_view& skeleton, ArmIkSolver& out, std::string& error,
                    const dx_ik_limits* limits = nullptr) {
  if (ik_solver != DX_BLEND_IK_BUILTIN && ik_solver != DX_BLEND_IK_LIMITS && ik_solver != DX_BLEND_IK_NOLIMITS)
    return error = "ik_solver " + std::to_string(ik_solver) + " is not DX_BLEND_IK_BUILTIN, _LIMITS or _NOLIMITS",
           DX_INVALID_ARGUMENT;
  dx_operation_desc ik{};
  if (!state.host.find("ik.arm", &ik))
    return error = std::string(operation) +
                   " needs the operation 'ik.arm' (the arm IK, plugin 'ik'), which no loaded plugin provides",
           DX_NOT_FOUND;
  if (ik.version < kIkArmVersion)
    return error = std::string(operation) + " needs the operation 'ik.arm' of version " +
                   std::to_string(kIkArmVersion) + " or newer (elbow_hinge); the loaded one is version " +
                   std::to_string(ik.version),
           DX_NOT_FOUND;
  // One IK, with joint limits by default: DX_BLEND_IK_BUILTIN (0) is ik.arm with the humanoid
  // table widened to the blend, as DX_BLEND_IK_LIMITS; only _NOLIMITS switches them off.
  if (limits && ik_solver != DX_BLEND_IK_NOLIMITS)
    if (dx_result r = check_limits(*limits, error); r != DX_OK) return r;
  out = abi_ik_solver(ik, skeleton, ik_solver != DX_BLEND_IK_NOLIMITS, limits);
  return DX_OK;
}

dx::blend::SolveOptions solve_options(float units_per_metre, float tip_offset) {
  dx::blend::SolveOptions options;
  if (units_per_metre > 0.0f) options.units_per_metre = units_per_metre;
  options.tip_offset = tip_offset;
  return options;
}

void write_motion(const dx::blend::SolveResult& r, dx_motion_buffer& out) {
  for (size_t f = 0; f < r.motion.frame_count(); ++f) out.root_translations[f] = to_dx(r.motion.root_translations[f]);
  for (size_t k = 0; k < r.motion.rotations.size(); ++k) out.rotations[k] = to_dx(r.motion.rotations[k]);
  out.frame_count = static_cast<uint32_t>(r.motion.frame_count());
  out.frame_rate = r.motion.frame_rate;
}

// The version-2 fields of the results.
void write_v2(const dx::blend::PreparedCluster& cluster, const dx::blend::SolveResult& r,
              dx_blend_inverse_results& results) {
  results.solve_cpu_ms = static_cast<float>(r.solve_cpu_ms);
  results.cone_apex = to_dx(r.cone_apex);
  results.cone_axis = to_dx(r.cone_axis);
  results.final_ray = to_dx(r.final_ray);
  results.history_count = 0;
  for (const dx::blend::IterationRecord& h : r.history) {
    if (!results.history || results.history_count >= results.history_capacity) break;
    results.history[results.history_count++] = {h.pointing_error_mm, h.pointing_error_deg, h.posture_error_deg,
                                                h.weight_change};
  }
  if (!results.frame_rays) return;
  for (size_t f = 0; f < r.motion.frame_count(); ++f) {
    const auto model = dx::model_matrices(*cluster.skeleton, r.motion.frame(f));
    results.frame_rays[f] = to_dx(dx::blend::pointer_ray(*cluster.skeleton, cluster.arm, model, cluster.tip_offset));
  }
}

// Since version 4: turning and gaze (args.turn, args.gaze); older callers get neither, as before.
dx_result turn_and_gaze(const dx_blend_inverse_args& args, dx::blend::SolveOptions& options, std::string& error) {
  const bool v4_args = args.struct_size >= DX_BLEND_INVERSE_ARGS_V4_SIZE;
  options.turn.enabled = false;
  options.gaze.enabled = false;
  if (!v4_args) return DX_OK;
  if (args.turn > DX_BLEND_TURN_STAY)
    return error = "turn " + std::to_string(args.turn) + " is not DX_BLEND_TURN_AUTO, _OFF or _STAY", DX_INVALID_ARGUMENT;
  if (args.gaze > DX_BLEND_GAZE_OFF)
    return error = "gaze " + std::to_string(args.gaze) + " is not DX_BLEND_GAZE_ON or _OFF", DX_INVALID_ARGUMENT;
  options.turn.enabled = args.turn != DX_BLEND_TURN_OFF;
  options.turn.turn_back = args.turn != DX_BLEND_TURN_STAY;
  options.gaze.enabled = args.gaze == DX_BLEND_GAZE_ON;
  return DX_OK;
}

// The version-4 fields of the results.
void write_v4(const dx::blend::SolveResult& r, dx_blend_inverse_results& results) {
  results.turn_deg = r.turn_deg;
  results.turn_pivot = to_dx(r.turn_pivot);
  results.turn_stepped = r.stepped ? 1u : 0u;
  results.foot_slide_mm = r.foot_slide_mm;
  results.gaze_applied = r.gaze.applied ? 1u : 0u;
  results.gaze_error_deg = r.gaze.error_deg;
  results.gaze_limited = r.gaze.limited ? 1u : 0u;
}

struct BlendInverse {
  static constexpr const char* name = "blend.inverse";
  static constexpr uint32_t version = 5;
  static constexpr size_t min_args_size = DX_BLEND_INVERSE_ARGS_V1_SIZE;
  static constexpr size_t min_results_size = DX_BLEND_INVERSE_RESULTS_V1_SIZE;
  using Args = dx_blend_inverse_args;
  using Results = dx_blend_inverse_results;

  static dx_result run(void* user_data, const Args& args, Results& results, std::string& error) {
    auto& state = *static_cast<PluginState*>(user_data);
    const bool v2_args = args.struct_size >= DX_BLEND_INVERSE_ARGS_V2_SIZE;
    const bool v3_args = args.struct_size >= DX_BLEND_INVERSE_ARGS_V3_SIZE;
    const bool v2_results = results.struct_size >= DX_BLEND_INVERSE_RESULTS_V2_SIZE;
    const bool v4_results = results.struct_size >= sizeof(Results);
    // The prepared cluster: the caller's handle (since 3), or the views copied and prepared now.
    std::shared_ptr<const PreparedHandle> handle;
    std::unique_ptr<PreparedHandle> local;
    dx_skeleton_view skeleton = args.skeleton;
    if (v3_args && args.cluster != nullptr) {
      handle = state.find_cluster(args.cluster);
      if (!handle)
        return error = "args.cluster is not a cluster of blend.prepare of this plugin (released already?)",
               DX_INVALID_ARGUMENT;
      skeleton = handle->view;
    } else {
      dx::blend::ArmJoints arm{args.clavicle, args.upper_arm, args.forearm, args.hand, args.pointer_base, args.pointer_tip, args.head};
      if (v2_args) arm.hand_axis = to_glm(args.hand_axis);
      local = std::make_unique<PreparedHandle>();
      if (dx_result r = prepare_from_views(args.skeleton, args.example_count, args.examples, args.stroke_frame, arm,
                                           args.tip_offset, *local, error);
          r != DX_OK)
        return r;
    }
    const dx::blend::PreparedCluster& prepared = handle ? handle->prepared : local->prepared;
    dx::blend::SolveOptions options = solve_options(args.units_per_metre, prepared.tip_offset);
    if (args.cone_half_angle_deg > 0.0f) options.cone_half_angle_deg = args.cone_half_angle_deg;
    if (args.max_iterations > 0) options.max_iterations = static_cast<int>(args.max_iterations);
    options.origin = args.origin == 1 ? dx::blend::ConeOrigin::Eyes : dx::blend::ConeOrigin::Shoulder;
    if (dx_result r = turn_and_gaze(args, options, error); r != DX_OK) return r;
    const uint32_t ik_solver = v2_args ? args.ik_solver : DX_BLEND_IK_BUILTIN;
    const dx_ik_limits* limits = args.struct_size >= sizeof(Args) ? args.ik_limits : nullptr;  // since 5
    if (dx_result r = choose_ik(state, name, ik_solver, skeleton, options.ik, error, limits); r != DX_OK) return r;
    dx_motion_buffer& out = results.motion;
    const size_t frames = prepared.frame_count;
    if (out.frame_capacity < frames || out.joint_count != skeleton.joint_count || !out.rotations ||
        !out.root_translations)
      return error = "motion buffer holds " + std::to_string(out.frame_capacity) + " frames of " +
                     std::to_string(out.joint_count) + " joints, " + std::to_string(frames) + " of " +
                     std::to_string(skeleton.joint_count) + " needed",
             DX_BUFFER_TOO_SMALL;
    auto solved = dx::blend::solve(prepared, to_glm(args.target), options);
    if (!solved) return error = solved.error().message, DX_INVALID_ARGUMENT;
    const dx::blend::SolveResult& r = *solved;
    write_motion(r, out);
    if (results.weights)
      for (size_t i = 0; i < r.weights.size(); ++i) results.weights[i] = r.weights[i];
    results.status = static_cast<uint32_t>(r.status);
    std::snprintf(results.reason, sizeof(results.reason), "%s", r.reason.c_str());
    results.iterations = static_cast<uint32_t>(r.iterations);
    results.cone_widened = r.cone_widened ? 1u : 0u;
    results.cone_half_angle_deg = r.cone_half_angle_deg;
    results.blend_error_mm = r.blend_error_mm;
    results.blend_error_deg = r.blend_error_deg;
    results.final_error_mm = r.final_error_mm;
    results.final_error_deg = r.final_error_deg;
    results.max_correction_deg = r.max_correction_deg;
    results.solve_ms = static_cast<float>(r.solve_ms);
    if (v2_results) write_v2(prepared, r, results);
    if (v4_results) write_v4(r, results);
    return DX_OK;
  }
};

struct BlendPrepare {
  static constexpr const char* name = "blend.prepare";
  static constexpr uint32_t version = 1;
  using Args = dx_blend_prepare_args;
  using Results = dx_blend_prepare_results;

  static dx_result run(void* user_data, const Args& args, Results& results, std::string& error) {
    auto& state = *static_cast<PluginState*>(user_data);
    results.cluster = nullptr;
    auto handle = std::make_shared<PreparedHandle>();
    dx::blend::ArmJoints arm{args.clavicle, args.upper_arm, args.forearm, args.hand, args.pointer_base, args.pointer_tip, args.head};
    arm.hand_axis = to_glm(args.hand_axis);
    if (dx_result r = prepare_from_views(args.skeleton, args.example_count, args.examples, args.stroke_frame, arm,
                                         args.tip_offset, *handle, error);
        r != DX_OK)
      return r;
    handle->make_view();
    // The handle is the object's address: unique while it lives, never dereferenced unchecked.
    auto key = reinterpret_cast<dx_blend_cluster>(handle.get());
    results.frame_count = static_cast<uint32_t>(handle->prepared.frame_count);
    results.joint_count = static_cast<uint32_t>(handle->cluster.skeleton.size());
    results.example_count = static_cast<uint32_t>(handle->cluster.motions.size());
    {
      std::lock_guard lock(state.clusters_mutex);
      state.clusters.emplace(key, std::move(handle));
    }
    results.cluster = key;
    return DX_OK;
  }
};

struct BlendRelease {
  static constexpr const char* name = "blend.release";
  static constexpr uint32_t version = 1;
  using Args = dx_blend_release_args;
  using Results = dx_blend_release_results;

  static dx_result run(void* user_data, const Args& args, Results&, std::string& error) {
    auto& state = *static_cast<PluginState*>(user_data);
    if (args.cluster == nullptr) return DX_OK;
    std::shared_ptr<const PreparedHandle> released;  // freed after the lock, when no call holds it
    std::lock_guard lock(state.clusters_mutex);
    auto it = state.clusters.find(args.cluster);
    if (it == state.clusters.end())
      return error = "args.cluster is not a cluster of blend.prepare of this plugin (released already?)",
             DX_INVALID_ARGUMENT;
    released = std::move(it->second);
    state.clusters.erase(it);
    return DX_OK;
  }
};

struct BlendLoo {
  static constexpr const char* name = "blend.loo";
  static constexpr uint32_t version = 2;
  static constexpr size_t min_results_size = DX_BLEND_LOO_RESULTS_V1_SIZE;
  using Args = dx_blend_loo_args;
  using Results = dx_blend_loo_results;

  static dx_result check_scores(const Args& args, const Results& results, std::string& error) {
    const size_t methods = std::size(dx::blend::kLooMethods);
    if (!results.methods || results.method_capacity < methods)
      return error = "results hold " + std::to_string(results.method_capacity) + " methods, " +
                     std::to_string(methods) + " needed",
             DX_BUFFER_TOO_SMALL;
    for (size_t m = 0; m < methods; ++m) {
      const dx_blend_loo_scores& s = results.methods[m];
      if (!s.rms_deg || !s.stroke_rms_deg || !s.final_error_mm || !s.solve_ms)
        return error = "score arrays of method " + std::to_string(m) + " missing", DX_INVALID_ARGUMENT;
    }
    if (args.compare_joint_count > 0 && !args.compare_joints) return error = "compare_joints missing", DX_INVALID_ARGUMENT;
    if (has_more(results))
      for (size_t m = 0; m < methods; ++m)
        if (!results.more[m].max_correction_deg || !results.more[m].jerk_ratio)
          return error = "more score arrays of method " + std::to_string(m) + " missing", DX_INVALID_ARGUMENT;
    return DX_OK;
  }

  // Version 2 results with the parallel array of more scores.
  static bool has_more(const Results& results) {
    return results.struct_size >= sizeof(Results) && results.more != nullptr;
  }

  static void write_scores(const std::vector<double>& in, float* out) {
    for (size_t k = 0; k < in.size(); ++k) out[k] = static_cast<float>(in[k]);
  }

  static dx_result run(void* user_data, const Args& args, Results& results, std::string& error) {
    const auto& state = *static_cast<const PluginState*>(user_data);
    if (dx_result r = check_scores(args, results, error); r != DX_OK) return r;
    Cluster c;
    if (dx_result r = read_cluster(args.skeleton, args.example_count, args.examples, c, error); r != DX_OK) return r;
    dx::blend::LeaveOneOutJob job;
    job.skeleton = &c.skeleton;
    job.arm = {args.clavicle, args.upper_arm, args.forearm, args.hand, args.pointer_base, args.pointer_tip, args.head};
    job.arm.hand_axis = to_glm(args.hand_axis);
    job.motions = c.pointers();
    job.stroke_frame = args.stroke_frame;
    job.compare_joints.assign(args.compare_joints, args.compare_joints + args.compare_joint_count);
    job.distance = args.distance;
    job.options = solve_options(args.units_per_metre, args.tip_offset);
    if (dx_result r = choose_ik(state, name, args.ik_solver, args.skeleton, job.options.ik, error); r != DX_OK)
      return r;
    std::map<std::string, dx::blend::MethodScores> scores;
    dx::blend::Coverage coverage;
    job.out = &scores;
    job.out_coverage = &coverage;
    if (dx::Status s = job.Run(); !s) return error = s.message(), DX_INVALID_ARGUMENT;
    if (results.struct_size >= sizeof(Results)) {
      results.coverage_axis = to_dx(coverage.axis);
      results.coverage_half_angle_deg = coverage.half_angle_deg;
      results.coverage_spread_deg = coverage.spread_deg;
    }
    results.method_count = 0;
    for (const char* method : dx::blend::kLooMethods) {
      const dx::blend::MethodScores& m = scores[method];
      if (has_more(results)) {
        dx_blend_loo_more_scores& more = results.more[results.method_count];
        write_scores(m.max_correction_deg, more.max_correction_deg);
        write_scores(m.jerk_ratio, more.jerk_ratio);
        more.not_ok_in_coverage = static_cast<uint32_t>(m.failed_in_coverage);
      }
      dx_blend_loo_scores& out = results.methods[results.method_count++];
      std::snprintf(out.method, sizeof(out.method), "%s", method);
      write_scores(m.rms_deg, out.rms_deg);
      write_scores(m.stroke_rms_deg, out.stroke_rms_deg);
      write_scores(m.final_error_mm, out.final_error_mm);
      write_scores(m.solve_ms, out.solve_ms);
      out.not_ok = static_cast<uint32_t>(m.failed);
    }
    return DX_OK;
  }
};

// Looking at a point while standing (dx_gaze_look_args in plugin.h): the pose copied into
// every frame, then LookAtPointJob.
struct GazeLook {
  static constexpr const char* name = "gaze.look";
  static constexpr uint32_t version = 1;
  using Args = dx_gaze_look_args;
  using Results = dx_gaze_look_results;

  static dx_result run(void*, const Args& args, Results& results, std::string& error) {
    Cluster c;
    if (dx_result r = read_cluster(args.skeleton, 1, &args.pose, c, error); r != DX_OK) return r;
    if (c.motions[0].frame_count() == 0) return error = "pose has no frame", DX_INVALID_ARGUMENT;
    if (args.frame_count == 0 || !(args.frame_rate > 0.0f) || !std::isfinite(args.frame_rate))
      return error = "frame_count must be 1 or more and frame_rate more than 0", DX_INVALID_ARGUMENT;
    dx_motion_buffer& out = results.motion;
    if (out.frame_capacity < args.frame_count || out.joint_count != args.skeleton.joint_count || !out.rotations ||
        !out.root_translations)
      return error = "motion buffer holds " + std::to_string(out.frame_capacity) + " frames, " +
                     std::to_string(args.frame_count) + " needed",
             DX_BUFFER_TOO_SMALL;
    const dx::blend::ArmJoints no_arm{-1, -1, -1, -1, -1, -1, args.head};
    dx::blend::LookAtPointJob job;
    job.skeleton = &c.skeleton;
    job.joints = dx::blend::find_gaze_joints(c.skeleton, no_arm);
    if (!job.joints.has_head()) return error = "the skeleton has no head joint (no humanoid \"head\")", DX_INVALID_ARGUMENT;
    job.point = to_glm(args.point);
    if (args.fade_s >= 0.0f) job.fade_s = args.fade_s;
    dx::Motion motion;
    motion.frame_rate = args.frame_rate;
    motion.resize(args.frame_count, c.skeleton.size());
    const auto pose = c.motions[0].frame_rotations(0);
    for (size_t f = 0; f < args.frame_count; ++f) {
      motion.root_translations[f] = c.motions[0].root_translations[0];
      std::copy(pose.begin(), pose.end(), motion.frame_rotations(f).begin());
    }
    dx::blend::GazeOutcome outcome;
    job.motion = &motion;
    job.out = &outcome;
    if (!job.Run()) return error = "the point or the pose is not usable (not finite?)", DX_INVALID_ARGUMENT;
    for (size_t f = 0; f < motion.frame_count(); ++f) out.root_translations[f] = to_dx(motion.root_translations[f]);
    for (size_t k = 0; k < motion.rotations.size(); ++k) out.rotations[k] = to_dx(motion.rotations[k]);
    out.frame_count = args.frame_count;
    out.frame_rate = args.frame_rate;
    results.error_deg = outcome.error_deg;
    results.limited = outcome.limited ? 1u : 0u;
    results.correction_deg = outcome.correction_deg;
    return DX_OK;
  }
};

dx_result plugin_init(const dx_host_info* info, void** out_state, char* error, size_t capacity) {
  auto state = std::unique_ptr<PluginState>(new (std::nothrow) PluginState{});
  if (!state || !out_state) {
    dx::plugin::write_error(error, capacity, "inverse_blending: out of memory or no state pointer");
    return DX_ERROR;
  }
  if (dx_result r = state->host.connect(info, error, capacity); r != DX_OK) return r;
  if (dx_result r = state->host.add<BlendInverse>(state.get(), error, capacity); r != DX_OK) return r;
  if (dx_result r = state->host.add<BlendPrepare>(state.get(), error, capacity); r != DX_OK) return r;
  if (dx_result r = state->host.add<BlendRelease>(state.get(), error, capacity); r != DX_OK) return r;
  if (dx_result r = state->host.add<BlendLoo>(state.get(), error, capacity); r != DX_OK) return r;
  if (dx_result r = state->host.add<GazeLook>(state.get(), error, capacity); r != DX_OK) return r;
  *out_state = state.release();
  return DX_OK;
}

void plugin_shutdown(void* state) { delete static_cast<PluginState*>(state); }

}  // namespace

extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request, dx_plugin_info* info) {
  return dx::plugin::negotiate(request, info,
                               {DX_PLUGIN_KIND_ANIMATION, "inverse_blending", "0.2.0", plugin_init, plugin_shutdown});
}

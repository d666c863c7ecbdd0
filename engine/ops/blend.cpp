#include "deixis/ops/blend.hpp"

#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "deixis/ops/operation.hpp"

namespace dx::ops {

Result<IkChoice> parse_ik(const std::string& name) {
  if (name == "builtin" || name == "auto") return IkChoice::Builtin;
  if (name == "limits") return IkChoice::Limits;
  if (name == "nolimits") return IkChoice::NoLimits;
  return make_error("--ik '{}': expected auto, builtin, limits or nolimits", name);
}

const char* blend_status_name(uint32_t status) {
  switch (status) {
    case DX_BLEND_OK: return "ok";
    case DX_BLEND_UNREACHABLE: return "unreachable";
    case DX_BLEND_INSUFFICIENT_EXAMPLES: return "insufficient_examples";
  }
  return "unknown";
}

namespace {

Ray from_dx(const dx_ray& r) { return {to_glm(r.origin), to_glm(r.direction)}; }

// The cluster fields blend.inverse and blend.loo share.
template <typename Args>
void fill_cluster(Args& args, const ClusterSource& source, const dx_skeleton_view& skeleton,
                  const std::vector<dx_motion_view>& examples) {
  const BlendArm& arm = source.joints;
  args.skeleton = skeleton;
  args.example_count = uint32_t(examples.size());
  args.examples = examples.data();
  args.stroke_frame = uint32_t(source.stroke_frame());
  args.clavicle = arm.clavicle;
  args.upper_arm = arm.upper_arm;
  args.forearm = arm.forearm;
  args.hand = arm.hand;
  args.pointer_base = arm.pointer_base;
  args.pointer_tip = arm.pointer_tip;
  args.head = arm.head;
  args.hand_axis = to_dx(arm.hand_axis);
  args.tip_offset = source.tip_offset;
}

// Caller-owned result buffers of one blend.inverse call.
struct BlendBuffers {
  MotionBuffer motion;
  std::vector<float> weights;
  std::vector<dx_blend_iteration> history;
  std::vector<dx_ray> rays;
  dx_blend_inverse_results results{};

  BlendBuffers(size_t frames, size_t joints, size_t examples, bool frame_rays, uint32_t max_iterations)
      : motion(frames, joints), weights(examples), history(max_iterations), rays(frame_rays ? frames : 0) {
    results.struct_size = sizeof(results);
    results.motion = motion.buffer();
    results.weights = weights.data();
    results.history = history.data();
    results.history_capacity = uint32_t(history.size());
    results.frame_rays = frame_rays ? rays.data() : nullptr;
  }

  BlendOutcome outcome() {
    motion.buffer() = results.motion;  // frame_count and frame_rate as written
    BlendOutcome o;
    o.status = results.status;
    o.reason = results.reason;
    o.weights = weights;
    o.iterations = int(results.iterations);
    for (uint32_t i = 0; i < results.history_count; ++i)
      o.history.push_back({history[i].pointing_error_mm, history[i].pointing_error_deg, history[i].posture_error_deg,
                           history[i].weight_change});
    o.cone_widened = results.cone_widened != 0;
    o.cone_half_angle_deg = results.cone_half_angle_deg;
    o.cone_apex = to_glm(results.cone_apex);
    o.cone_axis = to_glm(results.cone_axis);
    o.blend_error_mm = results.blend_error_mm;
    o.blend_error_deg = results.blend_error_deg;
    o.final_error_mm = results.final_error_mm;
    o.final_error_deg = results.final_error_deg;
    o.max_correction_deg = results.max_correction_deg;
    o.final_ray = from_dx(results.final_ray);
    if (results.frame_rays)
      for (uint32_t f = 0; f < results.motion.frame_count; ++f) o.frame_rays.push_back(from_dx(rays[f]));
    o.motion = motion.to_motion("point");
    o.solve_ms = results.solve_ms;
    o.solve_cpu_ms = results.solve_cpu_ms;
    o.turn_deg = results.turn_deg;
    o.turn_pivot = to_glm(results.turn_pivot);
    o.turn_stepped = results.turn_stepped != 0;
    o.foot_slide_mm = results.foot_slide_mm;
    o.gaze_applied = results.gaze_applied != 0;
    o.gaze_error_deg = results.gaze_error_deg;
    o.gaze_limited = results.gaze_limited != 0;
    return o;
  }
};

constexpr uint32_t kMaxIterations = 8;

}  // namespace

BlendClient::BlendClient(const PluginHost& host, std::string command, const ClusterSource& source)
    : host_(&host), command_(std::move(command)), source_(&source), skeleton_(source.skeleton()),
      motions_(source.motions) {
  prepare();
}

void BlendClient::prepare() {
  const dx_operation_desc* inverse = host_->find_operation("blend.inverse");
  if (inverse == nullptr) {
    unprepared_reason_ = "no blend.inverse";  // solve() says so with the search path
    return;
  }
  if (inverse->version < 3 || host_->find_operation("blend.prepare") == nullptr) {
    unprepared_reason_ = fmt::format("blend.inverse version {} without blend.prepare: the cluster is copied per call",
                                     inverse->version);
    return;
  }
  dx_blend_prepare_args args{};
  args.struct_size = sizeof(args);
  fill_cluster(args, *source_, skeleton_.view(), motions_.views);
  dx_blend_prepare_results results{};
  results.struct_size = sizeof(results);
  if (Status s = host_->invoke("blend.prepare", &args, &results); !s) {
    // solve() then passes the views, and blend.inverse gives the same reason for them.
    unprepared_reason_ = s.message();
    spdlog::debug("{}: {}", command_, unprepared_reason_);
    return;
  }
  cluster_ = results.cluster;
}

BlendClient::~BlendClient() {
  if (cluster_ == nullptr) return;
  dx_blend_release_args args{};
  args.struct_size = sizeof(args);
  args.cluster = cluster_;
  dx_blend_release_results results{};
  results.struct_size = sizeof(results);
  if (Status s = host_->invoke("blend.release", &args, &results); !s) spdlog::warn("{}: {}", command_, s.message());
}

dx_blend_inverse_args BlendClient::args_for(const BlendRequest& request) const {
  dx_blend_inverse_args args{};
  args.struct_size = sizeof(args);
  // The views too: an older blend.inverse reads them (and not `cluster`, beyond its struct).
  fill_cluster(args, *source_, skeleton_.view(), motions_.views);
  args.units_per_metre = source_->units_per_metre;
  args.target = to_dx(request.target);
  args.cone_half_angle_deg = request.cone_half_angle_deg;
  args.origin = request.eyes ? 1u : 0u;
  args.max_iterations = kMaxIterations;
  args.ik_solver = uint32_t(request.ik);
  args.cluster = cluster_;
  args.turn = !request.turn ? DX_BLEND_TURN_OFF : request.turn_back ? DX_BLEND_TURN_AUTO : DX_BLEND_TURN_STAY;
  args.gaze = request.gaze ? DX_BLEND_GAZE_ON : DX_BLEND_GAZE_OFF;
  args.ik_limits = request.ik_limits ? &*request.ik_limits : nullptr;  // lives as long as the request
  return args;
}

Result<BlendOutcome> BlendClient::solve(const BlendRequest& request) const {
  const dx_blend_inverse_args args = args_for(request);
  BlendBuffers buffers(source_->cluster.frame_count, source_->skeleton().size(), source_->motions.size(),
                       request.frame_rays, kMaxIterations);
  if (Status s = invoke(*host_, command_, "blend.inverse", &args, &buffers.results); !s) return s.error();
  return buffers.outcome();
}

Result<std::vector<LooScores>> run_loo(const PluginHost& host, std::string_view command, const ClusterSource& source,
                                       const LooRequest& request, LooCoverage* coverage) {
  const SkeletonData skeleton(source.skeleton());
  const MotionSet motions(source.motions);
  const std::vector<int32_t> compare(source.compare_joints.begin(), source.compare_joints.end());
  dx_blend_loo_args args{};
  args.struct_size = sizeof(args);
  fill_cluster(args, source, skeleton.view(), motions.views);
  args.units_per_metre = source.units_per_metre;
  args.ik_solver = uint32_t(request.ik);
  args.compare_joint_count = uint32_t(compare.size());
  args.compare_joints = compare.data();
  args.distance = request.distance;

  const size_t n = source.motions.size();
  constexpr size_t kArrays = 6;  // per method: the four scores, then the two of version 2
  std::vector<std::vector<float>> arrays(DX_BLEND_LOO_METHOD_COUNT * kArrays, std::vector<float>(n));
  std::vector<dx_blend_loo_scores> methods(DX_BLEND_LOO_METHOD_COUNT);
  std::vector<dx_blend_loo_more_scores> more(DX_BLEND_LOO_METHOD_COUNT);
  for (size_t m = 0; m < methods.size(); ++m) {
    methods[m].rms_deg = arrays[kArrays * m].data();
    methods[m].stroke_rms_deg = arrays[kArrays * m + 1].data();
    methods[m].final_error_mm = arrays[kArrays * m + 2].data();
    methods[m].solve_ms = arrays[kArrays * m + 3].data();
    more[m].max_correction_deg = arrays[kArrays * m + 4].data();
    more[m].jerk_ratio = arrays[kArrays * m + 5].data();
  }
  dx_blend_loo_results results{};
  results.struct_size = sizeof(results);
  results.method_capacity = uint32_t(methods.size());
  results.methods = methods.data();
  results.more = more.data();
  if (Status s = invoke(host, command, "blend.loo", &args, &results); !s) return s.error();

  const dx_operation_desc* op = host.find_operation("blend.loo");
  const bool v2 = op && op->version >= 2;  // an older plugin leaves the version-2 fields alone
  if (coverage && v2)
    *coverage = {true, glm::vec3(results.coverage_axis.x, results.coverage_axis.y, results.coverage_axis.z),
                 results.coverage_half_angle_deg, results.coverage_spread_deg};
  std::vector<LooScores> out;
  auto to_doubles = [n](const float* v) { return std::vector<double>(v, v + n); };
  for (uint32_t m = 0; m < results.method_count && m < methods.size(); ++m) {
    const dx_blend_loo_scores& s = methods[m];
    LooScores scores{std::string(s.method, strnlen(s.method, sizeof(s.method))), to_doubles(s.rms_deg),
                     to_doubles(s.stroke_rms_deg), to_doubles(s.final_error_mm), to_doubles(s.solve_ms), int(s.not_ok)};
    if (v2) {
      scores.max_correction_deg = to_doubles(more[m].max_correction_deg);
      scores.jerk_ratio = to_doubles(more[m].jerk_ratio);
      scores.not_ok_in_coverage = int(more[m].not_ok_in_coverage);
    }
    out.push_back(std::move(scores));
  }
  return out;
}

}  // namespace dx::ops

#pragma once
// Inverse blending through the operations "blend.inverse" and "blend.loo"
// (plugins/inverse_blending, docs/inverse_blending.md):
//   dx::ops::BlendClient client(host, "point", source);      // marshals and prepares the cluster once
//   dx::Result<dx::ops::BlendOutcome> r = client.solve({.target = p});
//   dx::Result<std::vector<dx::ops::LooScores>> s = dx::ops::run_loo(host, "eval loo", source, d, ik);
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/core/error.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/ops/views.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::ops {

// --ik: the plugin's own solver, or "ik.arm" with or without joint limits.
enum class IkChoice : uint32_t { Builtin = DX_BLEND_IK_BUILTIN, Limits = DX_BLEND_IK_LIMITS, NoLimits = DX_BLEND_IK_NOLIMITS };
// "builtin", "limits", "nolimits" or "auto" (the built-in solver); else an error naming the value.
Result<IkChoice> parse_ik(const std::string& name);

struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0.0f, 0.0f, 1.0f};
};

struct BlendRequest {
  glm::vec3 target{0.0f};           // model space, skeleton units
  bool eyes = false;                // cone apex at the head instead of the shoulder
  float cone_half_angle_deg = 45.0f;
  IkChoice ik = IkChoice::Builtin;
  bool frame_rays = false;          // also the finger ray at every frame
  // blend.inverse version 4 and later (older plugins neither turn nor look):
  bool turn = false;                // turn in place towards targets outside the coverage (opt-in:
                                    // coverage checks such as `demonstrate --target` keep their meaning)
  bool turn_back = true;            // and back after the stroke
  bool gaze = true;                 // the head looks at the target around the stroke
  // blend.inverse version 5 and later: the character's arm limits for ik.arm (struct_size set);
  // empty: the humanoid table. Not used with IkChoice::NoLimits.
  std::optional<dx_ik_limits> ik_limits;
};

struct BlendIteration {
  float pointing_error_mm = 0.0f;
  float pointing_error_deg = 0.0f;
  float posture_error_deg = 0.0f;
  float weight_change = 0.0f;
};

// What blend.inverse returned.
struct BlendOutcome {
  uint32_t status = DX_BLEND_OK;    // DX_BLEND_*
  std::string reason;
  std::vector<float> weights;       // one per example
  int iterations = 0;
  std::vector<BlendIteration> history;
  bool cone_widened = false;
  float cone_half_angle_deg = 0.0f;
  glm::vec3 cone_apex{0.0f};
  glm::vec3 cone_axis{0.0f, 0.0f, 1.0f};
  float blend_error_mm = 0.0f, blend_error_deg = 0.0f;
  float final_error_mm = 0.0f, final_error_deg = 0.0f;
  float max_correction_deg = 0.0f;
  Ray final_ray;                    // at the stroke
  std::vector<Ray> frame_rays;      // per frame, when asked for
  Motion motion;
  double solve_ms = 0.0;
  double solve_cpu_ms = 0.0;
  float turn_deg = 0.0f;            // body yaw at the stroke (+: to the left); 0: no turn
  glm::vec3 turn_pivot{0.0f};       // a point of the turn's vertical axis
  bool turn_stepped = false;        // the feet stepped, planted (else the body pivoted on them)
  float foot_slide_mm = 0.0f;       // largest horizontal drift of a planted foot during the turn
  bool gaze_applied = false;
  float gaze_error_deg = 0.0f;      // head forward to the target at the stroke
  bool gaze_limited = false;        // the neck's limits stopped the head short

  bool ok() const { return status == DX_BLEND_OK; }
};
// "ok", "unreachable", "insufficient_examples".
const char* blend_status_name(uint32_t status);

// A cluster marshalled once for any number of blend.inverse calls. When the plugin has
// "blend.prepare" (blend.inverse version 3 and later) the client prepares the cluster there
// once and passes the handle with every call, releasing it ("blend.release") when destroyed;
// else every call passes the views and the plugin copies and prepares them each time.
// `source` and `host` must outlive the client, and the client must be destroyed before the
// host unloads the plugin (its handle dies with the plugin).
class BlendClient {
 public:
  BlendClient(const PluginHost& host, std::string command, const ClusterSource& source);
  ~BlendClient();
  BlendClient(const BlendClient&) = delete;
  BlendClient& operator=(const BlendClient&) = delete;

  // Fails when no plugin provides blend.inverse (the error names the command and the search
  // path) or when the operation fails (its reason).
  Result<BlendOutcome> solve(const BlendRequest& request) const;

  // Whether calls use a cluster prepared by blend.prepare (else the views are copied per call).
  bool prepared() const { return cluster_ != nullptr; }
  // Why there is no prepared cluster ("" when there is one): no blend.prepare, an older
  // blend.inverse, or blend.prepare's reason.
  const std::string& unprepared_reason() const { return unprepared_reason_; }

 private:
  dx_blend_inverse_args args_for(const BlendRequest& request) const;
  void prepare();

  const PluginHost* host_;
  std::string command_;
  const ClusterSource* source_;
  SkeletonData skeleton_;
  MotionSet motions_;
  dx_blend_cluster cluster_ = nullptr;
  std::string unprepared_reason_;
};

// Per method, one score per left-out example (blend.loo).
struct LooScores {
  std::string method;
  std::vector<double> rms_deg, stroke_rms_deg, final_error_mm, solve_ms;
  int not_ok = 0;
  // blend.loo version 2 and later (empty / 0 from older plugins):
  std::vector<double> max_correction_deg;  // largest angle the final IK turns an arm joint
  std::vector<double> jerk_ratio;          // joint jerk of the result relative to the examples'
  int not_ok_in_coverage = 0;              // not ok although the target lies in the coverage
};

// The cone of the examples' stroke directions from the shoulder (blend.loo version 2).
struct LooCoverage {
  bool known = false;  // false: an older blend.loo
  glm::vec3 axis{0.0f, 0.0f, 1.0f};
  float half_angle_deg = 0.0f;
  float spread_deg = 0.0f;
};

struct LooRequest {
  float distance = 2.0f;            // skeleton units along each finger ray
  IkChoice ik = IkChoice::Builtin;
};
// The methods in report order (inverse_blending, ik_only, nearest_ik, knn_ik, coordinate_search).
Result<std::vector<LooScores>> run_loo(const PluginHost& host, std::string_view command, const ClusterSource& source,
                                       const LooRequest& request, LooCoverage* coverage = nullptr);

}  // namespace dx::ops

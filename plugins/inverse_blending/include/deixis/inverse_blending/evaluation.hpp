#pragma once
// Evaluation of inverse blending: the leave-one-out comparison with baselines on real examples
// (`deixis eval loo`, through the operation "blend.loo"). Summaries are the host's (engine/ops).
#include <map>
#include <string>
#include <vector>

#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

// Per method, one entry per left-out example.
struct MethodScores {
  std::vector<double> rms_deg;         // joint-angle RMS over compared joints and all frames
  std::vector<double> stroke_rms_deg;  // the same at the stroke frame
  std::vector<double> final_error_mm;  // finger ray to target, at the stroke
  std::vector<double> solve_ms;
  std::vector<double> max_correction_deg;  // largest angle the final IK turns an arm joint (0: no IK)
  std::vector<double> jerk_ratio;      // jerk_rms of the synthesized motion / mean jerk_rms of the examples used
  int failed = 0;                      // status other than ok
  int failed_in_coverage = 0;          // of those, targets inside the other examples' coverage
};



// The methods compared, in report order.
inline const char* const kLooMethods[] = {"inverse_blending", "ik_only", "nearest_ik", "knn_ik", "coordinate_search"};

// Leave-one-out: for each example k, synthesize from the others towards its own stroke target
// (the point `distance` along its finger ray at the stroke, skeleton units) with every method,
// and compare with example k:
//   inverse_blending   solve() (cone, weight iteration, IK, fade);
//   ik_only            the cluster's mean motion (equal weights) + the same IK and fade;
//   nearest_ik         the example whose stroke wrist is nearest the cone axis in angle + IK;
//   knn_ik             k = 3 nearest by that angle, weights 1/d_i - 1/d_(k+1) normalised
//                      (Kovar & Gleicher 2004) + IK;
//   coordinate_search  weights by coordinate descent on the plain blend's pointing error at the
//                      stroke, no IK (SmartBody's inverse interpolation).
struct LeaveOneOutJob {
  const Skeleton* skeleton = nullptr;      // input
  ArmJoints arm;                           // input
  std::vector<const Motion*> motions;      // input, time-aligned
  size_t stroke_frame = 0;                 // input
  std::vector<int> compare_joints;         // input: arm, spine and head joints
  float distance = 2.0f;                   // input, skeleton units
  SolveOptions options;                    // input (units_per_metre, ik...)
  std::map<std::string, MethodScores>* out = nullptr;  // output
  Coverage* out_coverage = nullptr;        // output, may be null: the whole cluster's coverage

  Status Run() const;  // an error names the example and the reason
};

// Joint-angle RMS (degrees) between two motions over `joints`, all frames or one frame.
double rms_deg(const Motion& a, const Motion& b, std::span<const int> joints);
double frame_rms_deg(const Motion& a, const Motion& b, std::span<const int> joints, size_t frame);

// Root-mean-square joint jerk (third time derivative of the joint rotations, rad/s^3) over
// `joints` and all frames: the angular velocity is the log of consecutive local rotations,
// differenced twice more. Smoothness: a motion jerkier than its examples looks unnatural.
double jerk_rms(const Motion& motion, std::span<const int> joints);

// Coordinate descent on weights (the coordinate_search baseline); starts from `weights`.
void coordinate_search(const PreparedCluster& cluster, const glm::vec3& target, std::span<float> weights);

}  // namespace dx::blend

#pragma once
// A gesture cluster from the gesture database, made ready for the blend operations: the
// aligned motions of the requested arm (mirrored from the demonstrated arm through
// "motion.mirror" when needed), the arm joints and finger-ray model from the cluster's pointer
// rig, the joints compared by `eval loo`, and the skeleton's units. Engine side: it uses
// engine/gesture and engine/anim only, and reaches plugins through the host.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/gesture/cluster.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::ops {

// Joints of the pointing arm (skeleton indices, -1 when absent), as blend.inverse takes them.
struct BlendArm {
  int clavicle = -1;
  int upper_arm = -1;
  int forearm = -1;
  int hand = -1;
  int pointer_base = -1;  // index finger, with pointer_tip: the finger ray
  int pointer_tip = -1;
  int head = -1;
  glm::vec3 hand_axis{0.0f};  // no finger: the pointing axis in the hand's frame
};

struct ClusterSource {
  GestureCluster cluster;              // as stored
  Arm arm = Arm::kRight;               // the arm the motions below point with
  bool mirrored = false;               // motions mirrored from cluster.arm
  std::vector<Motion> motions;         // time-aligned, one per example
  std::vector<std::string> example_names;
  BlendArm joints;
  float tip_offset = -1.0f;            // skeleton units (no finger) or finger extension
  float units_per_metre = 1.0f;        // 100 when the skeleton is in centimetres
  std::vector<int> compare_joints;     // arm, spine and head joints (eval loo)
  glm::vec3 shoulder_at_stroke{0.0f};  // mean model-space shoulder at the stroke

  size_t stroke_frame() const { return cluster.stroke_frame; }
  const Skeleton& skeleton() const { return cluster.skeleton; }
};

// Centimetre skeletons are recognised by their arm: longer than 3 units cannot be metres.
float units_per_metre_for_arm(float arm_length);

// Builds the source from a loaded cluster; `arm` (nullopt: the cluster's own) chooses the
// pointing arm, mirroring the cluster through `host` when it is the other one (`command`
// names the caller in the missing-operation error).
Result<std::unique_ptr<ClusterSource>> make_cluster_source(const PluginHost& host, std::string_view command,
                                                           GestureCluster cluster, std::optional<Arm> arm = std::nullopt);

// Opens the database read-only and loads `cluster_name`; errors name the file and cluster.
Result<std::unique_ptr<ClusterSource>> load_cluster_source(const PluginHost& host, std::string_view command,
                                                           const std::string& db_path, const std::string& cluster_name,
                                                           std::optional<Arm> arm = std::nullopt);

}  // namespace dx::ops

#pragma once
// A gesture cluster from the gesture database, made ready for inverse blending: the aligned
// motions of the requested arm (mirrored from the demonstrated arm when needed, plugins/mirror),
// the arm joints and finger-ray model from the cluster's pointer rig, the joints compared by
// `eval loo`, and the skeleton's units. Library deixis_blend_source (commands and tests).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "deixis/gesture/cluster.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

struct ClusterSource {
  GestureCluster cluster;              // as stored
  Arm arm = Arm::kRight;               // the arm the motions below point with
  bool mirrored = false;               // motions mirrored from cluster.arm
  std::vector<Motion> motions;         // time-aligned, one per example
  std::vector<std::string> example_names;
  ArmJoints joints;
  float tip_offset = -1.0f;            // skeleton units (no finger) or finger extension
  float units_per_metre = 1.0f;        // 100 when the skeleton is in centimetres
  std::vector<int> compare_joints;     // arm, spine and head joints (eval loo)
  PreparedCluster prepared;            // points into `motions` and `cluster.skeleton`

  std::vector<const Motion*> motion_pointers() const;
};

// Centimetre skeletons are recognised by their arm: longer than 3 units cannot be metres.
float units_per_metre_for_arm(float arm_length);

// Builds the source from a loaded cluster; `arm` (nullopt: the cluster's own) chooses the
// pointing arm, mirroring the cluster when it is the other one. Returned by pointer because
// `prepared` points into it.
Result<std::unique_ptr<ClusterSource>> make_cluster_source(GestureCluster cluster, std::optional<Arm> arm = std::nullopt);

// Opens the database read-only and loads `cluster_name`; errors name the file and cluster.
Result<std::unique_ptr<ClusterSource>> load_cluster_source(const std::string& db_path, const std::string& cluster_name,
                                                           std::optional<Arm> arm = std::nullopt);

}  // namespace dx::blend

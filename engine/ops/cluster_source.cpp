// Gesture clusters from the database, ready for blend.inverse / blend.loo.
#include "deixis/ops/cluster_source.hpp"

#include <algorithm>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/humanoid.hpp"
#include "deixis/gesture/database.hpp"
#include "deixis/ops/mirror.hpp"

namespace dx::ops {

float units_per_metre_for_arm(float arm_length) { return arm_length > 3.0f ? 100.0f : 1.0f; }

namespace {

std::vector<int> compare_joints_of(const Skeleton& skeleton, const BlendArm& arm) {
  std::vector<int> joints;
  auto add = [&joints](int j) {
    if (j >= 0 && std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
  };
  for (int j : {arm.clavicle, arm.upper_arm, arm.forearm, arm.hand}) add(j);
  if (auto mapping = map_humanoid(skeleton); mapping.ok()) {
    for (const char* role : {"spine", "chest", "upperChest", "neck", "head"})
      if (auto j = mapping->joint(role)) add(*j);
  } else {
    // No humanoid mapping: the hand's ancestors above the arm (clavicle, chest, spine).
    for (int j = skeleton.parents[arm.upper_arm]; j >= 0; j = skeleton.parents[j]) add(j);
  }
  return joints;
}

// The arm joints and finger-ray model of the pointer rig.
void take_rig(const PointerRig& rig, const Skeleton& skeleton, ClusterSource& source) {
  const GestureArmJoints& chain = rig.chain;
  BlendArm& joints = source.joints;
  joints.clavicle = chain.shoulder;
  joints.upper_arm = chain.upper_arm;
  joints.forearm = chain.lower_arm;
  joints.hand = chain.hand;
  if (rig.uses_finger) {
    joints.pointer_base = chain.index_proximal;
    joints.pointer_tip = chain.index_tip >= 0 ? chain.index_tip : chain.index_distal;
    source.tip_offset = 0.0f;
    if (chain.index_tip < 0 && chain.index_intermediate >= 0)  // the distal phalanx, as the rig extends it
      source.tip_offset = rig.distal_extension * glm::length(skeleton.rest_local[chain.index_distal].translation);
  } else {
    joints.hand_axis = rig.hand_axis_local;
    source.tip_offset = rig.hand_tip_offset;
  }
  if (auto mapping = map_humanoid(skeleton); mapping.ok())
    if (auto head = mapping->joint("head")) joints.head = *head;
  source.units_per_metre = units_per_metre_for_arm(rig.arm_length);
}

glm::vec3 mean_shoulder(const Skeleton& skeleton, const std::vector<Motion>& motions, size_t frame, int joint) {
  glm::vec3 sum(0.0f);
  for (const Motion& m : motions) sum += glm::vec3(model_matrices(skeleton, m.frame(frame))[size_t(joint)][3]);
  return motions.empty() ? sum : sum / float(motions.size());
}

}  // namespace

Result<std::unique_ptr<ClusterSource>> make_cluster_source(const PluginHost& host, std::string_view command,
                                                           GestureCluster cluster, std::optional<Arm> arm) {
  auto source = std::make_unique<ClusterSource>();
  source->cluster = std::move(cluster);
  const GestureCluster& c = source->cluster;
  if (c.examples.empty()) return make_error("cluster '{}': no examples", c.name);
  if (c.stroke_frame >= c.frame_count) return make_error("cluster '{}': stroke frame past the last frame", c.name);
  source->arm = arm.value_or(c.arm);
  source->mirrored = source->arm != c.arm;
  for (const GestureExample& e : c.examples) {
    source->motions.push_back(e.motion);
    source->example_names.push_back(e.name);
  }
  if (source->mirrored) {
    auto mirrored = mirror_motions(host, command, c.skeleton, source->motions);
    if (!mirrored)
      return make_error("cluster '{}': mirroring to the {} arm: {}", c.name, arm_name(source->arm), mirrored.error().message);
    source->motions = std::move(*mirrored);
  }
  auto rig = make_pointer_rig(c.skeleton, source->arm, c.pointing);
  if (!rig) return make_error("cluster '{}': {}", c.name, rig.error().message);
  take_rig(*rig, c.skeleton, *source);
  source->compare_joints = compare_joints_of(c.skeleton, source->joints);
  source->shoulder_at_stroke = mean_shoulder(c.skeleton, source->motions, c.stroke_frame, source->joints.upper_arm);
  return source;
}

Result<std::unique_ptr<ClusterSource>> load_cluster_source(const PluginHost& host, std::string_view command,
                                                           const std::string& db_path, const std::string& cluster_name,
                                                           std::optional<Arm> arm) {
  auto db = GestureDatabase::open(db_path, DbOpenMode::kReadOnly);
  if (!db) return db.error();
  auto cluster = db->load_cluster(cluster_name);
  if (!cluster) return cluster.error();
  return make_cluster_source(host, command, std::move(*cluster), arm);
}

}  // namespace dx::ops

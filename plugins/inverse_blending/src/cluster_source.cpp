// Gesture clusters from the database, ready for the solver.
#include "deixis/inverse_blending/cluster_source.hpp"

#include "deixis/anim/humanoid.hpp"
#include "deixis/gesture/database.hpp"

#if DEIXIS_HAVE_MIRROR
#include "motion_mirror.hpp"
#endif

namespace dx::blend {

std::vector<const Motion*> ClusterSource::motion_pointers() const {
  std::vector<const Motion*> p;
  for (const Motion& m : motions) p.push_back(&m);
  return p;
}

float units_per_metre_for_arm(float arm_length) { return arm_length > 3.0f ? 100.0f : 1.0f; }

namespace {

std::vector<int> compare_joints_of(const Skeleton& skeleton, const ArmJoints& arm, Arm side) {
  std::vector<int> joints;
  auto add = [&joints](int j) {
    if (j >= 0 && std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
  };
  add(arm.clavicle);
  add(arm.upper_arm);
  add(arm.forearm);
  add(arm.hand);
  if (auto mapping = map_humanoid(skeleton); mapping.ok()) {
    for (const char* role : {"spine", "chest", "upperChest", "neck", "head"})
      if (auto j = mapping->joint(role)) add(*j);
    (void)side;
  } else {
    // No humanoid mapping: the hand's ancestors above the arm (clavicle, chest, spine).
    for (int j = skeleton.parents[arm.upper_arm]; j >= 0; j = skeleton.parents[j]) add(j);
  }
  return joints;
}

}  // namespace

Result<std::unique_ptr<ClusterSource>> make_cluster_source(GestureCluster cluster, std::optional<Arm> arm) {
  auto source = std::make_unique<ClusterSource>();
  source->cluster = std::move(cluster);
  const GestureCluster& c = source->cluster;
  if (c.examples.empty()) return make_error("cluster '{}': no examples", c.name);
  source->arm = arm.value_or(c.arm);
  source->mirrored = source->arm != c.arm;
  for (const GestureExample& e : c.examples) {
    source->motions.push_back(e.motion);
    source->example_names.push_back(e.name);
  }
  if (source->mirrored) {
#if DEIXIS_HAVE_MIRROR
    auto mirrored = mirror_motions(c.skeleton, source->motions);
    if (!mirrored)
      return make_error("cluster '{}': mirroring to the {} arm: {}", c.name, arm_name(source->arm), mirrored.error().message);
    source->motions = std::move(*mirrored);
#else
    return make_error("cluster '{}': the {} arm needs mirroring, and deixis_mirror was not built", c.name,
                      arm_name(source->arm));
#endif
  }
  auto rig = make_pointer_rig(c.skeleton, source->arm, c.pointing);
  if (!rig) return make_error("cluster '{}': {}", c.name, rig.error().message);
  const GestureArmJoints& chain = rig->chain;
  ArmJoints& joints = source->joints;
  joints.clavicle = chain.shoulder;
  joints.upper_arm = chain.upper_arm;
  joints.forearm = chain.lower_arm;
  joints.hand = chain.hand;
  if (rig->uses_finger) {
    joints.pointer_base = chain.index_proximal;
    joints.pointer_tip = chain.index_tip >= 0 ? chain.index_tip : chain.index_distal;
    source->tip_offset = 0.0f;
    if (chain.index_tip < 0 && chain.index_intermediate >= 0)  // the distal phalanx, as the rig extends it
      source->tip_offset = rig->distal_extension * glm::length(c.skeleton.rest_local[chain.index_distal].translation);
  } else {
    joints.hand_axis = rig->hand_axis_local;
    source->tip_offset = rig->hand_tip_offset;
  }
  if (auto mapping = map_humanoid(c.skeleton); mapping.ok())
    if (auto head = mapping->joint("head")) joints.head = *head;
  source->units_per_metre = units_per_metre_for_arm(rig->arm_length);
  source->compare_joints = compare_joints_of(c.skeleton, joints, source->arm);
  auto prepared = prepare_cluster(c.skeleton, joints, source->motion_pointers(), c.stroke_frame, source->tip_offset);
  if (!prepared) return make_error("cluster '{}': {}", c.name, prepared.error().message);
  source->prepared = std::move(*prepared);
  return source;
}

Result<std::unique_ptr<ClusterSource>> load_cluster_source(const std::string& db_path, const std::string& cluster_name,
                                                           std::optional<Arm> arm) {
  auto db = GestureDatabase::open(db_path, DbOpenMode::kReadOnly);
  if (!db) return db.error();
  auto cluster = db->load_cluster(cluster_name);
  if (!cluster) return cluster.error();
  return make_cluster_source(std::move(*cluster), arm);
}

}  // namespace dx::blend

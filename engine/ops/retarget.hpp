#pragma once
// Gesture clusters on another character, through the operation "motion.retarget"
// (plugins/retarget, docs/retargeting.md):
//   auto character = dx::ops::load_retarget_character("some.vrm");
//   dx::ops::RetargetedClusters cache;
//   auto cluster = cache.get(host, "point", stored_cluster, *character);  // once per pair
// Engine side: roles come from engine/anim's humanoid table (VRM extension, names, mapping
// file), the motion work is the plugin's.
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <tuple>

#include "deixis/anim/humanoid.hpp"
#include "deixis/gesture/cluster.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::ops {

// A character to retarget to: its skeleton and how to find its humanoid roles.
struct RetargetCharacter {
  std::string file;          // named in the errors
  Skeleton skeleton;
  HumanoidOptions humanoid;  // VRM extension of the file, optional mapping file
};

// The skeleton and VRM data of a .glb / .gltf / .vrm (no meshes, no animations kept);
// `mapping_file` (optional) overrides roles as in `deixis info --mapping`.
Result<RetargetCharacter> load_retarget_character(const std::string& path, const std::string& mapping_file = "");

// The same skeleton: equal joint names, parents and rest transforms (then no retargeting).
bool same_skeleton(const Skeleton& a, const Skeleton& b);

struct RetargetReport {
  bool retargeted = false;        // false: the character's skeleton is the cluster's
  size_t roles = 0;               // roles that drive a joint of the character
  float translation_scale = 1.0f; // character leg length / cluster skeleton leg length
  double ms = 0.0;                // wall time of the retargeting
};

// `cluster` as demonstrated by `character`: every example retargeted (motion.retarget), its
// stroke metadata found again on the character, the character's skeleton with each role's
// joint renamed to the role ("rightUpperArm") and the joints below a sided role named after it
// ("rightIndexDistal_end1"), so every name-based consumer (pointer rig, mirroring, the blend
// plugin's feet and neck) finds the roles the VRM extension or mapping file gave. The
// cluster itself when the skeletons are the same. Fails naming the file and the first
// required humanoid role the character (or the cluster's skeleton) lacks.
Result<GestureCluster> retarget_cluster(const PluginHost& host, std::string_view command, const GestureCluster& cluster,
                                        const RetargetCharacter& character, RetargetReport* report = nullptr);

// Motions of `from` carried onto the skeleton `to` (named `to_name` in the errors) by the
// humanoid roles they share, through motion.retarget: a demonstration on one character stored
// on the cluster's skeleton. The roles (and the operation) are checked even when `motions` is
// empty, so a caller can find out at once; errors name the file and the missing role.
Result<std::vector<Motion>> retarget_motions(const PluginHost& host, std::string_view command,
                                             const RetargetCharacter& from, const Skeleton& to,
                                             const std::string& to_name, std::span<const Motion> motions);

// Retargeted clusters kept per (cluster content, character file): a cluster reloaded
// unchanged is not retargeted again.
class RetargetedClusters {
 public:
  Result<const GestureCluster*> get(const PluginHost& host, std::string_view command, const GestureCluster& cluster,
                                    const RetargetCharacter& character);
  // The report of the cluster get() returned last (a cached one's from when it was made).
  const RetargetReport& last_report() const { return last_report_; }
  size_t retarget_count() const { return retarget_count_; }  // times motion.retarget ran

 private:
  using Key = std::tuple<std::string, std::string, uint64_t>;  // cluster name, character file, content hash
  struct Entry {
    std::unique_ptr<GestureCluster> cluster;
    RetargetReport report;
  };
  std::map<Key, Entry> clusters_;
  RetargetReport last_report_;
  size_t retarget_count_ = 0;
};

// load_cluster_source (cluster_source.hpp) for a character: the stored cluster retargeted to
// `character` through `cache` first (nullptr: the cluster's own skeleton), then made a source
// for `arm` (mirrored on the character's skeleton when needed).
Result<std::unique_ptr<ClusterSource>> load_cluster_source_for(const PluginHost& host, std::string_view command,
                                                               const std::string& db_path, const std::string& cluster_name,
                                                               const RetargetCharacter* character,
                                                               RetargetedClusters& cache,
                                                               std::optional<Arm> arm = std::nullopt);

}  // namespace dx::ops

// Gesture clusters retargeted to another character through "motion.retarget".
#include "deixis/ops/retarget.hpp"

#include <chrono>
#include <cstring>
#include <map>
#include <vector>

#include "deixis/asset/gltf_import.hpp"
#include "deixis/gesture/database.hpp"
#include "deixis/ops/operation.hpp"
#include "deixis/ops/views.hpp"

namespace dx::ops {
namespace {

bool near(const glm::vec3& a, const glm::vec3& b) { return glm::length(a - b) <= 1e-5f * (1.0f + glm::length(a)); }
bool near(const glm::quat& a, const glm::quat& b) { return std::fabs(glm::dot(a, b)) >= 1.0f - 1e-6f; }

// The roles of `skeleton`, or the error naming the first required one it lacks.
Result<HumanoidMapping> required_roles(const Skeleton& skeleton, const HumanoidOptions& options, const std::string& who,
                                       const std::string& purpose) {
  auto mapping = map_humanoid(skeleton, options);
  if (!mapping) return make_error("{}: humanoid roles: {}", who, mapping.error().message);
  if (!mapping->missing_required.empty())
    return make_error("{}: no joint has the humanoid role '{}', which {} needs (roles come from "
                      "the VRM humanoid extension, the joint names or a mapping file; `deixis info` lists them)",
                      who, mapping->missing_required.front(), purpose);
  return mapping;
}

std::vector<dx_retarget_role> shared_roles(const HumanoidMapping& source, const HumanoidMapping& target) {
  std::vector<dx_retarget_role> roles;
  for (std::string_view role : humanoid_role_names()) {  // static names: the views outlive the call
    auto s = source.joint(role);
    auto t = target.joint(role);
    if (s && t) roles.push_back({role.data(), int32_t(*s), int32_t(*t)});
  }
  return roles;
}

Result<std::vector<Motion>> invoke_retarget(const PluginHost& host, std::string_view command, const Skeleton& source,
                                            const Skeleton& target, const std::vector<dx_retarget_role>& roles,
                                            std::span<const Motion> motions, RetargetReport& report) {
  if (auto op = require_operation(host, command, "motion.retarget"); !op) return op.error();
  const SkeletonData source_data(source), target_data(target);
  const MotionSet set(motions);
  std::vector<MotionBuffer> buffers;
  buffers.reserve(motions.size());
  for (const Motion& m : motions) buffers.emplace_back(m.frame_count(), target.size());
  std::vector<dx_motion_buffer> outs;
  for (MotionBuffer& b : buffers) outs.push_back(b.buffer());
  dx_retarget_args args{};
  args.struct_size = sizeof(args);
  args.source = source_data.view();
  args.target = target_data.view();
  args.roles = roles.data();
  args.role_count = uint32_t(roles.size());
  args.motions = set.views.data();
  args.motion_count = uint32_t(set.views.size());
  dx_retarget_result result{};
  result.struct_size = sizeof(result);
  result.out = outs.data();
  if (Status s = host.invoke("motion.retarget", &args, &result); !s) return s.error();
  report.translation_scale = result.translation_scale;
  report.roles = result.roles_used;
  std::vector<Motion> out;
  for (size_t i = 0; i < buffers.size(); ++i) {
    buffers[i].buffer() = outs[i];  // frame_count and rate as the operation wrote them
    out.push_back(buffers[i].to_motion(motions[i].name));
  }
  return out;
}

// FNV-1a, eight bytes a step, over what retargeting reads of a cluster.
uint64_t content_hash(const GestureCluster& cluster) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    size_t i = 0;
    for (; i + 8 <= size; i += 8) {
      uint64_t word = 0;
      std::memcpy(&word, p + i, 8);
      h = (h ^ word) * 1099511628211ull;
    }
    for (; i < size; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  for (const std::string& name : cluster.skeleton.joint_names) mix(name.data(), name.size());
  mix(cluster.skeleton.rest_local.data(), cluster.skeleton.rest_local.size() * sizeof(Transform));
  for (const GestureExample& e : cluster.examples) {
    mix(e.name.data(), e.name.size());
    mix(e.motion.rotations.data(), e.motion.rotations.size() * sizeof(glm::quat));
    mix(e.motion.root_translations.data(), e.motion.root_translations.size() * sizeof(glm::vec3));
  }
  return h;
}

}  // namespace

Result<RetargetCharacter> load_retarget_character(const std::string& path, const std::string& mapping_file) {
  GltfImportOptions options;
  options.load_animations = false;
  options.decode_images = false;
  auto model = load_gltf(path, options);
  if (!model) return make_error("{}: {}", path, model.error().message);
  RetargetCharacter character;
  character.file = path;
  character.skeleton = std::move(model->skeleton);
  character.humanoid = humanoid_options_from_extras(model->extras);
  character.humanoid.mapping_file = mapping_file;
  return character;
}

bool same_skeleton(const Skeleton& a, const Skeleton& b) {
  if (a.joint_names != b.joint_names || a.parents != b.parents) return false;
  for (size_t j = 0; j < a.size(); ++j) {
    const Transform &ra = a.rest_local[j], &rb = b.rest_local[j];
    if (!near(ra.translation, rb.translation) || !near(ra.rotation, rb.rotation) || !near(ra.scale, rb.scale)) return false;
  }
  return true;
}

Result<GestureCluster> retarget_cluster(const PluginHost& host, std::string_view command, const GestureCluster& cluster,
                                        const RetargetCharacter& character, RetargetReport* report) {
  RetargetReport local_report;
  RetargetReport& out_report = report ? *report : local_report;
  out_report = {};
  if (same_skeleton(cluster.skeleton, character.skeleton)) return cluster;
  const auto start = std::chrono::steady_clock::now();
  const std::string purpose = fmt::format("retargeting cluster '{}'", cluster.name);
  auto source_roles = required_roles(cluster.skeleton, {}, fmt::format("cluster '{}' (skeleton '{}')", cluster.name,
                                                                       cluster.skeleton_name), purpose);
  if (!source_roles) return source_roles.error();
  auto target_roles = required_roles(character.skeleton, character.humanoid, character.file, purpose);
  if (!target_roles) return target_roles.error();
  const Skeleton named = role_named_skeleton(character.skeleton, *target_roles);
  if (Status s = check_names_keep_roles(named, *target_roles, character.file); !s) return s.error();

  std::vector<Motion> motions;
  for (const GestureExample& e : cluster.examples) motions.push_back(e.motion);
  auto retargeted = invoke_retarget(host, command, cluster.skeleton, named, shared_roles(*source_roles, *target_roles),
                                    motions, out_report);
  if (!retargeted) return make_error("{}: retargeting cluster '{}': {}", character.file, cluster.name, retargeted.error().message);

  GestureCluster out = cluster;
  out.skeleton = named;
  out.skeleton_name = character.file;
  // A hand axis or tip offset set for the old skeleton's hand frame and units means nothing here.
  out.pointing.hand_axis = glm::vec3(0.0f);
  out.pointing.hand_tip_offset = -1.0f;
  auto rig = make_pointer_rig(named, out.arm, out.pointing);
  if (!rig) return make_error("{}: {}", character.file, rig.error().message);
  for (size_t i = 0; i < out.examples.size(); ++i) {
    GestureExample& e = out.examples[i];
    e.skeleton = named;
    e.motion = std::move((*retargeted)[i]);
    e.source = e.motion;  // the aligned motion stands for the source: synthesis reads only that
    e.source_stroke_time_s = out.stroke_time_s();
    e.stroke = pointing_at(named, *rig, e.motion, out.stroke_time_s());
  }
  out_report.retargeted = true;
  out_report.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

Result<std::vector<Motion>> retarget_motions(const PluginHost& host, std::string_view command,
                                             const RetargetCharacter& from, const Skeleton& to,
                                             const std::string& to_name, std::span<const Motion> motions) {
  const std::string purpose = fmt::format("retargeting to '{}'", to_name);
  auto source_roles = required_roles(from.skeleton, from.humanoid, from.file, purpose);
  if (!source_roles) return source_roles.error();
  auto target_roles = required_roles(to, {}, to_name, purpose);
  if (!target_roles) return target_roles.error();
  if (auto op = require_operation(host, command, "motion.retarget"); !op) return op.error();
  if (motions.empty()) return std::vector<Motion>();
  RetargetReport report;
  auto carried = invoke_retarget(host, command, from.skeleton, to, shared_roles(*source_roles, *target_roles), motions, report);
  if (!carried) return make_error("{}: retargeting to '{}': {}", from.file, to_name, carried.error().message);
  return carried;
}

Result<const GestureCluster*> RetargetedClusters::get(const PluginHost& host, std::string_view command,
                                                      const GestureCluster& cluster, const RetargetCharacter& character) {
  const std::string who = character.file + "|" + character.humanoid.mapping_file;
  const Key key{cluster.name, who, content_hash(cluster)};
  if (auto it = clusters_.find(key); it != clusters_.end()) {
    last_report_ = it->second.report;
    return it->second.cluster.get();
  }
  auto made = retarget_cluster(host, command, cluster, character, &last_report_);
  if (!made) return made.error();
  if (last_report_.retargeted) ++retarget_count_;
  // An older version of this cluster on this character is not asked for again.
  std::erase_if(clusters_, [&](const auto& entry) {
    return std::get<0>(entry.first) == cluster.name && std::get<1>(entry.first) == who;
  });
  auto [it, inserted] = clusters_.emplace(key, Entry{std::make_unique<GestureCluster>(std::move(*made)), last_report_});
  (void)inserted;
  return it->second.cluster.get();
}

Result<std::unique_ptr<ClusterSource>> load_cluster_source_for(const PluginHost& host, std::string_view command,
                                                               const std::string& db_path, const std::string& cluster_name,
                                                               const RetargetCharacter* character,
                                                               RetargetedClusters& cache, std::optional<Arm> arm) {
  if (!character) return load_cluster_source(host, command, db_path, cluster_name, arm);
  auto db = GestureDatabase::open(db_path, DbOpenMode::kReadOnly);
  if (!db) return db.error();
  auto cluster = db->load_cluster(cluster_name);
  if (!cluster) return cluster.error();
  auto retargeted = cache.get(host, command, *cluster, *character);
  if (!retargeted) return retargeted.error();
  return make_cluster_source(host, command, **retargeted, arm);
}

}  // namespace dx::ops

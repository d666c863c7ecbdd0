#pragma once
// Humanoid roles: which joint of a skeleton plays which VRM 1.0 humanBone (hips, spine,
// leftUpperArm, rightIndexProximal, ...). Sources, highest precedence first:
//   1. an explicit mapping file (JSON object: role -> joint name, or null to unmap a role);
//   2. the VRM humanoid extension when present (VRM 0.x "VRM" or VRM 1.0 "VRMC_vrm");
//   3. otherwise the joint names: Mixamo (with or without "mixamorig:"), VRoid, Unreal,
//      3ds Max Biped, Blender, BVH mocap and other common patterns, plus the hierarchy
//      (spine chain between hips and neck, finger chains by depth).
// Roles a mapping file leaves out still come from the lower sources. See docs/content.md.
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"

namespace dx {

struct HumanoidOptions {
  // Raw JSON of the VRM extension: the glTF "extensions" object, the "VRM" / "VRMC_vrm"
  // extension object, or its "humanoid" object. Empty: no VRM data.
  std::string vrm_extension_json;
  // Path of a JSON mapping file (role -> joint name). Empty: none.
  std::string mapping_file;
  // glTF node index -> node name, used to resolve the VRM extension's node indices to joints
  // by name. Empty: a node index is taken as the joint index.
  std::vector<std::string> node_names;
  // The VRM human bones already resolved to joint names (the glTF importer's
  // Model::extras["vrm_human_bones"]: JSON object bone -> joint name) and the VRM version
  // ("0" or "1", Model::extras["vrm_version"]; VRM 0.x thumb names are converted). When set,
  // used instead of vrm_extension_json.
  std::string vrm_human_bones_json;
  std::string vrm_version;
};

// Options for a model loaded by dx::load_gltf: pass Model::extras (the "vrm_human_bones",
// "vrm_version" and "vrm_humanoid" entries are used when present).
HumanoidOptions humanoid_options_from_extras(const std::map<std::string, std::string>& extras);

struct HumanoidMapping {
  std::map<std::string, int> roles;          // role -> joint index
  std::vector<std::string> missing_required; // in humanoid_role_names() order
  std::vector<std::string> missing_optional;
  std::string source;                        // "names", "vrm"; "+mapping file" appended when one was applied

  // Joint of `role`, if mapped.
  std::optional<int> joint(std::string_view role) const;
};

Result<HumanoidMapping> map_humanoid(const Skeleton& skeleton, const HumanoidOptions& options = {});

// `skeleton` with each role's joint named by its role, in the same joint order, so that every
// name-based consumer (the pointer rig, the vest binding, mirroring) finds the roles `mapping`
// gave (a VRM extension, a mapping file). A joint without a role below a sided role (a
// fingertip, a helper) is named after that role, "leftIndexDistal_end1", numbered in joint
// order: "end" keeps the name matcher from giving it a role, and the two sides' names pair for
// mirroring whatever the file called them. Other joints keep their names (one that bears a
// role's name gets "_unmapped").
Skeleton role_named_skeleton(const Skeleton& skeleton, const HumanoidMapping& mapping);
// The roles the name matcher finds on the renamed skeleton must be the ones given; a
// mismatch would make the pointer rig or the blend use another joint than `mapping` says.
// Errors start with `who`.
Status check_names_keep_roles(const Skeleton& named, const HumanoidMapping& mapping, const std::string& who);

// Every VRM 1.0 humanBone name, in the specification's order (55 roles).
std::span<const std::string_view> humanoid_role_names();
// The roles VRM 1.0 requires: hips, spine, head, and upper/lower leg, foot, upper/lower
// arm and hand on both sides.
std::span<const std::string_view> humanoid_required_roles();
bool is_humanoid_role(std::string_view role);
// The opposite side's role ("leftHand" <-> "rightHand"); the role itself when it has no side.
std::string humanoid_mirror_role(std::string_view role);
// The roles a role's bone points at in the rest pose, nearest first (leftUpperArm ->
// leftLowerArm; leftHand -> leftMiddleProximal, leftIndexProximal, ...; hips -> spine, chest,
// upperChest, neck, head): the first one a skeleton maps gives the bone's direction, for
// retargeting. Empty at the ends of the chains (head, eyes, jaw, toes, distal finger joints).
std::vector<std::string> humanoid_bone_end_roles(std::string_view role);

// A joint name taken apart the way the name matcher sees it (exposed for tests and tools).
struct JointNameParts {
  enum Side { kNone, kLeft, kRight };
  Side side = kNone;
  std::string body;        // lowercase tokens joined, without side, prefixes and separators
  bool terminal = false;   // an end / tip / nub / IK / twist helper: never gets a role
};
JointNameParts parse_joint_name(std::string_view name);

}  // namespace dx

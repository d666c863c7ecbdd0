#include "deixis/asset/asset_info.hpp"

#include <fmt/format.h>

namespace dx {

using nlohmann::ordered_json;

nlohmann::ordered_json describe_model(const Model& model, const HumanoidMapping* mapping) {
  const Skeleton& skeleton = model.skeleton;
  ordered_json info;
  info["file"] = model.source_path;
  info["joints"] = skeleton.joint_names;
  info["parents"] = skeleton.parents;
  ordered_json roles = ordered_json::object();
  ordered_json missing = ordered_json::array(), missing_optional = ordered_json::array();
  if (mapping) {
    // In the VRM specification's order rather than alphabetical.
    for (std::string_view role : humanoid_role_names())
      if (auto joint = mapping->joint(role); joint && *joint >= 0 && size_t(*joint) < skeleton.size())
        roles[std::string(role)] = skeleton.joint_names[*joint];
    missing = mapping->missing_required;
    missing_optional = mapping->missing_optional;
  }
  info["roles"] = roles;
  info["missing_roles"] = missing;
  info["missing_optional_roles"] = missing_optional;
  info["role_source"] = mapping ? mapping->source : "";

  std::vector<bool> skinned(model.meshes.size(), false);
  for (const auto& instance : model.instances)
    if (instance.skin >= 0 && instance.mesh >= 0 && size_t(instance.mesh) < skinned.size()) skinned[instance.mesh] = true;
  ordered_json meshes = ordered_json::array();
  for (size_t m = 0; m < model.meshes.size(); ++m) {
    size_t vertices = 0, triangles = 0;
    for (const auto& p : model.meshes[m].primitives) {
      vertices += p.positions.size();
      triangles += p.indices.size() / 3;
    }
    meshes.push_back({{"name", model.meshes[m].name},
                      {"primitives", model.meshes[m].primitives.size()},
                      {"vertices", vertices},
                      {"triangles", triangles},
                      {"skinned", bool(skinned[m])}});
  }
  info["meshes"] = meshes;
  ordered_json skins = ordered_json::array();
  for (const auto& skin : model.skins) {
    ordered_json names = ordered_json::array();
    for (int j : skin.joints) names.push_back(j >= 0 && size_t(j) < skeleton.size() ? skeleton.joint_names[j] : "");
    skins.push_back({{"name", skin.name}, {"joints", names}});
  }
  info["skins"] = skins;
  ordered_json animations = ordered_json::array();
  for (const auto& motion : model.animations)
    animations.push_back({{"name", motion.name},
                          {"duration_s", motion.duration()},
                          {"frames", motion.frame_count()},
                          {"frame_rate", motion.frame_rate}});
  info["animations"] = animations;
  ordered_json warnings = ordered_json::array();
  if (auto it = model.extras.find("import_warnings"); it != model.extras.end()) {
    size_t start = 0;
    while (start < it->second.size()) {
      const size_t end = std::min(it->second.find('\n', start), it->second.size());
      warnings.push_back(it->second.substr(start, end - start));
      start = end + 1;
    }
  }
  info["warnings"] = warnings;
  return info;
}

std::string describe_model_text(const nlohmann::ordered_json& info) {
  std::string out = fmt::format("{}\n", info["file"].get<std::string>());
  const auto& joints = info["joints"];
  const auto& parents = info["parents"];
  out += fmt::format("joints: {}\n", joints.size());
  // Indented tree: depth from the parent chain (parents come first).
  std::vector<int> depth(joints.size(), 0);
  for (size_t j = 0; j < joints.size(); ++j) {
    const int parent = parents[j].get<int>();
    if (parent >= 0) depth[j] = depth[parent] + 1;
    out += fmt::format("  {:3} {}{}\n", j, std::string(2 * std::min(depth[j], 30), ' '), joints[j].get<std::string>());
  }
  const auto& roles = info["roles"];
  out += fmt::format("humanoid roles: {} found ({})\n", roles.size(), info["role_source"].get<std::string>());
  for (const auto& [role, joint] : roles.items()) out += fmt::format("  {:24} {}\n", role, joint.get<std::string>());
  if (!info["missing_roles"].empty()) {
    out += "missing required roles:";
    for (const auto& role : info["missing_roles"]) out += " " + role.get<std::string>();
    out += "\n";
  }
  out += fmt::format("meshes: {}\n", info["meshes"].size());
  for (const auto& mesh : info["meshes"])
    out += fmt::format("  {}: {} primitives, {} vertices, {} triangles{}\n", mesh["name"].get<std::string>(),
                       mesh["primitives"].get<size_t>(), mesh["vertices"].get<size_t>(), mesh["triangles"].get<size_t>(),
                       mesh["skinned"].get<bool>() ? ", skinned" : "");
  out += fmt::format("skins: {}\n", info["skins"].size());
  for (const auto& skin : info["skins"])
    out += fmt::format("  {}: {} joints\n", skin["name"].get<std::string>(), skin["joints"].size());
  out += fmt::format("animations: {}\n", info["animations"].size());
  for (const auto& a : info["animations"])
    out += fmt::format("  {}: {:.3f} s, {} frames at {:.2f} fps\n", a["name"].get<std::string>(),
                       a["duration_s"].get<double>(), a["frames"].get<size_t>(), a["frame_rate"].get<float>());
  for (const auto& w : info["warnings"]) out += fmt::format("warning: {}\n", w.get<std::string>());
  return out;
}

}  // namespace dx

#pragma once
// Characters the retargeting tests write themselves: the trainer's skeleton (and meshes) made
// different (proportions, A-pose rest, rotated joint frames, facing -Z, other joint names),
// written with the project's glTF exporter and, for VRM, the humanoid extension JSON added.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/humanoid.hpp"
#include "deixis/asset/gltf_export.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace dx::test {

inline std::string trainer_path() { return std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb"; }

inline Model load_trainer() {
  GltfImportOptions options;
  options.load_animations = false;
  auto model = load_gltf(trainer_path(), options);
  if (!model) throw std::runtime_error(model.error().message);
  return std::move(*model);
}

inline std::vector<glm::mat4> rest_model(const Skeleton& s) { return model_matrices(s, Pose::rest(s)); }

inline int role_joint(const Skeleton& s, const char* role) {
  auto mapping = map_humanoid(s);
  auto joint = mapping ? mapping->joint(role) : std::nullopt;
  if (!joint) throw std::runtime_error(std::string("no role ") + role);
  return *joint;
}

// Lengthens (factor > 1) every bone that starts at one of `roles` (the child joints' offsets).
inline void scale_bones(Skeleton& s, std::initializer_list<const char*> roles, float factor) {
  for (const char* role : roles) {
    const int joint = role_joint(s, role);
    for (int child : s.children(joint)) s.rest_local[size_t(child)].translation *= factor;
  }
}

// Long legs, short arms, a longer spine.
inline void reproportion(Skeleton& s, float legs = 1.2f) {
  scale_bones(s, {"leftUpperLeg", "leftLowerLeg", "rightUpperLeg", "rightLowerLeg"}, legs);
  scale_bones(s, {"leftUpperArm", "leftLowerArm", "rightUpperArm", "rightLowerArm"}, 0.85f);
  scale_bones(s, {"spine", "chest", "upperChest", "neck"}, 1.1f);
}

// Turns `joint`'s rest by `model_rotation` (model space), its children following.
inline void turn_rest(Skeleton& s, int joint, const glm::quat& model_rotation) {
  const auto model = rest_model(s);
  const int parent = s.parents[size_t(joint)];
  const glm::quat parent_rotation = parent >= 0 ? rotation_of(model[size_t(parent)]) : glm::quat(1, 0, 0, 0);
  Transform& t = s.rest_local[size_t(joint)];
  t.rotation = glm::normalize(glm::inverse(parent_rotation) * model_rotation * parent_rotation * t.rotation);
  if (parent < 0) t.translation = model_rotation * t.translation;
}

// Arms 40 degrees down from the T-pose (+X is the character's left, so the left arm turns about -Z).
inline void a_pose(Skeleton& s, float degrees = 40.0f) {
  turn_rest(s, role_joint(s, "leftUpperArm"), glm::angleAxis(radians(-degrees), glm::vec3(0, 0, 1)));
  turn_rest(s, role_joint(s, "rightUpperArm"), glm::angleAxis(radians(degrees), glm::vec3(0, 0, 1)));
}

// Every joint's local frame turned by a random rotation; the rest posture (model positions) stays.
inline void rotate_joint_frames(Skeleton& s, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<glm::quat> frame(s.size());
  for (glm::quat& f : frame) f = glm::normalize(glm::quat(u(rng), u(rng), u(rng), u(rng)));
  for (size_t j = 0; j < s.size(); ++j) {
    const int p = s.parents[j];
    const glm::quat parent_frame = p >= 0 ? frame[size_t(p)] : glm::quat(1, 0, 0, 0);
    Transform& t = s.rest_local[j];
    t.rotation = glm::normalize(glm::inverse(parent_frame) * t.rotation * frame[j]);
    if (p >= 0) t.translation = glm::inverse(parent_frame) * t.translation;
  }
}

// The whole character turned to face -Z (as VRM 0.x models do).
inline void face_minus_z(Skeleton& s) {
  const glm::quat half_turn = glm::angleAxis(kPi, glm::vec3(0, 1, 0));
  for (size_t j = 0; j < s.size(); ++j)
    if (s.parents[j] < 0) turn_rest(s, int(j), half_turn);
}

// The trainer's meshes bound to `skeleton` (same joints): each skinned vertex is moved by the
// bones of `reshaped` (the new rest in the trainer's joint frames: skinning with the old inverse
// binds), then bound to `skeleton` (the same rest with its own joint frames), so at rest the
// mesh shows the new body (A-pose arms, long legs) and follows its bones from there.
inline Model with_meshes(const Model& trainer, const Skeleton& reshaped, const Skeleton& skeleton) {
  Model model = trainer;
  const auto moved = rest_model(reshaped);
  const auto new_rest = rest_model(skeleton);
  for (const MeshInstance& instance : trainer.instances) {
    if (instance.skin < 0 || instance.mesh < 0) continue;
    const Skin& old_skin = trainer.skins[size_t(instance.skin)];
    for (Primitive& p : model.meshes[size_t(instance.mesh)].primitives) {
      for (size_t v = 0; v < p.positions.size() && v < p.joints.size(); ++v) {
        glm::mat4 blend(0.0f);
        for (int i = 0; i < 4; ++i) {
          const size_t k = p.joints[v][i];
          blend += p.weights[v][i] * (moved[size_t(old_skin.joints[k])] * old_skin.inverse_bind[k]);
        }
        p.positions[v] = glm::vec3(blend * glm::vec4(p.positions[v], 1.0f));
        if (v < p.normals.size()) p.normals[v] = glm::normalize(glm::mat3(blend) * p.normals[v]);
      }
    }
  }
  for (Skin& skin : model.skins)
    for (size_t k = 0; k < skin.joints.size(); ++k) skin.inverse_bind[k] = glm::inverse(new_rest[size_t(skin.joints[k])]);
  model.skeleton = skeleton;
  return model;
}

// Writes `skeleton` (with `meshes`' meshes when given) as .gltf, then `edit` changes its JSON
// (the node of joint j is node j: the exporter's order).
template <class Edit>
inline std::string write_character(const std::filesystem::path& path, const Skeleton& skeleton, const Model* meshes,
                                   Edit&& edit) {
  if (Status s = save_gltf_animation(path.string(), skeleton, {}, meshes); !s) throw std::runtime_error(s.message());
  std::ifstream in(path);
  nlohmann::json doc = nlohmann::json::parse(in);
  in.close();
  edit(doc);
  std::ofstream(path) << doc.dump();
  return path.string();
}

// Joint names that say nothing ("bone_07"), so only the VRM extension can give the roles.
inline std::map<std::string, int> anonymise(Skeleton& s) {
  auto mapping = map_humanoid(s);
  for (size_t j = 0; j < s.size(); ++j) s.joint_names[j] = "bone_" + std::to_string(j);
  return mapping->roles;
}

// VRM 0.x: "VRM".humanoid.humanBones = [{bone, node}] with 0.x thumb names (thumbProximal is
// 1.0's thumbMetacarpal, thumbIntermediate its thumbProximal).
inline void add_vrm0(nlohmann::json& doc, const std::map<std::string, int>& roles) {
  nlohmann::json bones = nlohmann::json::array();
  for (const auto& [role, joint] : roles) {
    std::string bone = role;
    for (const char* side : {"left", "right"}) {
      if (role == std::string(side) + "ThumbMetacarpal") bone = std::string(side) + "ThumbProximal";
      if (role == std::string(side) + "ThumbProximal") bone = std::string(side) + "ThumbIntermediate";
    }
    bones.push_back({{"bone", bone}, {"node", joint}});
  }
  doc["extensionsUsed"] = {"VRM"};
  doc["extensions"]["VRM"] = {{"specVersion", "0.0"}, {"humanoid", {{"humanBones", bones}}}};
}

// VRM 1.0: "VRMC_vrm".humanoid.humanBones = {role: {node}}.
inline void add_vrm1(nlohmann::json& doc, const std::map<std::string, int>& roles) {
  nlohmann::json bones = nlohmann::json::object();
  for (const auto& [role, joint] : roles) bones[role] = {{"node", joint}};
  doc["extensionsUsed"] = {"VRMC_vrm"};
  doc["extensions"]["VRMC_vrm"] = {{"specVersion", "1.0"}, {"humanoid", {{"humanBones", bones}}}};
}

// Mixamo's names for the trainer's joints ("mixamorig:RightArm", "mixamorig:RightHandIndex1").
inline void mixamo_names(Skeleton& s) {
  const std::map<std::string, std::string> body = {
      {"Hips", "Hips"}, {"Spine", "Spine"}, {"Chest", "Spine1"}, {"UpperChest", "Spine2"}, {"Neck", "Neck"},
      {"Head", "Head"}, {"Shoulder", "Shoulder"}, {"UpperArm", "Arm"}, {"LowerArm", "ForeArm"}, {"Hand", "Hand"},
      {"UpperLeg", "UpLeg"}, {"LowerLeg", "Leg"}, {"Foot", "Foot"}, {"Toes", "ToeBase"}, {"Eye", "Eye"}};
  const std::map<std::string, std::string> finger = {{"Proximal", "1"}, {"Intermediate", "2"}, {"Distal", "3"}, {"Tip", "4"}};
  const std::map<std::string, std::string> thumb = {{"Metacarpal", "1"}, {"Proximal", "2"}, {"Distal", "3"}, {"Tip", "4"}};
  for (std::string& name : s.joint_names) {
    std::string side, rest = name;
    for (const char* sd : {"Left", "Right"})
      if (name.rfind(sd, 0) == 0) side = sd, rest = name.substr(std::string(sd).size());
    if (body.contains(rest)) {
      name = "mixamorig:" + side + body.at(rest);
      continue;
    }
    for (const char* f : {"Thumb", "Index", "Middle", "Ring", "Little"}) {
      if (rest.rfind(f, 0) != 0) continue;
      const std::string part = rest.substr(std::string(f).size());
      const auto& numbers = std::string(f) == "Thumb" ? thumb : finger;
      if (numbers.contains(part))
        name = "mixamorig:" + side + "Hand" + (std::string(f) == "Little" ? "Pinky" : f) + numbers.at(part);
    }
  }
}

}  // namespace dx::test

#pragma once
// The in-memory asset model shared by the importers, the exporter, the renderer and the
// gesture tools. Plain data; importers fill it, nothing here touches files.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/math.hpp"

namespace dx {

struct Image {
  std::string name;
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4, decoded; empty when decoding failed
};

struct Material {
  std::string name;
  glm::vec4 base_color_factor{1.0f};
  int base_color_texture = -1;  // index into Model::images, -1 for none
  float metallic = 0.0f;
  float roughness = 1.0f;
  bool double_sided = false;
};

// One draw: a vertex set with indices and one material.
struct Primitive {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;         // empty when the file has none
  std::vector<glm::vec2> uvs;             // empty when the file has none
  std::vector<glm::u16vec4> joints;       // skin joint indices (into Skin::joints); empty if unskinned
  std::vector<glm::vec4> weights;         // normalised to sum 1; empty if unskinned
  std::vector<uint32_t> indices;          // triangle list
  int material = -1;                      // index into Model::materials, -1 for default
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
};

// A skin binds mesh vertices to skeleton joints. joints[k] is a skeleton joint index;
// inverse_bind[k] maps model space to that joint's bind space.
struct Skin {
  std::string name;
  std::vector<int> joints;
  std::vector<glm::mat4> inverse_bind;
};

// A node that draws a mesh: attached to a skeleton joint (static meshes) or skinned.
struct MeshInstance {
  int mesh = -1;
  int skin = -1;           // -1: rigid, placed by `joint` and `local`
  int joint = -1;          // skeleton joint the mesh hangs off (-1: model root)
  glm::mat4 local{1.0f};   // transform relative to that joint
};

struct Model {
  std::string source_path;
  Skeleton skeleton;       // every node of the file becomes a joint (parents first)
  std::vector<Mesh> meshes;
  std::vector<Skin> skins;
  std::vector<MeshInstance> instances;
  std::vector<Material> materials;
  std::vector<Image> images;
  std::vector<Motion> animations;  // resampled on `skeleton`
  std::map<std::string, std::string> extras;  // e.g. "vrm_humanoid": raw JSON of the VRM extension
};

}  // namespace dx

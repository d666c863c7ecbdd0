#pragma once
// The trainer's skinned body: smooth swept tubes along the bones (torso, limbs, palm, fingers),
// ellipsoids for the head, hair, nose, ears and eyes. Skin weights blend smoothly across each
// joint (smoothstep over a few centimetres), at most four influences per vertex.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "deixis/core/math.hpp"

namespace dx::trainer {

enum MaterialId { kSkin = 0, kShirt, kTrousers, kShoes, kHair, kEyes, kMaterialCount };

struct BodyMaterial {
  std::string name;
  glm::vec4 base_color;
  float roughness;
};
const std::array<BodyMaterial, kMaterialCount>& body_materials();

// One primitive per material; vertices are shared inside a primitive only.
struct BodyPrimitive {
  int material = 0;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::u16vec4> joints;  // indices into rig_joints()
  std::vector<glm::vec4> weights;    // sum to 1, quantised to 1/1024
  std::vector<uint32_t> indices;     // triangle list, counter-clockwise seen from outside
};

// Builds the whole body in the rest pose. Deterministic: same output on every run.
std::vector<BodyPrimitive> build_body();

}  // namespace dx::trainer

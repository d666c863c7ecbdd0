#pragma once
// CPU-side preparation of meshes for the GPU: interleaved vertices, fallbacks for incomplete
// data, and the built-in primitive shapes of scenario objects. No Vulkan here, so it is
// testable without a device.
#include <span>
#include <string>
#include <vector>

#include "deixis/asset/model.hpp"
#include "deixis/core/error.hpp"
#include "deixis/core/math.hpp"

namespace dx::render {

// One vertex as imported (interleaved; split into the two GPU streams below on upload).
struct Vertex {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 1.0f, 0.0f};
  glm::vec2 uv{0.0f};
  glm::u16vec4 joints{0};
  glm::vec4 weights{0.0f};
};

// GPU vertex stream 0 (32 bytes, std430-compatible): what skinning changes. Rigid meshes keep
// theirs; skinned ones are drawn from the output of shaders/skin.comp, which has this layout.
struct PositionNormal {
  glm::vec4 position{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec4 normal{0.0f, 1.0f, 0.0f, 0.0f};
};

// GPU vertex stream 1 (32 bytes): what skinning does not change, and its inputs.
struct VertexAttributes {
  glm::vec2 uv{0.0f};
  glm::u16vec4 joints{0};
  glm::vec4 weights{0.0f};
};
static_assert(sizeof(PositionNormal) == 32 && sizeof(VertexAttributes) == 32);

struct VertexStreams {
  std::vector<PositionNormal> positions;
  std::vector<VertexAttributes> attributes;
};
VertexStreams split_streams(std::span<const Vertex> vertices);

// A coarser index list over the same vertices (meshoptimizer's simplifier), and how far its
// surface may stray from the full mesh, in the mesh's own units (metres for glTF).
struct DrawLod {
  uint32_t first_index = 0;
  uint32_t index_count = 0;
  float error = 0.0f;
};

// A range of MeshData::indices drawn with one material.
struct DrawRange {
  uint32_t first_index = 0;
  uint32_t index_count = 0;
  int32_t vertex_offset = 0;
  int material = -1;
  std::vector<DrawLod> lods;  // coarser levels, coarsest last (BuildLodsJob); may be empty
};

struct MeshData {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  glm::vec3 bounds_min{1e30f};
  glm::vec3 bounds_max{-1e30f};
};

// Appends one glTF primitive to `out` and returns its draw range.
// Fallbacks, each reported once in `warnings`:
// - no normals: flat face normals (vertices are un-welded so each triangle gets its own);
// - joint indices >= skin_joint_count: that influence is dropped and the rest renormalised
//   (a vertex left with no weight follows skin joint 0);
// - missing UVs: (0, 0).
// Fails (nothing appended) when an index points past the positions or normals/uvs/skin
// arrays have the wrong length.
struct AppendPrimitiveJob {
  const Primitive* primitive = nullptr;   // input
  size_t skin_joint_count = 0;            // input, 0 for a rigid mesh
  std::string label;                      // input, names the primitive in messages
  MeshData* out = nullptr;                // output, appended to
  DrawRange* out_range = nullptr;         // output
  std::vector<std::string>* warnings = nullptr;  // output, appended to (optional)

  bool Validate() const { return primitive && out && out_range; }
  Status Run() const;
};

// Reorders a range's triangles for the post-transform vertex cache and appends coarser levels
// of detail to `data->indices` (each about half the previous, borders locked so the seams
// between primitives stay closed). Levels stop when the simplifier cannot halve any more or
// its error would pass `max_error` (mesh units). The renderer draws the coarsest level whose
// error stays under half a pixel on screen, or under a shadow-map texel in the shadow pass.
struct BuildLodsJob {
  MeshData* data = nullptr;    // input and output: indices reordered, levels appended
  DrawRange* range = nullptr;  // input and output: lods filled
  int max_levels = 3;          // input
  float max_error = 0.02f;     // input

  bool Validate() const { return data && range && max_levels >= 0; }
  Status Run() const;
};

enum class Shape { Box, Sphere, Cylinder, Cone, Plane };
// Unit shapes centred on the origin: box [-0.5, 0.5]^3, sphere radius 0.5, cylinder and cone
// radius 0.5 and height 1 along Y (cone apex at +0.5), plane 1x1 in XZ facing +Y.
MeshData make_shape(Shape shape);
const char* shape_name(Shape shape);

}  // namespace dx::render

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "deixis/render/mesh_data.hpp"

namespace dx::render {
namespace {

Primitive triangle() {
  Primitive p;
  p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  p.indices = {0, 1, 2};
  return p;
}

TEST(AppendPrimitive, MissingNormalsGetFlatFaceNormals) {
  Primitive p;
  // Two triangles sharing an edge at a right angle: flat normals differ per face.
  p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  p.indices = {0, 1, 2, 0, 3, 1};
  MeshData mesh;
  DrawRange range;
  std::vector<std::string> warnings;
  AppendPrimitiveJob job{&p, 0, "test", &mesh, &range, &warnings};
  ASSERT_TRUE(job.Run().ok());
  ASSERT_EQ(mesh.vertices.size(), 6u);  // un-welded
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(mesh.vertices[i].normal.z, 1.0f, 1e-6f);
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(mesh.vertices[i].normal.y, 1.0f, 1e-6f);
  EXPECT_EQ(range.index_count, 6u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("flat"), std::string::npos);
}

TEST(AppendPrimitive, OutOfRangeJointsAreDroppedAndWeightsRenormalised) {
  Primitive p = triangle();
  p.normals.assign(3, {0, 0, 1});
  p.joints = {{0, 7, 0, 0}, {1, 0, 0, 0}, {9, 9, 9, 9}};
  p.weights = {{0.5f, 0.5f, 0, 0}, {1, 0, 0, 0}, {0.25f, 0.25f, 0.25f, 0.25f}};
  MeshData mesh;
  DrawRange range;
  std::vector<std::string> warnings;
  AppendPrimitiveJob job{&p, 2, "skinned", &mesh, &range, &warnings};
  ASSERT_TRUE(job.Run().ok());
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.vertices[0].joints.y, 0);
  EXPECT_FLOAT_EQ(mesh.vertices[0].weights.x, 1.0f);
  EXPECT_FLOAT_EQ(mesh.vertices[0].weights.y, 0.0f);
  EXPECT_EQ(mesh.vertices[1].joints.x, 1);
  // Nothing valid left: follows joint 0.
  EXPECT_EQ(mesh.vertices[2].joints, glm::u16vec4(0));
  EXPECT_FLOAT_EQ(mesh.vertices[2].weights.x, 1.0f);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("skinned"), std::string::npos);
}

TEST(AppendPrimitive, RejectsIndexPastVertices) {
  Primitive p = triangle();
  p.indices = {0, 1, 3};
  MeshData mesh;
  DrawRange range;
  AppendPrimitiveJob job{&p, 0, "broken mesh", &mesh, &range, nullptr};
  Status status = job.Run();
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("broken mesh"), std::string::npos);
  EXPECT_NE(status.message().find("index 3"), std::string::npos);
  EXPECT_TRUE(mesh.vertices.empty());
}

TEST(AppendPrimitive, RejectsMismatchedAttributeLengths) {
  Primitive p = triangle();
  p.normals = {{0, 0, 1}};
  MeshData mesh;
  DrawRange range;
  AppendPrimitiveJob job{&p, 0, "m", &mesh, &range, nullptr};
  EXPECT_FALSE(job.Run().ok());
}

TEST(AppendPrimitive, SecondPrimitiveRangeStartsAfterFirst) {
  Primitive p = triangle();
  p.normals.assign(3, {0, 0, 1});
  MeshData mesh;
  DrawRange first, second;
  ASSERT_TRUE((AppendPrimitiveJob{&p, 0, "a", &mesh, &first, nullptr}.Run().ok()));
  ASSERT_TRUE((AppendPrimitiveJob{&p, 0, "b", &mesh, &second, nullptr}.Run().ok()));
  EXPECT_EQ(second.first_index, 3u);
  EXPECT_EQ(second.vertex_offset, 3);
}

class ShapeTest : public ::testing::TestWithParam<Shape> {};

TEST_P(ShapeTest, FitsTheUnitCubeAndNormalsPointOutwards) {
  MeshData mesh = make_shape(GetParam());
  ASSERT_FALSE(mesh.indices.empty());
  EXPECT_EQ(mesh.indices.size() % 3, 0u);
  for (uint32_t index : mesh.indices) ASSERT_LT(index, mesh.vertices.size());
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_GE(mesh.bounds_min[axis], -0.5f - 1e-5f);
    EXPECT_LE(mesh.bounds_max[axis], 0.5f + 1e-5f);
  }
  // Counter-clockwise winding seen from outside: each face normal agrees with the vertex normals.
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    const Vertex& a = mesh.vertices[mesh.indices[t]];
    const Vertex& b = mesh.vertices[mesh.indices[t + 1]];
    const Vertex& c = mesh.vertices[mesh.indices[t + 2]];
    const glm::vec3 face = glm::cross(b.position - a.position, c.position - a.position);
    if (glm::length(face) < 1e-6f) continue;  // degenerate pole triangles of the sphere
    EXPECT_GT(glm::dot(face, a.normal + b.normal + c.normal), 0.0f) << shape_name(GetParam()) << " triangle " << t / 3;
  }
}

INSTANTIATE_TEST_SUITE_P(All, ShapeTest, ::testing::Values(Shape::Box, Shape::Sphere, Shape::Cylinder, Shape::Cone, Shape::Plane));

}  // namespace
}  // namespace dx::render

namespace dx::render {
namespace {

// The two GPU streams carry exactly the interleaved vertex's data, in the layout skin.comp reads.
TEST(SplitStreams, KeepsEveryFieldAndTheLayoutSkinningReads) {
  Vertex v;
  v.position = {1.0f, 2.0f, 3.0f};
  v.normal = {0.0f, 0.0f, 1.0f};
  v.uv = {0.25f, 0.75f};
  v.joints = {1, 2, 300, 65535};
  v.weights = {0.4f, 0.3f, 0.2f, 0.1f};
  const std::vector<Vertex> vertices{Vertex{}, v};
  const VertexStreams streams = split_streams(vertices);
  ASSERT_EQ(streams.positions.size(), 2u);
  ASSERT_EQ(streams.attributes.size(), 2u);
  EXPECT_EQ(streams.positions[1].position, glm::vec4(1.0f, 2.0f, 3.0f, 1.0f));
  EXPECT_EQ(streams.positions[1].normal, glm::vec4(0.0f, 0.0f, 1.0f, 0.0f));
  EXPECT_EQ(streams.attributes[1].uv, v.uv);
  EXPECT_EQ(streams.attributes[1].weights, v.weights);
  // skin.comp reads each VertexAttributes as two uvec4: (uv.x, uv.y, joints 0|1<<16, joints 2|3<<16), weights.
  uint32_t words[8];
  std::memcpy(words, &streams.attributes[1], sizeof(words));
  EXPECT_EQ(words[2], 1u | (2u << 16));
  EXPECT_EQ(words[3], 300u | (65535u << 16));
  float weight0;
  std::memcpy(&weight0, &words[4], sizeof(float));
  EXPECT_FLOAT_EQ(weight0, 0.4f);
}

}  // namespace
}  // namespace dx::render

namespace dx::render {
namespace {

// A bumpy n x n grid in XZ (one primitive), so simplification has real curvature to keep.
MeshData bumpy_grid(int n) {
  MeshData mesh;
  for (int z = 0; z <= n; ++z)
    for (int x = 0; x <= n; ++x) {
      Vertex v;
      const float fx = float(x) / float(n), fz = float(z) / float(n);
      v.position = {fx, 0.02f * std::sin(6.0f * fx) * std::cos(5.0f * fz), fz};
      mesh.vertices.push_back(v);
    }
  for (int z = 0; z < n; ++z)
    for (int x = 0; x < n; ++x) {
      const uint32_t a = uint32_t(z * (n + 1) + x), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      for (uint32_t i : {a, c, b, b, c, d}) mesh.indices.push_back(i);
    }
  return mesh;
}

TEST(BuildLods, EachLevelIsCoarserAndWithinTheErrorBound) {
  MeshData mesh = bumpy_grid(48);
  DrawRange range{0, uint32_t(mesh.indices.size()), 0, -1, {}};
  const std::multiset<uint32_t> full(mesh.indices.begin(), mesh.indices.end());
  BuildLodsJob job;
  job.data = &mesh;
  job.range = &range;
  job.max_error = 0.01f;
  ASSERT_TRUE(job.Run().ok());
  // The full level is only reordered.
  EXPECT_EQ(std::multiset<uint32_t>(mesh.indices.begin(), mesh.indices.begin() + range.index_count), full);
  ASSERT_FALSE(range.lods.empty());
  uint32_t previous = range.index_count;
  float previous_error = 0.0f;
  for (const DrawLod& lod : range.lods) {
    EXPECT_LT(lod.index_count, previous);
    EXPECT_EQ(lod.index_count % 3, 0u);
    EXPECT_GE(lod.error, previous_error);
    EXPECT_LE(lod.error, 0.01f * float(range.lods.size()) + 1e-6f);
    ASSERT_LE(size_t(lod.first_index) + lod.index_count, mesh.indices.size());
    for (uint32_t i = 0; i < lod.index_count; ++i) EXPECT_LT(mesh.indices[lod.first_index + i], mesh.vertices.size());
    previous = lod.index_count;
    previous_error = lod.error;
  }
}

// Borders are locked: every vertex on the grid's outline stays in every level, so primitives
// that meet there (material seams) cannot open cracks.
TEST(BuildLods, KeepsTheBorderVertices) {
  const int n = 32;
  MeshData mesh = bumpy_grid(n);
  DrawRange range{0, uint32_t(mesh.indices.size()), 0, -1, {}};
  BuildLodsJob job;
  job.data = &mesh;
  job.range = &range;
  ASSERT_TRUE(job.Run().ok());
  ASSERT_FALSE(range.lods.empty());
  for (const DrawLod& lod : range.lods) {
    const std::set<uint32_t> used(mesh.indices.begin() + lod.first_index, mesh.indices.begin() + lod.first_index + lod.index_count);
    for (int i = 0; i <= n; ++i)
      for (uint32_t border : {uint32_t(i), uint32_t(n * (n + 1) + i), uint32_t(i * (n + 1)), uint32_t(i * (n + 1) + n)})
        EXPECT_TRUE(used.count(border)) << "border vertex " << border << " dropped";
  }
}

TEST(BuildLods, RefusesIndicesPastTheVertices) {
  MeshData mesh = bumpy_grid(4);
  mesh.indices[5] = 10000;
  DrawRange range{0, uint32_t(mesh.indices.size()), 0, -1, {}};
  BuildLodsJob job;
  job.data = &mesh;
  job.range = &range;
  EXPECT_FALSE(job.Run().ok());
}

}  // namespace
}  // namespace dx::render

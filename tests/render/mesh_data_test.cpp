#include <gtest/gtest.h>

#include <cstring>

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

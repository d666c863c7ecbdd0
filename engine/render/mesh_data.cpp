#include "deixis/render/mesh_data.hpp"

#include <meshoptimizer.h>

#include <algorithm>

namespace dx::render {
namespace {

void grow_bounds(MeshData& mesh, const glm::vec3& p) {
  mesh.bounds_min = glm::min(mesh.bounds_min, p);
  mesh.bounds_max = glm::max(mesh.bounds_max, p);
}

// Drops influences on joints the skin does not have and renormalises the rest.
void fix_influences(Vertex& vertex, size_t joint_count, bool& dropped) {
  float total = 0.0f;
  for (int k = 0; k < 4; ++k) {
    if (vertex.joints[k] >= joint_count) {
      if (vertex.weights[k] > 0.0f) dropped = true;
      vertex.joints[k] = 0;
      vertex.weights[k] = 0.0f;
    }
    vertex.weights[k] = std::max(vertex.weights[k], 0.0f);
    total += vertex.weights[k];
  }
  if (total > 1e-6f) {
    vertex.weights /= total;
  } else {
    vertex.joints = glm::u16vec4(0);
    vertex.weights = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
  }
}

}  // namespace

Status AppendPrimitiveJob::Run() const {
  if (!Validate()) return make_error("{}: AppendPrimitiveJob is missing its inputs", label);
  const Primitive& p = *primitive;
  const size_t n = p.positions.size();
  auto check_size = [&](size_t size, const char* field) -> Status {
    if (size != 0 && size != n)
      return make_error("{}: {} has {} entries for {} positions", label, field, size, n);
    return {};
  };
  for (Status s : {check_size(p.normals.size(), "normals"), check_size(p.uvs.size(), "uvs"),
                   check_size(p.joints.size(), "joints"), check_size(p.weights.size(), "weights")})
    if (!s) return s;
  if (p.joints.size() != p.weights.size())
    return make_error("{}: joints and weights differ in length", label);
  if (p.indices.size() % 3 != 0) return make_error("{}: {} indices is not a triangle list", label, p.indices.size());
  for (uint32_t index : p.indices)
    if (index >= n) return make_error("{}: index {} is past the {} vertices", label, index, n);

  const bool flat = p.normals.empty();
  const bool skinned = skin_joint_count > 0 && !p.joints.empty();
  bool dropped = false;
  auto make_vertex = [&](uint32_t i) {
    Vertex v;
    v.position = p.positions[i];
    if (!flat) v.normal = p.normals[i];
    if (!p.uvs.empty()) v.uv = p.uvs[i];
    if (skinned) {
      v.joints = p.joints[i];
      v.weights = p.weights[i];
      fix_influences(v, skin_joint_count, dropped);
    }
    return v;
  };

  MeshData& mesh = *out;
  DrawRange range;
  range.first_index = uint32_t(mesh.indices.size());
  range.vertex_offset = int32_t(mesh.vertices.size());
  range.material = p.material;
  if (flat) {
    // Un-weld: three fresh vertices per triangle carrying the face normal.
    for (size_t t = 0; t + 2 < p.indices.size(); t += 3) {
      Vertex a = make_vertex(p.indices[t]), b = make_vertex(p.indices[t + 1]), c = make_vertex(p.indices[t + 2]);
      glm::vec3 normal = glm::cross(b.position - a.position, c.position - a.position);
      const float length = glm::length(normal);
      normal = length > 1e-12f ? normal / length : glm::vec3(0.0f, 1.0f, 0.0f);
      for (Vertex* v : {&a, &b, &c}) {
        v->normal = normal;
        mesh.indices.push_back(uint32_t(mesh.vertices.size()) - range.vertex_offset);
        mesh.vertices.push_back(*v);
        grow_bounds(mesh, v->position);
      }
    }
  } else {
    for (uint32_t i = 0; i < n; ++i) {
      mesh.vertices.push_back(make_vertex(i));
      grow_bounds(mesh, p.positions[i]);
    }
    mesh.indices.insert(mesh.indices.end(), p.indices.begin(), p.indices.end());
  }
  range.index_count = uint32_t(mesh.indices.size()) - range.first_index;
  if (out_range) *out_range = range;
  if (warnings) {
    if (flat && !p.indices.empty()) warnings->push_back(label + ": no normals, using flat face normals");
    if (dropped)
      warnings->push_back(fmt::format("{}: joint indices past the skin's {} joints were dropped", label, skin_joint_count));
  }
  return {};
}

Status BuildLodsJob::Run() const {
  if (!Validate()) return make_error("BuildLodsJob: missing data or range");
  MeshData& mesh = *data;
  DrawRange& r = *range;
  if (r.index_count < 3 || size_t(r.first_index) + r.index_count > mesh.indices.size()) return {};
  uint32_t vertex_count = 0;
  for (uint32_t i = 0; i < r.index_count; ++i) vertex_count = std::max(vertex_count, mesh.indices[r.first_index + i] + 1);
  if (size_t(r.vertex_offset) + vertex_count > mesh.vertices.size())
    return make_error("BuildLodsJob: indices point past the vertices");
  uint32_t* indices = mesh.indices.data() + r.first_index;
  meshopt_optimizeVertexCache(indices, indices, r.index_count, vertex_count);

  const float* positions = &mesh.vertices[size_t(r.vertex_offset)].position.x;
  const float scale = meshopt_simplifyScale(positions, vertex_count, sizeof(Vertex));
  std::vector<uint32_t> previous(indices, indices + r.index_count);
  r.lods.clear();
  for (int level = 0; level < max_levels && scale > 0.0f; ++level) {
    std::vector<uint32_t> lod(previous.size());
    float relative_error = 0.0f;
    const size_t count = meshopt_simplify(lod.data(), previous.data(), previous.size(), positions, vertex_count, sizeof(Vertex),
                                          previous.size() / 2 / 3 * 3, max_error / scale, meshopt_SimplifyLockBorder,
                                          &relative_error);
    if (count == 0 || count > previous.size() * 3 / 4) break;  // no longer worth a level
    lod.resize(count);
    meshopt_optimizeVertexCache(lod.data(), lod.data(), count, vertex_count);
    const float error = relative_error * scale;
    // Errors of successive levels add up at most: each level simplifies the one before.
    const float total = error + (r.lods.empty() ? 0.0f : r.lods.back().error);
    r.lods.push_back({uint32_t(mesh.indices.size()), uint32_t(count), total});
    mesh.indices.insert(mesh.indices.end(), lod.begin(), lod.end());
    indices = mesh.indices.data() + r.first_index;  // the insert may have moved the array
    previous = std::move(lod);
  }
  return {};
}

const char* shape_name(Shape shape) {
  switch (shape) {
    case Shape::Box: return "box";
    case Shape::Sphere: return "sphere";
    case Shape::Cylinder: return "cylinder";
    case Shape::Cone: return "cone";
    case Shape::Plane: return "plane";
  }
  return "?";
}

namespace {

void add_vertex(MeshData& mesh, glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
  Vertex v;
  v.position = p;
  v.normal = glm::normalize(n);
  v.uv = uv;
  mesh.vertices.push_back(v);
  grow_bounds(mesh, p);
}

void add_quad(MeshData& mesh, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
}

MeshData make_box() {
  MeshData mesh;
  const glm::vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const glm::vec3& n : normals) {
    // Two axes spanning the face, chosen so (u, v, n) is right-handed: CCW seen from outside.
    const glm::vec3 u = std::abs(n.y) > 0.5f ? glm::vec3(1, 0, 0) : glm::normalize(glm::cross(glm::vec3(0, 1, 0), n));
    const glm::vec3 v = glm::cross(n, u);
    const uint32_t base = uint32_t(mesh.vertices.size());
    const glm::vec2 corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const glm::vec2& c : corners) add_vertex(mesh, 0.5f * (n + c.x * u + c.y * v), n, c * 0.5f + 0.5f);
    add_quad(mesh, base, base + 1, base + 2, base + 3);
  }
  return mesh;
}

MeshData make_sphere() {
  MeshData mesh;
  const int rings = 16, segments = 24;
  for (int r = 0; r <= rings; ++r) {
    const float phi = kPi * r / rings;
    for (int s = 0; s <= segments; ++s) {
      const float theta = 2.0f * kPi * s / segments;
      const glm::vec3 n(std::sin(phi) * std::sin(theta), std::cos(phi), std::sin(phi) * std::cos(theta));
      add_vertex(mesh, 0.5f * n, n, {float(s) / segments, float(r) / rings});
    }
  }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = r * (segments + 1) + s, b = a + segments + 1;
      add_quad(mesh, a, b, b + 1, a + 1);
    }
  return mesh;
}

// Cylinder (top_radius 0.5) or cone (top_radius 0) with caps.
MeshData make_round(float top_radius) {
  MeshData mesh;
  const int segments = 24;
  const float slope = 0.5f - top_radius;  // radial shrink over the height of 1
  for (int s = 0; s <= segments; ++s) {
    const float theta = 2.0f * kPi * s / segments;
    const glm::vec3 radial(std::sin(theta), 0.0f, std::cos(theta));
    const glm::vec3 n = glm::normalize(radial + glm::vec3(0, slope, 0));
    add_vertex(mesh, radial * 0.5f + glm::vec3(0, -0.5f, 0), n, {float(s) / segments, 0});
    add_vertex(mesh, radial * top_radius + glm::vec3(0, 0.5f, 0), n, {float(s) / segments, 1});
  }
  for (int s = 0; s < segments; ++s) add_quad(mesh, 2 * s, 2 * s + 2, 2 * s + 3, 2 * s + 1);
  for (int cap = 0; cap < (top_radius > 0 ? 2 : 1); ++cap) {
    const float y = cap == 0 ? -0.5f : 0.5f;
    const float radius = cap == 0 ? 0.5f : top_radius;
    const glm::vec3 n(0, cap == 0 ? -1.0f : 1.0f, 0);
    const uint32_t centre = uint32_t(mesh.vertices.size());
    add_vertex(mesh, {0, y, 0}, n, {0.5f, 0.5f});
    for (int s = 0; s <= segments; ++s) {
      const float theta = 2.0f * kPi * s / segments;
      add_vertex(mesh, {radius * std::sin(theta), y, radius * std::cos(theta)}, n, {0.5f, 0.5f});
    }
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = centre + 1 + s, b = a + 1;
      if (cap == 0) mesh.indices.insert(mesh.indices.end(), {centre, b, a});
      else mesh.indices.insert(mesh.indices.end(), {centre, a, b});
    }
  }
  return mesh;
}

}  // namespace

MeshData make_shape(Shape shape) {
  switch (shape) {
    case Shape::Box: return make_box();
    case Shape::Sphere: return make_sphere();
    case Shape::Cylinder: return make_round(0.5f);
    case Shape::Cone: return make_round(0.0f);
    case Shape::Plane: {
      MeshData mesh;
      for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(-1, 1), glm::vec2(1, 1), glm::vec2(1, -1)})
        add_vertex(mesh, {0.5f * c.x, 0.0f, 0.5f * c.y}, {0, 1, 0}, c * 0.5f + 0.5f);
      add_quad(mesh, 0, 1, 2, 3);
      return mesh;
    }
  }
  return {};
}

VertexStreams split_streams(std::span<const Vertex> vertices) {
  VertexStreams streams;
  streams.positions.reserve(vertices.size());
  streams.attributes.reserve(vertices.size());
  for (const Vertex& v : vertices) {
    streams.positions.push_back({glm::vec4(v.position, 1.0f), glm::vec4(v.normal, 0.0f)});
    streams.attributes.push_back({v.uv, v.joints, v.weights});
  }
  return streams;
}

}  // namespace dx::render

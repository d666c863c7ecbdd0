#include "trainer_glb.hpp"

#include <cmath>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "trainer_mesh.hpp"
#include "trainer_rig.hpp"

namespace dx::trainer {
namespace {

using nlohmann::json;

// Fixed decimals: the JSON printer then writes the shortest form of a short decimal.
double fixed(float v, double scale = 1e6) { return std::round(static_cast<double>(v) * scale) / scale; }

json vec(glm::vec3 v) { return json::array({fixed(v.x), fixed(v.y), fixed(v.z)}); }
json vec(glm::vec4 v) { return json::array({fixed(v.x), fixed(v.y), fixed(v.z), fixed(v.w)}); }
// Exactly the stored floats: accessor bounds must equal the data's (glTF 2.0, accessor.min/max),
// which a decimal rounding of them would not be.
json exact(glm::vec3 v) { return json::array({double(v.x), double(v.y), double(v.z)}); }

constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct GlbBuilder {
  json doc;
  std::vector<uint8_t> bin;

  // Appends raw bytes as one buffer view (4-byte aligned) and returns the view index.
  int view(const void* data, size_t bytes, int target) {
    while (bin.size() % 4) bin.push_back(0);
    const size_t offset = bin.size();
    const auto* p = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), p, p + bytes);
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
    if (target) v["target"] = target;
    doc["bufferViews"].push_back(v);
    return static_cast<int>(doc["bufferViews"].size() - 1);
  }
  int accessor(int view_index, int component, size_t count, const char* type) {
    doc["accessors"].push_back({{"bufferView", view_index}, {"componentType", component},
                                {"count", count}, {"type", type}});
    return static_cast<int>(doc["accessors"].size() - 1);
  }
};

void write_nodes(GlbBuilder& g) {
  const auto& joints = rig_joints();
  // Local translations are rounded first; bind matrices come from the same rounded values, so
  // a loader's FK of the nodes reproduces them exactly.
  std::vector<glm::vec3> local(joints.size()), model(joints.size());
  for (size_t i = 0; i < joints.size(); ++i) {
    const glm::vec3 d = joints[i].parent < 0 ? joints[i].position : joints[i].position - joints[joints[i].parent].position;
    local[i] = {static_cast<float>(fixed(d.x)), static_cast<float>(fixed(d.y)), static_cast<float>(fixed(d.z))};
    model[i] = joints[i].parent < 0 ? local[i] : model[joints[i].parent] + local[i];
  }
  for (size_t i = 0; i < joints.size(); ++i) {
    json node = {{"name", joints[i].name}, {"translation", vec(local[i])}};
    json children = json::array();
    for (size_t c = 0; c < joints.size(); ++c)
      if (joints[c].parent == static_cast<int>(i)) children.push_back(c);
    if (!children.empty()) node["children"] = children;
    g.doc["nodes"].push_back(node);
  }
  g.doc["nodes"].push_back({{"name", "TrainerBody"}, {"mesh", 0}, {"skin", 0}});

  std::vector<float> ibm;
  for (size_t i = 0; i < joints.size(); ++i) {
    const glm::mat4 m = glm::translate(glm::mat4(1.0f), -model[i]);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) ibm.push_back(m[c][r]);
  }
  const int ibm_view = g.view(ibm.data(), ibm.size() * sizeof(float), 0);
  json skin = {{"name", "TrainerSkin"}, {"skeleton", 0},
               {"inverseBindMatrices", g.accessor(ibm_view, kFloat, joints.size(), "MAT4")}};
  for (size_t i = 0; i < joints.size(); ++i) skin["joints"].push_back(i);
  g.doc["skins"].push_back(skin);
}

void write_mesh(GlbBuilder& g, TrainerStats* stats) {
  const auto prims = build_body();
  json primitives = json::array();
  for (const BodyPrimitive& p : prims) {
    const size_t n = p.positions.size();
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& v : p.positions) { lo = glm::min(lo, v); hi = glm::max(hi, v); }
    const int pos = g.accessor(g.view(p.positions.data(), n * 12, kArrayBuffer), kFloat, n, "VEC3");
    g.doc["accessors"][pos]["min"] = exact(lo);
    g.doc["accessors"][pos]["max"] = exact(hi);
    const int nrm = g.accessor(g.view(p.normals.data(), n * 12, kArrayBuffer), kFloat, n, "VEC3");
    const int jnt = g.accessor(g.view(p.joints.data(), n * 8, kArrayBuffer), kUnsignedShort, n, "VEC4");
    const int wgt = g.accessor(g.view(p.weights.data(), n * 16, kArrayBuffer), kFloat, n, "VEC4");
    const int idx = g.accessor(g.view(p.indices.data(), p.indices.size() * 4, kElementArrayBuffer), kUnsignedInt,
                               p.indices.size(), "SCALAR");
    primitives.push_back({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"JOINTS_0", jnt}, {"WEIGHTS_0", wgt}}},
                          {"indices", idx}, {"material", p.material}, {"mode", 4}});
    if (stats) {
      stats->vertices += n;
      stats->triangles += p.indices.size() / 3;
    }
  }
  g.doc["meshes"].push_back({{"name", "TrainerBody"}, {"primitives", primitives}});
  for (const BodyMaterial& m : body_materials()) {
    g.doc["materials"].push_back({{"name", m.name},
                                  {"pbrMetallicRoughness", {{"baseColorFactor", vec(m.base_color)},
                                                            {"metallicFactor", 0.0},
                                                            {"roughnessFactor", fixed(m.roughness)}}}});
  }
}

void append_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

}  // namespace

std::vector<uint8_t> build_trainer_glb(TrainerStats* stats) {
  static_assert(std::endian::native == std::endian::little, "the .glb buffer is written as raw little-endian data");
  GlbBuilder g;
  g.doc["asset"] = {{"version", "2.0"}, {"generator", "deixis make_trainer"}};
  g.doc["scene"] = 0;
  g.doc["scenes"] = json::array({{{"name", "Trainer"}, {"nodes", json::array({0, rig_joints().size()})}}});
  write_nodes(g);
  write_mesh(g, stats);
  while (g.bin.size() % 4) g.bin.push_back(0);
  g.doc["buffers"] = json::array({{{"byteLength", g.bin.size()}}});

  std::string text = g.doc.dump();
  while (text.size() % 4) text.push_back(' ');
  std::vector<uint8_t> out;
  const uint32_t total = 12 + 8 + static_cast<uint32_t>(text.size()) + 8 + static_cast<uint32_t>(g.bin.size());
  append_u32(out, 0x46546C67);  // "glTF"
  append_u32(out, 2);
  append_u32(out, total);
  append_u32(out, static_cast<uint32_t>(text.size()));
  append_u32(out, 0x4E4F534A);  // "JSON"
  out.insert(out.end(), text.begin(), text.end());
  append_u32(out, static_cast<uint32_t>(g.bin.size()));
  append_u32(out, 0x004E4942);  // "BIN\0"
  out.insert(out.end(), g.bin.begin(), g.bin.end());
  if (stats) {
    stats->joints = rig_joints().size();
    stats->bytes = out.size();
  }
  return out;
}

Status MakeTrainerJob::Run() const {
  if (!Validate()) return make_error("make_trainer: no output path");
  const std::vector<uint8_t> bytes = build_trainer_glb(stats);
  std::ofstream file(output_path, std::ios::binary | std::ios::trunc);
  if (!file) return make_error("{}: cannot open for writing", output_path);
  file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!file) return make_error("{}: write failed", output_path);
  return {};
}

}  // namespace dx::trainer

#include "deixis/asset/gltf_export.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <stb_image_write.h>  // declarations only; libstb holds the code

namespace dx {
namespace {

using nlohmann::json;

constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// Collects binary data and the bufferViews/accessors that describe it.
struct Writer {
  std::vector<unsigned char> bin;
  json views = json::array();
  json accessors = json::array();

  int view(const void* data, size_t bytes, int target = 0) {
    while (bin.size() % 4) bin.push_back(0);  // every view starts 4-byte aligned
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (target) v["target"] = target;
    const auto* p = static_cast<const unsigned char*>(data);
    bin.insert(bin.end(), p, p + bytes);
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  }

  // Floats, `components` per element; min/max are written (required for POSITION and
  // animation inputs, harmless elsewhere).
  int floats(const float* data, size_t count, int components, const char* type, int target = 0) {
    json a = {{"bufferView", view(data, count * components * sizeof(float), target)},
              {"componentType", kFloat}, {"count", count}, {"type", type}};
    if (count > 0 && components <= 4) {
      std::vector<float> lo(data, data + components), hi(data, data + components);
      for (size_t e = 0; e < count; ++e)
        for (int c = 0; c < components; ++c) {
          lo[c] = std::min(lo[c], data[e * components + c]);
          hi[c] = std::max(hi[c], data[e * components + c]);
        }
      a["min"] = lo;
      a["max"] = hi;
    }
    accessors.push_back(a);
    return static_cast<int>(accessors.size()) - 1;
  }

  int integers(const void* data, size_t count, int component_type, int components, const char* type, int target) {
    const size_t size = component_type == kUnsignedInt ? 4 : 2;
    accessors.push_back({{"bufferView", view(data, count * components * size, target)},
                         {"componentType", component_type}, {"count", count}, {"type", type}});
    return static_cast<int>(accessors.size()) - 1;
  }
};

json vec(const glm::vec3& v) { return {v.x, v.y, v.z}; }

void write_nodes(const Skeleton& skeleton, json& doc) {
  json nodes = json::array();
  json roots = json::array();
  for (size_t j = 0; j < skeleton.size(); ++j) {
    const Transform& rest = skeleton.rest_local[j];
    json node = {{"name", skeleton.joint_names[j]}};
    if (rest.translation != glm::vec3(0.0f)) node["translation"] = vec(rest.translation);
    const glm::quat& q = rest.rotation;
    if (q != glm::quat(1.0f, 0.0f, 0.0f, 0.0f)) node["rotation"] = {q.x, q.y, q.z, q.w};
    if (rest.scale != glm::vec3(1.0f)) node["scale"] = vec(rest.scale);
    nodes.push_back(node);
    if (skeleton.parents[j] == Skeleton::kNoParent) roots.push_back(j);
    else nodes[skeleton.parents[j]]["children"].push_back(j);
  }
  doc["nodes"] = nodes;
  doc["scenes"] = json::array({{{"nodes", roots}}});
  doc["scene"] = 0;
}

// `still[j]`: joint j gets no channel (its node carries a skinned mesh, which glTF places by the
// skin's joints only, so animating that node would do nothing in a viewer).
void write_animation(const Skeleton& skeleton, const Motion& motion, const std::vector<bool>& still, Writer& w,
                     json& doc) {
  const size_t frames = motion.frame_count(), joints = skeleton.size();
  std::vector<float> times(frames);
  for (size_t f = 0; f < frames; ++f) times[f] = static_cast<float>(f / double(motion.frame_rate));
  const int input = w.floats(times.data(), frames, 1, "SCALAR");
  json samplers = json::array(), channels = json::array();
  auto add = [&](int output, size_t node, const char* path) {
    samplers.push_back({{"input", input}, {"output", output}, {"interpolation", "LINEAR"}});
    channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", path}}}});
  };
  const int translation = w.floats(&motion.root_translations[0].x, frames, 3, "VEC3");
  for (size_t j = 0; j < joints; ++j)
    if (skeleton.parents[j] == Skeleton::kNoParent && !still[j]) add(translation, j, "translation");
  std::vector<float> values(frames * 4);
  for (size_t j = 0; j < joints; ++j) {
    if (still[j]) continue;
    bool moves = false;
    glm::quat previous = skeleton.rest_local[j].rotation;
    for (size_t f = 0; f < frames; ++f) {
      glm::quat q = motion.frame_rotations(f)[j];
      if (glm::dot(q, previous) < 0.0f) q = -q;  // keep neighbours in one hemisphere for LINEAR
      moves |= std::abs(glm::dot(q, skeleton.rest_local[j].rotation)) < 1.0f - 1e-7f;
      previous = q;
      values[4 * f] = q.x, values[4 * f + 1] = q.y, values[4 * f + 2] = q.z, values[4 * f + 3] = q.w;
    }
    if (moves) add(w.floats(values.data(), frames, 4, "VEC4"), j, "rotation");
  }
  doc["animations"].push_back({{"name", motion.name}, {"samplers", samplers}, {"channels", channels}});
}

// Where each mesh instance goes: on its joint's node, or on a node of its own.
struct Placement {
  std::vector<bool> on_joint_node;       // per instance
  std::vector<bool> holds_skinned_mesh;  // per joint: its node carries a skinned mesh
};

bool is_skin_joint(const Model& model, int joint) {
  for (const auto& skin : model.skins)
    if (std::find(skin.joints.begin(), skin.joints.end(), joint) != skin.joints.end()) return true;
  return false;
}

// A node that may carry a skinned mesh without a validator warning: a root (else
// NODE_SKINNED_MESH_NON_ROOT), at rest identity (else NODE_SKINNED_MESH_LOCAL_TRANSFORMS), without
// children or a skin role, so leaving it unanimated (ANIMATION_CHANNEL_TARGET_NODE_SKIN) loses
// no motion.
bool can_hold_skinned_mesh(const Skeleton& skeleton, const Model& model, int joint) {
  const Transform& rest = skeleton.rest_local[joint];
  if (skeleton.parents[joint] != Skeleton::kNoParent || rest.translation != glm::vec3(0.0f) ||
      rest.rotation != glm::quat(1.0f, 0.0f, 0.0f, 0.0f) || rest.scale != glm::vec3(1.0f))
    return false;
  if (std::find(skeleton.parents.begin(), skeleton.parents.end(), joint) != skeleton.parents.end()) return false;
  return !is_skin_joint(model, joint);
}

// A rigid mesh goes on its joint's node when that node has none yet and the mesh sits exactly
// there. A skinned mesh ignores its node's transform (glTF 2.0 spec, "Skins"): it goes on its
// joint's node when can_hold_skinned_mesh, else on a new root node.
Placement place_instances(const Skeleton& skeleton, const Model* model) {
  Placement out;
  out.holds_skinned_mesh.assign(skeleton.size(), false);
  if (!model) return out;
  std::vector<bool> has_mesh(skeleton.size(), false);
  for (const auto& instance : model->instances) {
    const bool skinned = instance.skin >= 0 && size_t(instance.skin) < model->skins.size();
    const bool fits = instance.mesh >= 0 && size_t(instance.mesh) < model->meshes.size() && instance.joint >= 0 &&
                      size_t(instance.joint) < skeleton.size() && instance.local == glm::mat4(1.0f) &&
                      !has_mesh[instance.joint] &&
                      (!skinned || can_hold_skinned_mesh(skeleton, *model, instance.joint));
    out.on_joint_node.push_back(fits);
    if (!fits) continue;
    has_mesh[instance.joint] = true;
    if (skinned) out.holds_skinned_mesh[instance.joint] = true;
  }
  return out;
}

// JOINTS_0 as written: a slot with zero weight names joint 0, so no unused slot points at a
// real joint (the validator's ACCESSOR_JOINTS_USED_ZERO_WEIGHT).
std::vector<glm::u16vec4> used_joints(const Primitive& p) {
  std::vector<glm::u16vec4> joints = p.joints;
  for (size_t v = 0; v < joints.size(); ++v)
    for (int c = 0; c < 4; ++c)
      if (p.weights[v][c] == 0.0f) joints[v][c] = 0;
  return joints;
}

void write_png(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<unsigned char>*>(context);
  out->insert(out->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
}

Status write_meshes(const Model& model, size_t joint_count, const Placement& placement, Writer& w, json& doc) {
  for (size_t i = 0; i < model.images.size(); ++i) {
    const auto& image = model.images[i];
    std::vector<unsigned char> png;
    if (!image.rgba.empty() && image.rgba.size() == size_t(image.width) * image.height * 4)
      stbi_write_png_to_func(&write_png, &png, image.width, image.height, 4, image.rgba.data(), image.width * 4);
    if (png.empty()) {  // keep indices stable: a 1x1 white image stands in for an undecoded one
      const unsigned char white[4] = {255, 255, 255, 255};
      stbi_write_png_to_func(&write_png, &png, 1, 1, 4, white, 4);
    }
    doc["images"].push_back({{"name", image.name}, {"mimeType", "image/png"}, {"bufferView", w.view(png.data(), png.size())}});
    doc["textures"].push_back({{"source", i}});
  }
  for (const auto& m : model.materials) {
    json pbr = {{"baseColorFactor", {m.base_color_factor.x, m.base_color_factor.y, m.base_color_factor.z, m.base_color_factor.w}},
                {"metallicFactor", m.metallic}, {"roughnessFactor", m.roughness}};
    if (m.base_color_texture >= 0 && m.base_color_texture < int(model.images.size()))
      pbr["baseColorTexture"] = {{"index", m.base_color_texture}};
    doc["materials"].push_back({{"name", m.name}, {"pbrMetallicRoughness", pbr}, {"doubleSided", m.double_sided}});
  }
  for (size_t m = 0; m < model.meshes.size(); ++m) {
    json primitives = json::array();
    for (size_t i = 0; i < model.meshes[m].primitives.size(); ++i) {
      const Primitive& p = model.meshes[m].primitives[i];
      const size_t n = p.positions.size();
      if (n == 0) continue;
      if ((!p.normals.empty() && p.normals.size() != n) || (!p.uvs.empty() && p.uvs.size() != n) ||
          p.joints.size() != p.weights.size() || (!p.joints.empty() && p.joints.size() != n))
        return make_error("mesh {} primitive {}: attribute counts differ from {} positions", m, i, n);
      json attributes = {{"POSITION", w.floats(&p.positions[0].x, n, 3, "VEC3", kArrayBuffer)}};
      if (!p.normals.empty()) attributes["NORMAL"] = w.floats(&p.normals[0].x, n, 3, "VEC3", kArrayBuffer);
      if (!p.uvs.empty()) attributes["TEXCOORD_0"] = w.floats(&p.uvs[0].x, n, 2, "VEC2", kArrayBuffer);
      if (!p.joints.empty()) {
        const std::vector<glm::u16vec4> joints = used_joints(p);
        attributes["JOINTS_0"] = w.integers(&joints[0].x, n, kUnsignedShort, 4, "VEC4", kArrayBuffer);
        attributes["WEIGHTS_0"] = w.floats(&p.weights[0].x, n, 4, "VEC4", kArrayBuffer);
      }
      json primitive = {{"attributes", attributes}, {"mode", 4}};
      if (!p.indices.empty())
        primitive["indices"] = w.integers(p.indices.data(), p.indices.size(), kUnsignedInt, 1, "SCALAR", kElementArrayBuffer);
      if (p.material >= 0 && p.material < int(model.materials.size())) primitive["material"] = p.material;
      primitives.push_back(primitive);
    }
    doc["meshes"].push_back({{"name", model.meshes[m].name}, {"primitives", primitives}});
  }
  for (const auto& skin : model.skins) {
    for (int j : skin.joints)
      if (j < 0 || size_t(j) >= joint_count) return make_error("skin '{}': joint {} does not exist", skin.name, j);
    json s = {{"name", skin.name}, {"joints", skin.joints}};
    if (skin.inverse_bind.size() == skin.joints.size() && !skin.joints.empty())
      s["inverseBindMatrices"] = w.floats(&skin.inverse_bind[0][0][0], skin.joints.size(), 16, "MAT4");
    doc["skins"].push_back(s);
  }
  // A mesh goes on its joint's node or on a new node (a child of the joint carrying the
  // instance's local transform; a root for a skinned mesh), see place_instances.
  for (size_t i = 0; i < model.instances.size(); ++i) {
    const MeshInstance& instance = model.instances[i];
    if (instance.mesh < 0 || size_t(instance.mesh) >= model.meshes.size()) continue;
    if (instance.joint >= int(joint_count)) return make_error("mesh instance: joint {} does not exist", instance.joint);
    const bool skinned = instance.skin >= 0 && size_t(instance.skin) < model.skins.size();
    json* node = nullptr;
    if (placement.on_joint_node[i]) {
      node = &doc["nodes"][instance.joint];
    } else {
      json extra = {{"name", fmt::format("{}_instance", model.meshes[instance.mesh].name)}};
      const float* m = &instance.local[0][0];
      if (!skinned && instance.local != glm::mat4(1.0f)) extra["matrix"] = std::vector<float>(m, m + 16);
      doc["nodes"].push_back(extra);
      const size_t index = doc["nodes"].size() - 1;
      if (instance.joint >= 0 && !skinned) doc["nodes"][instance.joint]["children"].push_back(index);
      else doc["scenes"][0]["nodes"].push_back(index);
      node = &doc["nodes"][index];
    }
    (*node)["mesh"] = instance.mesh;
    if (skinned) (*node)["skin"] = instance.skin;
  }
  return {};
}

std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                       (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += table[v >> 18];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[v & 63] : '=';
  }
  return out;
}

template <class T>
void put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

Status write_file(const std::string& path, json doc, const std::vector<unsigned char>& bin) {
  const std::string extension = std::filesystem::path(path).extension().string();
  const bool binary = extension == ".glb" || extension == ".GLB";
  if (!binary && extension != ".gltf" && extension != ".GLTF")
    return make_error("{}: output must end in .glb or .gltf", path);
  std::string out;
  if (binary) {
    if (!bin.empty()) doc["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = doc.dump();
    while (text.size() % 4) text += ' ';
    std::vector<unsigned char> chunk = bin;
    while (chunk.size() % 4) chunk.push_back(0);
    const uint32_t total = 12 + 8 + uint32_t(text.size()) + (chunk.empty() ? 0 : 8 + uint32_t(chunk.size()));
    out += "glTF";
    put<uint32_t>(out, 2);
    put<uint32_t>(out, total);
    put<uint32_t>(out, uint32_t(text.size()));
    put<uint32_t>(out, 0x4E4F534A);  // "JSON"
    out += text;
    if (!chunk.empty()) {
      put<uint32_t>(out, uint32_t(chunk.size()));
      put<uint32_t>(out, 0x004E4942);  // "BIN\0"
      out.append(reinterpret_cast<const char*>(chunk.data()), chunk.size());
    }
  } else {
    if (!bin.empty())
      doc["buffers"] = json::array(
          {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    out = doc.dump(1);
    out += '\n';
  }
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) return make_error("{}: cannot open for writing", path);
  file.write(out.data(), std::streamsize(out.size()));
  if (!file.flush()) return make_error("{}: write failed", path);
  return {};
}

}  // namespace

Status save_gltf_animation(const std::string& path, const Skeleton& skeleton, const std::vector<Motion>& motions,
                           const Model* mesh_model) {
  if (auto s = skeleton.validate(); !s) return make_error("{}: {}", path, s.message());
  if (skeleton.size() == 0) return make_error("{}: the skeleton has no joints", path);
  for (const auto& motion : motions)
    if (auto s = motion.validate(skeleton); !s) return make_error("{}: {}", path, s.message());
  if (mesh_model && mesh_model->skeleton.size() != skeleton.size())
    return make_error("{}: the mesh model has {} joints, the skeleton {}", path, mesh_model->skeleton.size(),
                      skeleton.size());
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "deixis"}}}};
  write_nodes(skeleton, doc);
  const Placement placement = place_instances(skeleton, mesh_model);
  Writer w;
  for (const auto& motion : motions) write_animation(skeleton, motion, placement.holds_skinned_mesh, w, doc);
  if (mesh_model)
    if (auto s = write_meshes(*mesh_model, skeleton.size(), placement, w, doc); !s)
      return make_error("{}: {}", path, s.message());
  if (!w.views.empty()) doc["bufferViews"] = w.views;
  if (!w.accessors.empty()) doc["accessors"] = w.accessors;
  return write_file(path, std::move(doc), w.bin);
}

Status save_gltf(const std::string& path, const Model& model) {
  return save_gltf_animation(path, model.skeleton, model.animations, &model);
}

}  // namespace dx

#include "deixis/asset/gltf_import.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>
#include <stb_image.h>  // declarations only; libstb holds the code

#include "deixis/asset/gltf_accessor.hpp"
#include "deixis/asset/gltf_animation.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;
using gltf_detail::AccessorLimits;
using gltf_detail::read_floats;
using gltf_detail::read_uints;

// tinygltf's messages span several lines; ours are one line.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

Result<std::vector<unsigned char>> read_file(const std::string& path, uint64_t max_bytes) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return make_error("{}: no such file", path);
  const uint64_t size = fs::file_size(path, error);
  if (error) return make_error("{}: cannot read size: {}", path, error.message());
  if (size > max_bytes) return make_error("{}: {} bytes, more than the limit of {}", path, size, max_bytes);
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes(size);
  if (!in || !in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)))
    return make_error("{}: cannot read file", path);
  return bytes;
}

// File access for tinygltf, confined to the asset's folder. tinygltf joins each external
// URI to the base folder (and then to "."), so a URI that is absolute or climbs with ".." is
// refused here, as is any joined path that is not under the base folder or that resolves
// (through links) outside it. The first refusal is kept to report it instead of tinygltf's
// "file not found".
struct FsGuard {
  std::string base_dir;        // absolute, as given to tinygltf
  std::string canonical_base;  // with links resolved
  uint64_t max_bytes = 0;
  uint64_t bytes_read = 0;
  std::string refusal;

  void refuse(std::string reason) {
    if (refusal.empty()) refusal = std::move(reason);
  }

  static bool uri_escapes(const std::string& uri) {
    if (uri.empty() || uri[0] == '/' || uri[0] == '\\') return true;
    if (uri.size() >= 2 && uri[1] == ':') return true;  // drive letter, C:\...
    size_t start = 0;
    while (start <= uri.size()) {
      const size_t end = uri.find_first_of("/\\", start);
      const std::string part = uri.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (part == "..") return true;
      if (end == std::string::npos) break;
      start = end + 1;
    }
    return false;
  }

  static std::string expand(const std::string& joined, void* user) {
    auto* guard = static_cast<FsGuard*>(user);
    const std::string prefix = guard->base_dir + "/";
    if (joined.compare(0, prefix.size(), prefix) != 0) return {};  // tinygltf's "." fallback: no
    const std::string uri = joined.substr(prefix.size());
    if (uri_escapes(uri)) {
      guard->refuse(fmt::format("URI '{}' is absolute or contains '..'; only files in the asset's folder "
                                "(or data: URIs) may be referenced", uri));
      return {};
    }
    return joined;
  }

  static bool exists(const std::string& path, void* user) {
    auto* guard = static_cast<FsGuard*>(user);
    if (path.empty()) return false;
    std::error_code error;
    const std::string resolved = fs::weakly_canonical(path, error).string();
    if (error || resolved.compare(0, guard->canonical_base.size() + 1, guard->canonical_base + "/") != 0) {
      guard->refuse(fmt::format("'{}' resolves outside the asset's folder", path));
      return false;
    }
    return fs::is_regular_file(resolved, error);
  }

  static bool read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    auto* guard = static_cast<FsGuard*>(user);
    auto bytes = read_file(path, guard->max_bytes);
    if (!bytes) {
      if (err) *err += bytes.error().message;
      return false;
    }
    guard->bytes_read += bytes->size();
    *out = std::move(*bytes);
    return true;
  }

  static bool write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "the importer writes no files";
    return false;
  }
};

// Image decoding for tinygltf: the size is read from the header first so a small compressed
// file cannot make stb allocate gigabytes. Undecodable images load empty, with a warning.
struct ImageDecoder {
  bool decode = true;
  uint64_t max_pixels = 0;
  const tinygltf::Model* model = nullptr;  // the model being loaded: its buffers are parsed first
  std::vector<std::string> warnings;

  // Debian's tinygltf hands an image's bufferView to the decoder without checking that it lies
  // inside its buffer (found by fuzz_gltf: stb_image read past the buffer); check it here.
  static bool buffer_view_fits(const tinygltf::Image& image, const tinygltf::Model& model, std::string& reason) {
    if (image.bufferView < 0) return true;
    const tinygltf::BufferView& view = model.bufferViews.at(size_t(image.bufferView));
    const tinygltf::Buffer& buffer = model.buffers.at(size_t(view.buffer));
    if (view.byteOffset <= buffer.data.size() && view.byteLength <= buffer.data.size() - view.byteOffset) return true;
    reason = fmt::format("bufferView {} (bytes {} to {}) lies outside buffer {} ({} bytes)", image.bufferView,
                         view.byteOffset, view.byteOffset + view.byteLength, view.buffer, buffer.data.size());
    return false;
  }

  static bool load(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                   const unsigned char* bytes, int size, void* user) {
    auto* decoder = static_cast<ImageDecoder*>(user);
    image->width = image->height = 0;
    image->image.clear();
    std::string reason;
    if (decoder->model && !buffer_view_fits(*image, *decoder->model, reason)) {
      if (err) *err += fmt::format("image {}: {}", index, reason);
      return false;
    }
    if (!decoder->decode) return true;
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(bytes, size, &width, &height, &channels)) {
      decoder->warnings.push_back(fmt::format("image {}: cannot decode: {}", index, stbi_failure_reason()));
      return true;
    }
    if (uint64_t(width) * uint64_t(height) > decoder->max_pixels) {
      decoder->warnings.push_back(fmt::format("image {}: {}x{} pixels exceed the limit of {}; not decoded",
                                              index, width, height, decoder->max_pixels));
      return true;
    }
    unsigned char* pixels = stbi_load_from_memory(bytes, size, &width, &height, &channels, 4);
    if (!pixels) {
      decoder->warnings.push_back(fmt::format("image {}: cannot decode: {}", index, stbi_failure_reason()));
      return true;
    }
    image->width = width;
    image->height = height;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image.assign(pixels, pixels + size_t(width) * size_t(height) * 4);
    stbi_image_free(pixels);
    return true;
  }
};

// Required extensions the importer handles (or may safely ignore); any other is refused, as
// the glTF spec asks, instead of importing garbage (e.g. Draco-compressed meshes).
const std::set<std::string> kSupportedRequiredExtensions = {
    "KHR_mesh_quantization", "KHR_materials_unlit", "KHR_texture_transform",
    "KHR_materials_emissive_strength"};

Transform node_rest(const tinygltf::Node& node) {
  Transform t;
  if (node.matrix.size() == 16) {
    glm::mat4 m;
    for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = static_cast<float>(node.matrix[i]);
    t.translation = glm::vec3(m[3]);
    glm::vec3 columns[3] = {glm::vec3(m[0]), glm::vec3(m[1]), glm::vec3(m[2])};
    for (int c = 0; c < 3; ++c) {
      t.scale[c] = glm::length(columns[c]);
      if (t.scale[c] > 0.0f) columns[c] /= t.scale[c];
    }
    if (glm::dot(glm::cross(columns[0], columns[1]), columns[2]) < 0.0f) {  // mirrored
      t.scale.x = -t.scale.x;
      columns[0] = -columns[0];
    }
    t.rotation = glm::normalize(glm::quat_cast(glm::mat3(columns[0], columns[1], columns[2])));
    return t;
  }
  if (node.translation.size() == 3)
    t.translation = glm::vec3(node.translation[0], node.translation[1], node.translation[2]);
  if (node.rotation.size() == 4) {
    t.rotation = glm::quat(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                           float(node.rotation[2]));
    const float length = glm::length(t.rotation);
    t.rotation = length > 1e-12f ? t.rotation / length : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  }
  if (node.scale.size() == 3) t.scale = glm::vec3(node.scale[0], node.scale[1], node.scale[2]);
  return t;
}

// Converts a loaded tinygltf model; every method returns one-line errors without the file name
// (load_gltf adds it).
struct Converter {
  const tinygltf::Model& gltf;
  const GltfImportOptions& options;
  AccessorLimits limits;
  uint64_t file_bytes = 0;
  Model& out;
  std::vector<int> node_to_joint;
  std::vector<std::string> warnings;

  Status hierarchy() {
    const int count = static_cast<int>(gltf.nodes.size());
    std::vector<int> parent(count, -1);
    for (int n = 0; n < count; ++n)
      for (int child : gltf.nodes[n].children) {
        if (child < 0 || child >= count) return make_error("node {}: child {} does not exist", n, child);
        if (child == n) return make_error("node {}: is its own child (a cycle)", n);
        if (parent[child] != -1)
          return make_error("node {}: is a child of both node {} and node {}; the node hierarchy must be a tree",
                            child, parent[child], n);
        parent[child] = n;
      }
    // Roots: the default scene's root nodes first, then any other parentless node.
    std::vector<int> roots;
    std::vector<char> is_root(count, 0);
    auto add_root = [&](int n) {
      if (n >= 0 && n < count && parent[n] == -1 && !is_root[n]) { is_root[n] = 1; roots.push_back(n); }
    };
    const int scene = gltf.defaultScene >= 0 ? gltf.defaultScene : 0;
    if (scene < static_cast<int>(gltf.scenes.size()))
      for (int n : gltf.scenes[scene].nodes) {
        if (n < 0 || n >= count) return make_error("scene {}: node {} does not exist", scene, n);
        add_root(n);
      }
    for (int n = 0; n < count; ++n) add_root(n);
    // Depth-first, with an explicit stack: no recursion however deep the file nests.
    node_to_joint.assign(count, -1);
    std::vector<int> order;
    std::vector<int> stack;
    for (int root : roots) {
      stack.push_back(root);
      while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        node_to_joint[n] = static_cast<int>(order.size());
        order.push_back(n);
        const auto& children = gltf.nodes[n].children;
        for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
      }
    }
    if (static_cast<int>(order.size()) != count) {
      for (int n = 0; n < count; ++n)
        if (node_to_joint[n] < 0) return make_error("node {}: is part of a cycle in the node hierarchy", n);
    }
    // Joint names must be unique: unnamed nodes become "node<N>", repeated names get "_<N>".
    auto& skeleton = out.skeleton;
    std::set<std::string> used;
    for (int n : order) {
      std::string name = gltf.nodes[n].name.empty() ? fmt::format("node{}", n) : gltf.nodes[n].name;
      if (used.count(name)) name = fmt::format("{}_{}", name, n);
      while (used.count(name)) name += "_";
      used.insert(name);
      skeleton.joint_names.push_back(name);
      skeleton.parents.push_back(parent[n] == -1 ? Skeleton::kNoParent : node_to_joint[parent[n]]);
      skeleton.rest_local.push_back(node_rest(gltf.nodes[n]));
    }
    return skeleton.validate();
  }

  void images() {
    for (size_t i = 0; i < gltf.images.size(); ++i) {
      const auto& src = gltf.images[i];
      Image image;
      image.name = !src.name.empty() ? src.name : src.uri.rfind("data:", 0) == 0 ? fmt::format("image{}", i) : src.uri;
      if (src.component == 4 && src.bits == 8 && !src.image.empty() &&
          src.image.size() == size_t(src.width) * size_t(src.height) * 4) {
        image.width = src.width;
        image.height = src.height;
        image.rgba = src.image;
      }
      out.images.push_back(std::move(image));
    }
  }

  void materials() {
    for (size_t i = 0; i < gltf.materials.size(); ++i) {
      const auto& src = gltf.materials[i];
      Material material;
      material.name = src.name.empty() ? fmt::format("material{}", i) : src.name;
      const auto& pbr = src.pbrMetallicRoughness;
      if (pbr.baseColorFactor.size() == 4)
        material.base_color_factor = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1],
                                               pbr.baseColorFactor[2], pbr.baseColorFactor[3]);
      const int texture = pbr.baseColorTexture.index;
      if (texture >= 0 && texture < static_cast<int>(gltf.textures.size())) {
        const int source = gltf.textures[texture].source;
        if (source >= 0 && source < static_cast<int>(gltf.images.size())) material.base_color_texture = source;
      } else if (texture >= 0) {
        warnings.push_back(fmt::format("material {}: texture {} does not exist; ignored", i, texture));
      }
      material.metallic = static_cast<float>(pbr.metallicFactor);
      material.roughness = static_cast<float>(pbr.roughnessFactor);
      material.double_sided = src.doubleSided;
      out.materials.push_back(std::move(material));
    }
  }

  Result<Primitive> primitive(const tinygltf::Primitive& src, const std::string& what) {
    Primitive p;
    auto attribute = [&](const char* name) {
      auto it = src.attributes.find(name);
      return it == src.attributes.end() ? -1 : it->second;
    };
    const int position = attribute("POSITION");
    if (position < 0) return make_error("{}: has no POSITION attribute", what);
    auto positions = read_floats(gltf, position, 3, what + " POSITION", limits);
    if (!positions) return positions.error();
    const size_t n = positions->size() / 3;
    for (size_t v = 0; v < n; ++v) p.positions.emplace_back((*positions)[3 * v], (*positions)[3 * v + 1], (*positions)[3 * v + 2]);

    auto same_count = [&](const char* name, size_t values, int components) -> Status {
      if (values / components != n)
        return make_error("{}: {} has {} elements but POSITION has {}", what, name, values / components, n);
      return {};
    };
    if (const int a = attribute("NORMAL"); a >= 0) {
      auto values = read_floats(gltf, a, 3, what + " NORMAL", limits);
      if (!values) return values.error();
      if (auto s = same_count("NORMAL", values->size(), 3); !s) return s.error();
      for (size_t v = 0; v < n; ++v) p.normals.emplace_back((*values)[3 * v], (*values)[3 * v + 1], (*values)[3 * v + 2]);
    }
    if (const int a = attribute("TEXCOORD_0"); a >= 0) {
      auto values = read_floats(gltf, a, 2, what + " TEXCOORD_0", limits);
      if (!values) return values.error();
      if (auto s = same_count("TEXCOORD_0", values->size(), 2); !s) return s.error();
      for (size_t v = 0; v < n; ++v) p.uvs.emplace_back((*values)[2 * v], (*values)[2 * v + 1]);
    }
    const int joints_attr = attribute("JOINTS_0"), weights_attr = attribute("WEIGHTS_0");
    if ((joints_attr >= 0) != (weights_attr >= 0))
      return make_error("{}: has one of JOINTS_0 and WEIGHTS_0 but not the other", what);
    if (joints_attr >= 0) {
      auto joints = read_uints(gltf, joints_attr, 4, what + " JOINTS_0", limits);
      if (!joints) return joints.error();
      if (auto s = same_count("JOINTS_0", joints->size(), 4); !s) return s.error();
      auto weights = read_floats(gltf, weights_attr, 4, what + " WEIGHTS_0", limits);
      if (!weights) return weights.error();
      if (auto s = same_count("WEIGHTS_0", weights->size(), 4); !s) return s.error();
      for (size_t v = 0; v < n; ++v) {
        glm::u16vec4 j;
        glm::vec4 w;
        for (int c = 0; c < 4; ++c) {
          const uint32_t joint = (*joints)[4 * v + c];
          if (joint > 0xFFFF) return make_error("{}: JOINTS_0 value {} at vertex {} is out of range", what, joint, v);
          j[c] = static_cast<uint16_t>(joint);
          w[c] = std::max((*weights)[4 * v + c], 0.0f);
        }
        const float sum = w.x + w.y + w.z + w.w;
        w = sum > 0.0f ? w / sum : glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
        p.joints.push_back(j);
        p.weights.push_back(w);
      }
    }
    std::vector<uint32_t> indices;
    if (src.indices >= 0) {
      auto values = read_uints(gltf, src.indices, 1, what + " indices", limits);
      if (!values) return values.error();
      indices = std::move(*values);
      for (size_t i = 0; i < indices.size(); ++i)
        if (indices[i] >= n)
          return make_error("{}: index {} at position {} is out of range ({} vertices)", what, indices[i], i, n);
    } else {
      indices.resize(n);
      for (size_t i = 0; i < n; ++i) indices[i] = static_cast<uint32_t>(i);
    }
    const int mode = src.mode < 0 ? TINYGLTF_MODE_TRIANGLES : src.mode;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (indices.size() % 3 != 0)
        return make_error("{}: {} indices are not a whole number of triangles", what, indices.size());
      p.indices = std::move(indices);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      for (size_t i = 2; i < indices.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN) p.indices.insert(p.indices.end(), {indices[0], indices[i - 1], indices[i]});
        else if (i % 2 == 0) p.indices.insert(p.indices.end(), {indices[i - 2], indices[i - 1], indices[i]});
        else p.indices.insert(p.indices.end(), {indices[i - 1], indices[i - 2], indices[i]});
      }
    } else {
      return make_error("{}: mode {} (points or lines) is not imported", what, mode);
    }
    if (src.material >= static_cast<int>(gltf.materials.size()))
      return make_error("{}: material {} does not exist", what, src.material);
    p.material = src.material;
    return p;
  }

  Status meshes() {
    for (size_t m = 0; m < gltf.meshes.size(); ++m) {
      const auto& src = gltf.meshes[m];
      Mesh mesh;
      mesh.name = src.name.empty() ? fmt::format("mesh{}", m) : src.name;
      for (size_t i = 0; i < src.primitives.size(); ++i) {
        const std::string what = fmt::format("mesh {} '{}' primitive {}", m, mesh.name, i);
        const int mode = src.primitives[i].mode;
        if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
          warnings.push_back(what + ": points or lines; ignored");
          continue;
        }
        auto p = primitive(src.primitives[i], what);
        if (!p) return p.error();
        mesh.primitives.push_back(std::move(*p));
      }
      out.meshes.push_back(std::move(mesh));
    }
    return {};
  }

  Status skins() {
    for (size_t s = 0; s < gltf.skins.size(); ++s) {
      const auto& src = gltf.skins[s];
      const std::string what = fmt::format("skin {}", s);
      Skin skin;
      skin.name = src.name.empty() ? fmt::format("skin{}", s) : src.name;
      for (int node : src.joints) {
        if (node < 0 || node >= static_cast<int>(node_to_joint.size()))
          return make_error("{}: joint node {} does not exist", what, node);
        skin.joints.push_back(node_to_joint[node]);
      }
      skin.inverse_bind.assign(skin.joints.size(), glm::mat4(1.0f));
      if (src.inverseBindMatrices >= 0) {
        auto values = read_floats(gltf, src.inverseBindMatrices, 16, what + " inverseBindMatrices", limits);
        if (!values) return values.error();
        if (values->size() / 16 < skin.joints.size())
          return make_error("{}: {} inverse bind matrices for {} joints", what, values->size() / 16, skin.joints.size());
        for (size_t j = 0; j < skin.joints.size(); ++j)
          for (int i = 0; i < 16; ++i) skin.inverse_bind[j][i / 4][i % 4] = (*values)[16 * j + i];
      }
      out.skins.push_back(std::move(skin));
    }
    return {};
  }

  Status instances() {
    const auto& skeleton = out.skeleton;
    std::vector<int> joint_to_node(node_to_joint.size());
    for (size_t n = 0; n < node_to_joint.size(); ++n) joint_to_node[node_to_joint[n]] = static_cast<int>(n);
    for (size_t j = 0; j < skeleton.size(); ++j) {
      const auto& node = gltf.nodes[joint_to_node[j]];
      if (node.mesh < 0) continue;
      const std::string what = fmt::format("node {}", joint_to_node[j]);
      if (node.mesh >= static_cast<int>(out.meshes.size())) return make_error("{}: mesh {} does not exist", what, node.mesh);
      if (node.skin >= static_cast<int>(out.skins.size())) return make_error("{}: skin {} does not exist", what, node.skin);
      if (node.skin >= 0) {
        const size_t joint_count = out.skins[node.skin].joints.size();
        for (const auto& p : out.meshes[node.mesh].primitives)
          for (const auto& v : p.joints)
            for (int c = 0; c < 4; ++c)
              if (v[c] >= joint_count)
                return make_error("{}: mesh {} uses joint {} but skin {} has {} joints", what, node.mesh, v[c],
                                  node.skin, joint_count);
      }
      MeshInstance instance;
      instance.mesh = node.mesh;
      instance.skin = node.skin;
      instance.joint = static_cast<int>(j);
      out.instances.push_back(instance);
    }
    return {};
  }

  Status animations() {
    if (!options.load_animations) return {};
    gltf_detail::AnimationImport job;
    job.gltf = &gltf;
    job.skeleton = &out.skeleton;
    job.node_to_joint = node_to_joint;
    job.options = options;
    job.limits = limits;
    job.file_bytes = file_bytes;
    for (size_t a = 0; a < gltf.animations.size(); ++a) {
      auto motion = job.run(static_cast<int>(a));
      if (!motion) return motion.error();
      out.animations.push_back(std::move(*motion));
    }
    if (job.ignored_channels > 0)
      warnings.push_back(fmt::format("{} animation channels (scale, morph weights, translation of non-root "
                                     "joints) ignored", job.ignored_channels));
    return {};
  }

  // VRM 0.x ("VRM") and 1.0 ("VRMC_vrm") extensions: kept raw for the humanoid role mapper, plus
  // the human bones resolved to joint names (node indices in the raw JSON are glTF node indices).
  void vrm() {
    if (gltf.extensions_json_string.empty()) return;
    const auto extensions = nlohmann::json::parse(gltf.extensions_json_string, nullptr, false);
    if (!extensions.is_object()) return;
    nlohmann::json bones = nlohmann::json::object();
    auto bone_joint = [&](const nlohmann::json& node) -> std::string {
      if (!node.is_number_integer()) return {};
      const int n = node.get<int>();
      return n >= 0 && n < static_cast<int>(node_to_joint.size()) ? out.skeleton.joint_names[node_to_joint[n]] : "";
    };
    if (auto it = extensions.find("VRMC_vrm"); it != extensions.end() && it->is_object()) {
      out.extras["vrm_humanoid"] = it->dump();
      out.extras["vrm_version"] = "1";
      const auto& human = (*it)["humanoid"]["humanBones"];
      if (human.is_object())
        for (auto& [role, bone] : human.items())
          if (bone.is_object() && bone.contains("node"))
            if (auto name = bone_joint(bone["node"]); !name.empty()) bones[role] = name;
    } else if (auto it0 = extensions.find("VRM"); it0 != extensions.end() && it0->is_object()) {
      out.extras["vrm_humanoid"] = it0->dump();
      out.extras["vrm_version"] = "0";
      const auto& human = (*it0)["humanoid"]["humanBones"];
      if (human.is_array())
        for (const auto& bone : human)
          if (bone.is_object() && bone.contains("bone") && bone["bone"].is_string() && bone.contains("node"))
            if (auto name = bone_joint(bone["node"]); !name.empty()) bones[bone["bone"].get<std::string>()] = name;
    } else {
      return;
    }
    out.extras["vrm_human_bones"] = bones.dump();
  }

  Status run() {
    for (const auto& extension : gltf.extensionsRequired)
      if (!kSupportedRequiredExtensions.count(extension))
        return make_error("requires extension {}, which deixis does not support", extension);
    if (auto s = hierarchy(); !s) return s;
    images();
    materials();
    if (auto s = meshes(); !s) return s;
    if (auto s = skins(); !s) return s;
    if (auto s = instances(); !s) return s;
    if (auto s = animations(); !s) return s;
    vrm();
    return {};
  }
};

}  // namespace

Result<Model> load_gltf(const std::string& path, const GltfImportOptions& options) {
  if (!(options.frame_rate > 0.0f) || options.frame_rate > 1000.0f)
    return make_error("{}: frame rate {} must be in (0, 1000]", path, options.frame_rate);
  auto bytes = read_file(path, std::min<uint64_t>(options.max_file_bytes, 0xFFFFFFFFu));
  if (!bytes) return bytes.error();
  std::error_code error;
  const fs::path absolute = fs::absolute(path, error);
  FsGuard guard;
  guard.base_dir = absolute.parent_path().string();
  guard.canonical_base = fs::weakly_canonical(absolute.parent_path(), error).string();
  guard.max_bytes = options.max_file_bytes;
  ImageDecoder decoder;
  decoder.decode = options.decode_images;
  decoder.max_pixels = options.max_image_pixels;

  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&FsGuard::exists, &FsGuard::expand, &FsGuard::read, &FsGuard::write, &guard});
  loader.SetImageLoader(&ImageDecoder::load, &decoder);
  loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
  tinygltf::Model gltf;
  decoder.model = &gltf;
  std::string err, warn;
  bool loaded = false;
  const bool binary = bytes->size() >= 4 && std::equal(bytes->begin(), bytes->begin() + 4, "glTF");
  try {
    loaded = binary ? loader.LoadBinaryFromMemory(&gltf, &err, &warn, bytes->data(),
                                                  static_cast<unsigned int>(bytes->size()), guard.base_dir)
                    : loader.LoadASCIIFromString(&gltf, &err, &warn, reinterpret_cast<const char*>(bytes->data()),
                                                 static_cast<unsigned int>(bytes->size()), guard.base_dir);
  } catch (const std::exception& e) {
    return make_error("{}: {}", path, e.what());
  }
  if (!guard.refusal.empty()) return make_error("{}: {}", path, guard.refusal);
  if (!loaded) return make_error("{}: {}", path, err.empty() ? "not a valid glTF file" : one_line(err));

  Model model;
  model.source_path = path;
  Converter converter{gltf, options, {}, bytes->size() + guard.bytes_read, model, {}, decoder.warnings};
  converter.limits.max_bytes_without_data = std::max<uint64_t>(64u << 10, converter.file_bytes);
  try {
    if (auto s = converter.run(); !s) return make_error("{}: {}", path, s.message());
  } catch (const std::exception& e) {  // std::bad_alloc and JSON errors: still one line, no crash
    return make_error("{}: {}", path, e.what());
  }
  if (!converter.warnings.empty()) {
    std::string joined;
    for (const auto& w : converter.warnings) joined += (joined.empty() ? "" : "\n") + w;
    model.extras["import_warnings"] = joined;
  }
  return model;
}

}  // namespace dx

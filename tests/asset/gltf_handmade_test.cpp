// glTF import of small files written by the test: URI confinement, size limits, accessor
// layouts (byteStride, normalized integers, sparse), sampler interpolation, hierarchy checks.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "asset_test_util.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A one-triangle glTF whose buffer comes from `uri`.
json triangle(const std::string& uri, size_t byte_length) {
  return {{"asset", {{"version", "2.0"}}},
          {"scene", 0},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes", {{{"name", "tri"}, {"mesh", 0}}}},
          {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
          {"buffers", {{{"uri", uri}, {"byteLength", byte_length}}}},
          {"bufferViews", {{{"buffer", 0}, {"byteLength", byte_length}}}},
          {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}}}};
}

std::vector<unsigned char> triangle_bytes() {
  std::vector<unsigned char> bytes;
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) test::append(bytes, v);
  return bytes;
}

std::string data_uri(const std::vector<unsigned char>& bytes) {
  return "data:application/octet-stream;base64," + test::base64(bytes);
}

Result<Model> load_json(const fs::path& dir, const json& doc, const std::string& name = "model.gltf") {
  test::write_text(dir / name, doc.dump());
  return load_gltf((dir / name).string());
}

void expect_error(const Result<Model>& result, const std::string& fragment) {
  ASSERT_FALSE(result.ok()) << "loaded, expected an error with: " << fragment;
  EXPECT_NE(result.error().message.find(fragment), std::string::npos) << result.error().message;
  EXPECT_EQ(result.error().message.find('\n'), std::string::npos) << result.error().message;
}

TEST(GltfHandmade, BufferNextToTheFileLoads) {
  const auto dir = test::scratch_dir("uri_ok");
  test::write_bytes(dir / "tri.bin", triangle_bytes());
  auto model = load_json(dir, triangle("tri.bin", 36));
  ASSERT_TRUE(model.ok()) << model.error().message;
  ASSERT_EQ(model->meshes.size(), 1u);
  EXPECT_EQ(model->meshes[0].primitives[0].positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(model->meshes[0].primitives[0].indices, (std::vector<uint32_t>{0, 1, 2}));
  ASSERT_EQ(model->instances.size(), 1u);
  EXPECT_EQ(model->instances[0].joint, 0);
}

TEST(GltfHandmade, UrisLeavingTheFolderAreRefused) {
  const auto dir = test::scratch_dir("uri_escape");
  fs::create_directories(dir / "asset");
  test::write_bytes(dir / "outside.bin", triangle_bytes());  // exists: only the guard stops it
  expect_error(load_json(dir / "asset", triangle("../outside.bin", 36)), "contains '..'");
  expect_error(load_json(dir / "asset", triangle("sub/../../outside.bin", 36)), "contains '..'");
  expect_error(load_json(dir / "asset", triangle("%2E%2E/outside.bin", 36)), "contains '..'");
  expect_error(load_json(dir / "asset", triangle((dir / "outside.bin").string(), 36)), "is absolute");
  // A link inside the folder that points outside it is refused too.
  fs::create_symlink(dir / "outside.bin", dir / "asset" / "link.bin");
  expect_error(load_json(dir / "asset", triangle("link.bin", 36)), "outside the asset's folder");
  // Images too.
  json doc = triangle(data_uri(triangle_bytes()), 36);
  doc["images"] = {{{"uri", "../secret.png"}}};
  expect_error(load_json(dir / "asset", doc), "contains '..'");
}

TEST(GltfHandmade, DataUriAndMissingFile) {
  const auto dir = test::scratch_dir("uri_data");
  auto model = load_json(dir, triangle(data_uri(triangle_bytes()), 36));
  ASSERT_TRUE(model.ok()) << model.error().message;
  expect_error(load_json(dir, triangle("missing.bin", 36)), "missing.bin");
  expect_error(load_gltf((dir / "nothing.gltf").string()), "no such file");
  test::write_text(dir / "garbage.gltf", "{ this is not json");
  expect_error(load_gltf((dir / "garbage.gltf").string()), "garbage.gltf");
}

TEST(GltfHandmade, HugeCountsAreRefusedBeforeAllocating) {
  const auto dir = test::scratch_dir("huge");
  json doc = triangle(data_uri(triangle_bytes()), 36);
  doc["accessors"][0]["count"] = 1000000000;
  expect_error(load_json(dir, doc), "overrun bufferView");
  // No bufferView: zeros, but not gigabytes of them.
  doc = triangle(data_uri(triangle_bytes()), 36);
  doc["accessors"][0].erase("bufferView");
  doc["accessors"][0]["count"] = 1000000000;
  expect_error(load_json(dir, doc), "without a bufferView exceed the limit");
  // A bufferView larger than its buffer.
  doc = triangle(data_uri(triangle_bytes()), 36);
  doc["bufferViews"][0]["byteLength"] = 1000000;
  EXPECT_FALSE(load_json(dir, doc).ok());
  // A buffer whose declared length disagrees with its data.
  doc = triangle(data_uri(triangle_bytes()), 1000000);
  EXPECT_FALSE(load_json(dir, doc).ok());
  // Two keys a million seconds apart.
  doc = triangle(data_uri(triangle_bytes()), 36);
  std::vector<unsigned char> bytes;
  for (float v : {0.f, 1e6f}) test::append(bytes, v);
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f}) test::append(bytes, v);
  doc["buffers"].push_back({{"uri", data_uri(bytes)}, {"byteLength", bytes.size()}});
  doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 8}});
  doc["bufferViews"].push_back({{"buffer", 1}, {"byteOffset", 8}, {"byteLength", 32}});
  doc["accessors"].push_back({{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}});
  doc["accessors"].push_back({{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC4"}});
  json sampler = {{"input", 1}, {"output", 2}};
  json channel = {{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}};
  doc["animations"] = json::array({json{{"samplers", json::array({sampler})}, {"channels", json::array({channel})}}});
  expect_error(load_json(dir, doc), "more than the limit of 3600 s");
}

TEST(GltfHandmade, HierarchyMustBeATree) {
  const auto dir = test::scratch_dir("tree");
  json doc = {{"asset", {{"version", "2.0"}}}, {"nodes", {{{"children", {0}}}}}};
  expect_error(load_json(dir, doc), "is its own child");
  doc["nodes"] = {{{"children", {2}}}, {{"children", {2}}}, json::object()};
  expect_error(load_json(dir, doc), "is a child of both node 0 and node 1");
  doc["nodes"] = {{{"children", {7}}}};
  expect_error(load_json(dir, doc), "child 7 does not exist");
  // Children listed before parents are reordered, parents first; names are made unique.
  doc["nodes"] = {{{"name", "hand"}}, {{"name", "arm"}, {"children", {0}}}, {{"name", "arm"}}, json::object()};
  doc["scenes"] = {{{"nodes", {2, 1}}}};
  auto model = load_json(dir, doc);
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->skeleton.joint_names, (std::vector<std::string>{"arm", "arm_1", "hand", "node3"}));
  EXPECT_EQ(model->skeleton.parents, (std::vector<int>{-1, -1, 1, -1}));
}

// Interleaved vertices with byteStride, normalized integer UVs and weights, u8 joints and indices.
TEST(GltfHandmade, StrideAndNormalizedIntegers) {
  const auto dir = test::scratch_dir("stride");
  std::vector<unsigned char> bytes;
  // 3 vertices, 20 bytes each: position (3 floats), uv (2 x u16 normalized), 4 bytes padding.
  const float positions[3][3] = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
  const uint16_t uvs[3][2] = {{0, 65535}, {32768, 0}, {65535, 65535}};
  for (int v = 0; v < 3; ++v) {
    for (float p : positions[v]) test::append(bytes, p);
    for (uint16_t t : uvs[v]) test::append(bytes, t);
    test::append(bytes, uint32_t(0xDEADBEEF));
  }
  const size_t joints_at = bytes.size();  // 60
  for (int v = 0; v < 3; ++v) for (uint8_t j : {uint8_t(1), uint8_t(0), uint8_t(0), uint8_t(0)}) test::append(bytes, j);
  const size_t weights_at = bytes.size();  // 72
  for (int v = 0; v < 3; ++v) for (uint8_t w : {uint8_t(255), uint8_t(255), uint8_t(0), uint8_t(0)}) test::append(bytes, w);
  const size_t indices_at = bytes.size();  // 84
  for (uint8_t i : {uint8_t(2), uint8_t(1), uint8_t(0)}) test::append(bytes, i);
  json doc = {
      {"asset", {{"version", "2.0"}}},
      {"nodes", {{{"name", "root"}, {"children", {1}}}, {{"name", "bone"}}, {{"name", "skinned"}, {"mesh", 0}, {"skin", 0}}}},
      {"skins", {{{"joints", {0, 1}}}}},
      {"meshes", json::array({json{{"primitives", json::array({json{
                     {"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}, {"JOINTS_0", 2}, {"WEIGHTS_0", 3}}},
                     {"indices", 4}}})}}})},
      {"buffers", {{{"uri", data_uri(bytes)}, {"byteLength", bytes.size()}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteLength", 60}, {"byteStride", 20}},
                       {{"buffer", 0}, {"byteOffset", joints_at}, {"byteLength", 12}},
                       {{"buffer", 0}, {"byteOffset", weights_at}, {"byteLength", 12}},
                       {{"buffer", 0}, {"byteOffset", indices_at}, {"byteLength", 3}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                     {{"bufferView", 0}, {"byteOffset", 12}, {"componentType", 5123}, {"normalized", true}, {"count", 3}, {"type", "VEC2"}},
                     {{"bufferView", 1}, {"componentType", 5121}, {"count", 3}, {"type", "VEC4"}},
                     {{"bufferView", 2}, {"componentType", 5121}, {"normalized", true}, {"count", 3}, {"type", "VEC4"}},
                     {{"bufferView", 3}, {"componentType", 5121}, {"count", 3}, {"type", "SCALAR"}}}}};
  auto model = load_json(dir, doc);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const Primitive& p = model->meshes[0].primitives[0];
  EXPECT_EQ(p.positions[1], glm::vec3(2, 0, 0));
  EXPECT_EQ(p.positions[2], glm::vec3(0, 3, 0));
  EXPECT_FLOAT_EQ(p.uvs[0].y, 1.0f);
  EXPECT_NEAR(p.uvs[1].x, 32768.0f / 65535.0f, 1e-7f);
  EXPECT_EQ(p.joints[0], glm::u16vec4(1, 0, 0, 0));
  EXPECT_FLOAT_EQ(p.weights[0].x, 0.5f);  // 255, 255 normalised to sum 1
  EXPECT_EQ(p.indices, (std::vector<uint32_t>{2, 1, 0}));
  ASSERT_EQ(model->skins.size(), 1u);
  EXPECT_EQ(model->skins[0].inverse_bind[1], glm::mat4(1.0f));  // absent: identity
  // A stride smaller than the element is refused; so is a joint index beyond the skin.
  doc["bufferViews"][0]["byteStride"] = 8;
  expect_error(load_json(dir, doc), "byteStride 8 is smaller");
  doc["bufferViews"][0]["byteStride"] = 20;
  doc["skins"][0]["joints"] = {0};
  expect_error(load_json(dir, doc), "uses joint 1 but skin 0 has 1 joints");
}

TEST(GltfHandmade, SparseAccessorReplacesElements) {
  const auto dir = test::scratch_dir("sparse");
  std::vector<unsigned char> bytes;
  test::append(bytes, uint16_t(2));
  test::append(bytes, uint16_t(0));  // padding
  for (float v : {5.f, 6.f, 7.f}) test::append(bytes, v);
  json doc = triangle(data_uri(triangle_bytes()), 36);
  doc["buffers"].push_back({{"uri", data_uri(bytes)}, {"byteLength", bytes.size()}});
  doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 2}});
  doc["bufferViews"].push_back({{"buffer", 1}, {"byteOffset", 4}, {"byteLength", 12}});
  doc["accessors"][0]["sparse"] = {{"count", 1},
                                   {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                                   {"values", {{"bufferView", 2}}}};
  auto model = load_json(dir, doc);
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->meshes[0].primitives[0].positions[2], glm::vec3(5, 6, 7));
  EXPECT_EQ(model->meshes[0].primitives[0].positions[1], glm::vec3(1, 0, 0));
  bytes[0] = 9;  // sparse index beyond the 3 elements
  doc["buffers"][1]["uri"] = data_uri(bytes);
  expect_error(load_json(dir, doc), "sparse index 9 is out of range");
}

// One node animated by `interpolation` keys at t = 0 and t = 1.
json animated(const std::string& interpolation, const std::vector<float>& rotations,
              const std::vector<float>& translations) {
  std::vector<unsigned char> bytes;
  for (float v : {0.f, 1.f}) test::append(bytes, v);
  for (float v : rotations) test::append(bytes, v);
  for (float v : translations) test::append(bytes, v);
  const size_t rotation_bytes = rotations.size() * 4, translation_bytes = translations.size() * 4;
  return {{"asset", {{"version", "2.0"}}},
          {"nodes", {{{"name", "root"}, {"translation", {0, 9, 0}}}}},
          {"buffers", {{{"uri", data_uri(bytes)}, {"byteLength", bytes.size()}}}},
          {"bufferViews", {{{"buffer", 0}, {"byteLength", 8}},
                           {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", rotation_bytes}},
                           {{"buffer", 0}, {"byteOffset", 8 + rotation_bytes}, {"byteLength", translation_bytes}}}},
          {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
                         {{"bufferView", 1}, {"componentType", 5126}, {"count", rotations.size() / 4}, {"type", "VEC4"}},
                         {{"bufferView", 2}, {"componentType", 5126}, {"count", translations.size() / 3}, {"type", "VEC3"}}}},
          {"animations", {{{"name", "test"},
                           {"samplers", {{{"input", 0}, {"output", 1}, {"interpolation", interpolation}},
                                         {{"input", 0}, {"output", 2}, {"interpolation", interpolation}}}},
                           {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}},
                                         {{"sampler", 1}, {"target", {{"node", 0}, {"path", "translation"}}}}}}}}}};
}

float yaw_deg(const glm::quat& q) { return degrees(2.0f * std::atan2(q.y, q.w)); }

const float kS = 0.70710678f;  // sin 45 degrees: a 90 degree turn about Y is (0, kS, 0, kS)

TEST(GltfHandmade, LinearAndStepSampling) {
  const auto dir = test::scratch_dir("sampling");
  auto linear = load_json(dir, animated("LINEAR", {0, 0, 0, 1, 0, kS, 0, kS}, {0, 0, 0, 3, 0, 0}));
  ASSERT_TRUE(linear.ok()) << linear.error().message;
  ASSERT_EQ(linear->animations.size(), 1u);
  const Motion& m = linear->animations[0];
  ASSERT_EQ(m.frame_count(), 31u);  // 1 s at 30 fps, both ends included
  EXPECT_NEAR(yaw_deg(m.frame_rotations(15)[0]), 45.0f, 1e-3f);  // slerp halfway
  EXPECT_NEAR(yaw_deg(m.frame_rotations(10)[0]), 30.0f, 1e-3f);
  EXPECT_NEAR(m.root_translations[15].x, 1.5f, 1e-5f);
  EXPECT_NEAR(m.root_translations[30].x, 3.0f, 1e-5f);

  auto step = load_json(dir, animated("STEP", {0, 0, 0, 1, 0, kS, 0, kS}, {0, 0, 0, 3, 0, 0}));
  ASSERT_TRUE(step.ok()) << step.error().message;
  const Motion& s = step->animations[0];
  EXPECT_NEAR(yaw_deg(s.frame_rotations(29)[0]), 0.0f, 1e-3f);  // holds the first key until t = 1
  EXPECT_NEAR(yaw_deg(s.frame_rotations(30)[0]), 90.0f, 1e-3f);
  EXPECT_FLOAT_EQ(s.root_translations[29].x, 0.0f);
  EXPECT_FLOAT_EQ(s.root_translations[30].x, 3.0f);
}

TEST(GltfHandmade, CubicSplineSampling) {
  const auto dir = test::scratch_dir("cubic");
  // Translation keys: value 0 at both ends, out-tangent 1 at key 0, in-tangent 0 at key 1.
  // Hermite (glTF appendix C) with interval 1: p(s) = (s^3 - 2 s^2 + s) * 1.
  const std::vector<float> translations = {0, 0, 0, /*v0*/ 0, 0, 0, /*out0*/ 1, 0, 0,
                                           /*in1*/ 0, 0, 0, /*v1*/ 0, 0, 0, 0, 0, 0};
  // Rotation keys: identity to 90 degrees about Y, zero tangents: an ease-in-out curve.
  const std::vector<float> rotations = {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0,
                                        0, 0, 0, 0, 0, kS, 0, kS, 0, 0, 0, 0};
  auto model = load_json(dir, animated("CUBICSPLINE", rotations, translations));
  ASSERT_TRUE(model.ok()) << model.error().message;
  const Motion& m = model->animations[0];
  for (int f : {6, 15, 24}) {
    const float s = f / 30.0f;
    EXPECT_NEAR(m.root_translations[f].x, s * s * s - 2 * s * s + s, 1e-5f) << "frame " << f;
  }
  // Halfway the ease curve is symmetric: the normalised mix of the two keys, 45 degrees.
  EXPECT_NEAR(yaw_deg(m.frame_rotations(15)[0]), 45.0f, 1e-2f);
  EXPECT_LT(yaw_deg(m.frame_rotations(6)[0]), 0.2f * 90.0f);  // slow start
  // CUBICSPLINE needs three values per key.
  expect_error(load_json(dir, animated("CUBICSPLINE", {0, 0, 0, 1, 0, kS, 0, kS}, translations)),
               "output values for 2 keys");
  expect_error(load_json(dir, animated("BOUNCY", {0, 0, 0, 1, 0, kS, 0, kS}, {0, 0, 0, 3, 0, 0})),
               "unknown interpolation 'BOUNCY'");
}

TEST(GltfHandmade, RequiredUnsupportedExtensionIsRefused) {
  const auto dir = test::scratch_dir("extension");
  json doc = triangle(data_uri(triangle_bytes()), 36);
  doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  expect_error(load_json(dir, doc), "requires extension KHR_draco_mesh_compression");
}

TEST(GltfHandmade, VrmHumanoidIsKept) {
  const auto dir = test::scratch_dir("vrm");
  json doc = {{"asset", {{"version", "2.0"}}},
              {"nodes", {{{"name", "J_Head"}}, {{"name", "J_Hips"}, {"children", {0}}}}},
              {"extensionsUsed", {"VRMC_vrm"}},
              {"extensions", {{"VRMC_vrm", {{"specVersion", "1.0"},
                                            {"humanoid", {{"humanBones", {{"hips", {{"node", 1}}}, {"head", {{"node", 0}}}}}}}}}}}};
  auto model = load_json(dir, doc, "model.vrm");
  ASSERT_TRUE(model.ok()) << model.error().message;
  ASSERT_TRUE(model->extras.count("vrm_humanoid"));
  EXPECT_EQ(json::parse(model->extras["vrm_humanoid"])["specVersion"], "1.0");
  EXPECT_EQ(model->extras["vrm_version"], "1");
  const json bones = json::parse(model->extras["vrm_human_bones"]);
  EXPECT_EQ(bones["hips"], "J_Hips");
  EXPECT_EQ(bones["head"], "J_Head");
  // VRM 0.x: humanBones is an array of {bone, node}.
  doc["extensions"] = {{"VRM", {{"humanoid", {{"humanBones", {{{"bone", "hips"}, {"node", 1}}}}}}}}};
  model = load_json(dir, doc, "model0.vrm");
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->extras["vrm_version"], "0");
  EXPECT_EQ(json::parse(model->extras["vrm_human_bones"])["hips"], "J_Hips");
}

// Every prefix of a small valid .gltf fails with one line naming the file, never a crash.
TEST(GltfHandmade, EveryTruncationGivesOneLine) {
  const auto dir = test::scratch_dir("truncated_json");
  const std::string text = animated("LINEAR", {0, 0, 0, 1, 0, kS, 0, kS}, {0, 0, 0, 3, 0, 0}).dump();
  for (size_t keep = 0; keep < text.size(); keep += 7) {
    test::write_text(dir / "cut.gltf", text.substr(0, keep));
    auto model = load_gltf((dir / "cut.gltf").string());
    ASSERT_FALSE(model.ok()) << keep;
    ASSERT_NE(model.error().message.find("cut.gltf"), std::string::npos) << model.error().message;
    ASSERT_EQ(model.error().message.find('\n'), std::string::npos) << model.error().message;
  }
}

TEST(GltfHandmade, TruncatedAndGarbageGlb) {
  const std::string path = test::shared_data("characters/RobotExpressive.glb");
  if (!fs::exists(path)) GTEST_SKIP() << "absent: " << path;
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto dir = test::scratch_dir("glb");
  for (size_t keep : {size_t(10), size_t(100), bytes.size() / 2, bytes.size() - 1}) {
    test::write_bytes(dir / "cut.glb", std::vector<unsigned char>(bytes.begin(), bytes.begin() + keep));
    auto model = load_gltf((dir / "cut.glb").string());
    EXPECT_FALSE(model.ok()) << "kept " << keep << " bytes";
    if (!model.ok()) {
      EXPECT_NE(model.error().message.find("cut.glb"), std::string::npos);
    }
  }
  // Flipped bytes inside the binary chunk must not crash (they may or may not load).
  std::vector<unsigned char> noisy = bytes;
  for (size_t i = noisy.size() / 2; i < noisy.size(); i += 97) noisy[i] ^= 0xFF;
  test::write_bytes(dir / "noisy.glb", noisy);
  auto noisy_model = load_gltf((dir / "noisy.glb").string());
  if (!noisy_model.ok()) {
    EXPECT_EQ(noisy_model.error().message.find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace dx

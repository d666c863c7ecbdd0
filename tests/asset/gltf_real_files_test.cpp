// glTF import against real files: RobotExpressive (three.js export) and the assimp test models,
// valid and deliberately broken.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "asset_test_util.hpp"
#include "deixis/asset/gltf_import.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

TEST(GltfRealFiles, RobotExpressiveHasItsDocumentedContents) {
  const std::string path = test::shared_data("characters/RobotExpressive.glb");
  if (!fs::exists(path)) GTEST_SKIP() << "absent: " << path;
  auto model = load_gltf(path);
  ASSERT_TRUE(model.ok()) << model.error().message;
  // 84 nodes in the file, each one joint; the skins bind 43 of them (shared/data/README.md).
  EXPECT_EQ(model->skeleton.size(), 84u);
  EXPECT_TRUE(model->skeleton.validate().ok());
  ASSERT_EQ(model->skins.size(), 4u);
  for (const auto& skin : model->skins) {
    EXPECT_EQ(skin.joints.size(), 43u);
    EXPECT_EQ(skin.joints, model->skins[0].joints);  // four skins share one joint set
    EXPECT_EQ(skin.inverse_bind.size(), 43u);
  }
  EXPECT_EQ(model->meshes.size(), 19u);
  ASSERT_EQ(model->animations.size(), 14u);
  std::set<std::string> names;
  for (const auto& motion : model->animations) {
    names.insert(motion.name);
    EXPECT_TRUE(motion.validate(model->skeleton).ok()) << motion.name;
    EXPECT_FLOAT_EQ(motion.frame_rate, 30.0f);
    EXPECT_GT(motion.duration(), 0.1) << motion.name;
  }
  EXPECT_TRUE(names.count("Wave") && names.count("Idle") && names.count("ThumbsUp"));
  // Parents come first, and named bones keep their names.
  const auto hand = model->skeleton.find("LowerArmR");
  const auto upper = model->skeleton.find("UpperArmR");
  ASSERT_TRUE(hand && upper);
  EXPECT_EQ(model->skeleton.parents[*hand], *upper);
  // Every mesh has triangles and in-range indices; skinned instances exist.
  for (const auto& mesh : model->meshes)
    for (const auto& p : mesh.primitives) {
      EXPECT_EQ(p.indices.size() % 3, 0u);
      for (uint32_t i : p.indices) ASSERT_LT(i, p.positions.size());
    }
  int skinned = 0;
  for (const auto& instance : model->instances) skinned += instance.skin >= 0;
  EXPECT_EQ(skinned, 4);
  EXPECT_FALSE(model->materials.empty());
}

TEST(GltfRealFiles, RobotExpressiveWaveMovesTheRightArm) {
  const std::string path = test::shared_data("characters/RobotExpressive.glb");
  if (!fs::exists(path)) GTEST_SKIP() << "absent: " << path;
  auto model = load_gltf(path);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const Motion* wave = nullptr;
  for (const auto& m : model->animations)
    if (m.name == "Wave") wave = &m;
  ASSERT_NE(wave, nullptr);
  // The file's Wave keys turn the right forearm by tens of degrees (its lowest key-to-first-key
  // quaternion dot is about 0.7).
  const int arm = *model->skeleton.find("LowerArmR");
  float smallest_dot = 1.0f;
  const glm::quat first = wave->frame_rotations(0)[arm];
  for (size_t f = 0; f < wave->frame_count(); ++f)
    smallest_dot = std::min(smallest_dot, std::abs(glm::dot(first, wave->frame_rotations(f)[arm])));
  EXPECT_LT(smallest_dot, 0.9f) << "the forearm hardly rotates during Wave";
  // A joint the clip does not animate stays at its rest rotation.
  const int foot = *model->skeleton.find("FootL");
  for (size_t f = 0; f < wave->frame_count(); ++f)
    ASSERT_GT(std::abs(glm::dot(wave->frame_rotations(f)[foot], model->skeleton.rest_local[foot].rotation)), 0.9999f);
}

TEST(GltfRealFiles, AssimpValidFilesLoad) {
  const fs::path root = fs::path(test::kAssimpModels) / "glTF2";
  if (!fs::exists(root)) GTEST_SKIP() << "absent: " << root << " (Debian package assimp-testmodels)";
  for (const char* file : {"BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
                           "BoxTextured-glTF-Embedded/BoxTextured.gltf", "simple_skin/simple_skin.gltf",
                           "2CylinderEngine-glTF-Binary/2CylinderEngine.glb"}) {
    auto model = load_gltf((root / file).string());
    ASSERT_TRUE(model.ok()) << file << ": " << model.error().message;
    EXPECT_FALSE(model->meshes.empty()) << file;
  }
  auto box = load_gltf((root / "BoxTextured-glTF/BoxTextured.gltf").string());
  ASSERT_TRUE(box.ok());
  ASSERT_FALSE(box->materials.empty());
  ASSERT_GE(box->materials[0].base_color_texture, 0);
  const auto& image = box->images[box->materials[0].base_color_texture];
  EXPECT_GT(image.width, 0);
  EXPECT_EQ(image.rgba.size(), size_t(image.width) * image.height * 4);
  auto skin = load_gltf((root / "simple_skin/simple_skin.gltf").string());
  ASSERT_TRUE(skin.ok());
  ASSERT_EQ(skin->skins.size(), 1u);
  EXPECT_EQ(skin->skins[0].joints.size(), 2u);
  ASSERT_EQ(skin->animations.size(), 1u);
}

// Each deliberately broken file fails with one line naming the file, or loads (where tinygltf
// and our checks find the file acceptable); never a crash or a hang.
TEST(GltfRealFiles, AssimpBrokenFilesGiveOneLineErrors) {
  const fs::path root = fs::path(test::kAssimpModels) / "glTF2";
  if (!fs::exists(root)) GTEST_SKIP() << "absent: " << root << " (Debian package assimp-testmodels)";
  struct Case {
    const char* file;
    bool must_fail;
  };
  const Case cases[] = {
      {"IncorrectVertexArrays/Cube.gltf", true},
      {"IndexOutOfRange/IndexOutOfRange.gltf", true},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf", true},
      {"MissingBin/BoxTextured.gltf", true},
      {"RecursiveNodes/RecursiveNodes.gltf", true},
      {"SchemaFailures/sceneWrongType.gltf", false},
      {"wrongTypes/badArray.gltf", false},
      {"wrongTypes/badExtension.gltf", false},
      {"wrongTypes/badNumber.gltf", false},
      {"wrongTypes/badObject.gltf", false},
      {"wrongTypes/badString.gltf", false},
      {"wrongTypes/badUint.gltf", false},
      {"draco/2CylinderEngine.gltf", true},
      {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", false},
      {"TestNoRootNode/NoScene.gltf", false},
      {"TestNoRootNode/SceneWithoutNodes.gltf", false},
  };
  for (const auto& c : cases) {
    const std::string path = (root / c.file).string();
    if (!fs::exists(path)) continue;
    auto model = load_gltf(path);
    if (model.ok()) {
      EXPECT_FALSE(c.must_fail) << c.file << " loaded but is broken";
      EXPECT_TRUE(model->skeleton.validate().ok()) << c.file;
      continue;
    }
    const std::string& message = model.error().message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind(path, 0), 0u) << "error does not start with the file name: " << message;
    std::printf("  %s -> %s\n", c.file, message.c_str());
  }
}

}  // namespace
}  // namespace dx

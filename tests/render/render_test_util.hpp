#pragma once
// Helpers for the renderer tests: golden-image checks, small synthetic models, running the
// deixis binary.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "deixis/asset/model.hpp"
#include "deixis/render/image.hpp"
#include "deixis/render/mesh_data.hpp"
#include "deixis/render/scene.hpp"
#include "support/command.hpp"

namespace dx::render {

// Compares `image` with tests/golden/<name>.png: at most 0.1% of pixels may differ by more than
// 5/255. DEIXIS_BLESS=1 writes the golden instead. On failure the actual and difference images
// are written under the test binary folder and their paths printed.
inline void expect_golden(const std::string& name, const RgbaImage& image) {
  namespace fs = std::filesystem;
  const fs::path golden = fs::path(DEIXIS_GOLDEN_DIR) / (name + ".png");
  const char* bless = std::getenv("DEIXIS_BLESS");
  if (bless && *bless && std::string(bless) != "0") {
    ASSERT_TRUE(write_png(golden.string(), image).ok());
    std::printf("blessed %s\n", golden.c_str());
    return;
  }
  auto expected = read_png(golden.string());
  ASSERT_TRUE(expected) << expected.error().message << " (bless with DEIXIS_BLESS=1)";
  auto diff = compare_images(image, *expected, 5);
  ASSERT_TRUE(diff) << diff.error().message;
  if (diff->fraction() > 0.001) {
    const fs::path out = fs::path(DEIXIS_TEST_BINARY_DIR) / "golden_failures";
    fs::create_directories(out);
    const fs::path actual = out / (name + "_actual.png"), visual = out / (name + "_diff.png");
    (void)write_png(actual.string(), image);
    (void)write_png(visual.string(), diff->visual);
    ADD_FAILURE() << name << ": " << diff->differing << " of " << diff->total << " pixels differ by more than 5/255 (max "
                  << diff->max_delta << "); actual: " << actual << ", difference: " << visual << ", golden: " << golden;
  }
}

inline Scene test_scene() {
  Scene scene;
  scene.camera.position = {0.0f, 0.7f, 2.6f};
  scene.camera.target = {0.0f, 0.6f, 0.0f};
  return scene;
}

// A 1 m bar standing on the origin, skinned to two joints (lower and upper half).
inline Model two_joint_bar() {
  Model model;
  model.source_path = "test_bar.glb";
  model.skeleton.joint_names = {"root", "mid"};
  model.skeleton.parents = {-1, 0};
  model.skeleton.rest_local.resize(2);
  model.skeleton.rest_local[1].translation = {0.0f, 0.5f, 0.0f};
  MeshData box = make_shape(Shape::Box);
  Primitive primitive;
  for (const Vertex& v : box.vertices) {
    const glm::vec3 p = v.position * glm::vec3(0.2f, 1.0f, 0.2f) + glm::vec3(0.0f, 0.5f, 0.0f);
    primitive.positions.push_back(p);
    primitive.normals.push_back(v.normal);
    primitive.joints.push_back(glm::u16vec4(p.y > 0.5f ? 1 : 0, 0, 0, 0));
    primitive.weights.push_back(glm::vec4(1.0f, 0.0f, 0.0f, 0.0f));
  }
  primitive.indices = box.indices;
  model.meshes.push_back({"bar", {primitive}});
  model.skins.push_back({"skin", {0, 1}, {glm::mat4(1.0f), glm::translate(glm::mat4(1.0f), glm::vec3(0, -0.5f, 0))}});
  MeshInstance instance;
  instance.mesh = 0;
  instance.skin = 0;
  model.instances.push_back(instance);
  return model;
}

using test::CommandResult;
using test::run_command;

inline std::string deixis_binary() { return std::string(DEIXIS_BIN_DIR) + "/deixis"; }

}  // namespace dx::render

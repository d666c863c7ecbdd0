// Renderer tests on lavapipe with the Khronos validation layer: any validation message fails.
// Golden images live in tests/golden/; bless them with
//   DEIXIS_BLESS=1 ./build/bin/render_tests --gtest_filter='Golden*'
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <imgui.h>

#include "deixis/render/renderer.hpp"
#include "deixis/render/stage.hpp"
#include "deixis/render/ui_panels.hpp"
#include "render_test_util.hpp"

namespace dx::render {
namespace {

namespace fs = std::filesystem;

constexpr uint32_t kWidth = 320, kHeight = 240;

RendererOptions test_options(bool ui = false) {
  RendererOptions options;
  options.width = kWidth;
  options.height = kHeight;
  options.gpu.validation = true;
  options.ui = ui;
  options.shader_dir = DEIXIS_SHADER_DIR;
  return options;
}

std::unique_ptr<Renderer> make_renderer(bool ui = false, const RendererOptions& base = test_options()) {
  RendererOptions options = base;
  options.ui = ui;
  auto renderer = Renderer::create(options);
  EXPECT_TRUE(renderer) << (renderer ? "" : renderer.error().message);
  if (!renderer) return nullptr;
  EXPECT_TRUE((*renderer)->gpu().validation_enabled()) << "VK_LAYER_KHRONOS_validation is not installed";
  return std::move(*renderer);
}

void expect_no_validation_messages(Renderer& renderer) {
  const auto counts = renderer.gpu().validation_counts();
  EXPECT_EQ(counts.errors, 0);
  EXPECT_EQ(counts.warnings, 0);
}

RgbaImage draw_and_read(Renderer& renderer, const Scene& scene, const UiCallback* ui = nullptr) {
  Status drawn = renderer.draw(scene, ui);
  EXPECT_TRUE(drawn.ok()) << drawn.message();
  auto image = renderer.read_back();
  EXPECT_TRUE(image) << (image ? "" : image.error().message);
  return image ? *image : RgbaImage{};
}

Stage load(Renderer& renderer, const std::string& scenario, const std::string& character) {
  auto stage = load_stage(renderer, {scenario, character});
  EXPECT_TRUE(stage) << (stage ? "" : stage.error().message);
  return stage ? std::move(*stage) : Stage{};
}

const std::string kTrainer = std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb";
// A frozen copy of content/scenarios/default.json, so content edits do not move the goldens.
const std::string kScenario = std::string(DEIXIS_SOURCE_DIR) + "/tests/render/data/golden_scenario.json";
const std::string kRobot = std::string(DEIXIS_SHARED_DATA_DIR) + "/characters/RobotExpressive.glb";

TEST(Golden, Trainer) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Stage stage = load(*renderer, "", kTrainer);
  stage.update(*renderer, 0.0);
  const RgbaImage image = draw_and_read(*renderer, stage.scene);
  // A lit figure over the background: a good share of the frame is not background colour.
  EXPECT_GT(non_uniform_fraction(image), 0.3);
  expect_golden("trainer", image);
  expect_no_validation_messages(*renderer);
}

TEST(Golden, RobotExpressive) {
  if (!fs::exists(kRobot)) GTEST_SKIP() << kRobot << " absent (../shared/data not mounted)";
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Stage stage = load(*renderer, "", kRobot);
  const ModelInfo& info = renderer->model_info(stage.scene.characters[0].model);
  ASSERT_GE(default_animation(info.model), 0) << "RobotExpressive has animations";
  stage.update(*renderer, 0.5);
  const RgbaImage animated = draw_and_read(*renderer, stage.scene);
  expect_golden("robot_expressive", animated);
  // The animation moves the mesh: another time gives another picture.
  stage.update(*renderer, 1.3);
  const RgbaImage later = draw_and_read(*renderer, stage.scene);
  auto diff = compare_images(animated, later);
  ASSERT_TRUE(diff);
  EXPECT_GT(diff->differing, 50u);
  expect_no_validation_messages(*renderer);
}

TEST(Golden, ScenarioWithSelectedObject) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Stage stage = load(*renderer, kScenario, "");
  ASSERT_FALSE(stage.scene.objects.empty());
  stage.update(*renderer, 0.0);
  const RgbaImage plain = draw_and_read(*renderer, stage.scene);
  stage.scene.selected = stage.find_object("crate");
  ASSERT_GE(stage.scene.selected, 0);
  const RgbaImage selected = draw_and_read(*renderer, stage.scene);
  expect_golden("scenario_selected", selected);
  // The highlight is visible: a clear patch of pixels changes.
  auto diff = compare_images(selected, plain, 20);
  ASSERT_TRUE(diff);
  EXPECT_GT(diff->differing, 200u);
  expect_no_validation_messages(*renderer);
}

TEST(Golden, UiPanels) {
  auto renderer = make_renderer(true);
  ASSERT_TRUE(renderer);
  Stage stage = load(*renderer, kScenario, "");
  stage.update(*renderer, 0.0);
  UiState state;
  state.device = "lavapipe";  // fixed text: the golden must not depend on the driver version
  const UiCallback panels = [&] { draw_panels(stage.scene, state); };
  const RgbaImage without = draw_and_read(*renderer, stage.scene);
  draw_and_read(*renderer, stage.scene, &panels);  // ImGui shows auto-sized windows from frame 2
  const RgbaImage with = draw_and_read(*renderer, stage.scene, &panels);
  expect_golden("ui_panels", with);
  auto diff = compare_images(with, without, 20);
  ASSERT_TRUE(diff);
  EXPECT_GT(diff->differing, 2000u) << "the panel covers part of the frame";
  expect_no_validation_messages(*renderer);
}

// Clicking a debug-layer checkbox in the UI (mouse events through ImGui, offscreen) turns the
// layer off, and its lines leave the picture.
TEST(Ui, ClickingALayerCheckboxHidesItsLines) {
  auto renderer = make_renderer(true);
  ASSERT_TRUE(renderer);
  Scene scene = test_scene();
  scene.debug.cone({0.8f, 1.0f, 0}, {1, 0, 0}, 0.6f, 0.3f, {1, 0, 1, 1});
  UiState state;
  const UiCallback panels = [&] { draw_panels(scene, state); };
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(-1, -1);
  draw_and_read(*renderer, scene, &panels);  // lays the panel out
  const RgbaImage before = draw_and_read(*renderer, scene, &panels);
  const glm::vec4 rect = state.layer_checkbox_rects[size_t(DebugLayer::Cone)];
  ASSERT_GT(rect.z, rect.x) << "the checkbox was not laid out";
  const ImVec2 centre(0.5f * (rect.x + rect.z), 0.5f * (rect.y + rect.w));
  ASSERT_TRUE(scene.debug.enabled[size_t(DebugLayer::Cone)]);
  for (bool down : {false, true, false}) {  // hover, press, release
    io.MousePos = centre;
    io.MouseDown[0] = down;
    draw_and_read(*renderer, scene, &panels);
  }
  io.MousePos = ImVec2(-1, -1);
  EXPECT_FALSE(scene.debug.enabled[size_t(DebugLayer::Cone)]) << "the click did not toggle the layer";
  EXPECT_TRUE(scene.debug.enabled[size_t(DebugLayer::Target)]) << "another layer changed";
  const RgbaImage after = draw_and_read(*renderer, scene, &panels);
  auto diff = compare_images(after, before, 20);
  ASSERT_TRUE(diff);
  EXPECT_GT(diff->differing, 50u) << "the cone's lines should be gone";
  expect_no_validation_messages(*renderer);
}

TEST(Renderer, CameraNamesComeFromTheScenario) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Stage stage = load(*renderer, kScenario, "");
  EXPECT_TRUE(stage.use_camera("side").ok());
  Status missing = stage.use_camera("nope");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("default"), std::string::npos) << "lists the available cameras";
}

TEST(Renderer, DebugLayersAreDrawnOnlyWhenEnabled) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Scene scene = test_scene();
  const RgbaImage empty = draw_and_read(*renderer, scene);
  scene.debug.cone({0, 1, 0}, {1, 0, 0}, 1.0f, 0.3f, {1, 0, 1, 1});
  scene.debug.marker({0, 0.5f, 0}, 0.3f, {0, 1, 1, 1});
  const RgbaImage with_lines = draw_and_read(*renderer, scene);
  auto diff = compare_images(with_lines, empty);
  ASSERT_TRUE(diff);
  EXPECT_GT(diff->differing, 100u);
  scene.debug.enabled[size_t(DebugLayer::Cone)] = false;
  scene.debug.enabled[size_t(DebugLayer::Target)] = false;
  const RgbaImage disabled = draw_and_read(*renderer, scene);
  diff = compare_images(disabled, empty, 0);
  ASSERT_TRUE(diff);
  EXPECT_EQ(diff->differing, 0u);
  expect_no_validation_messages(*renderer);
}

TEST(Renderer, PoseFromTheCallerMovesTheSkinnedMesh) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  auto id = renderer->add_model(two_joint_bar());
  ASSERT_TRUE(id) << id.error().message;
  Scene scene = test_scene();
  scene.characters.push_back({*id});
  const RgbaImage rest = draw_and_read(*renderer, scene);
  // Bend the second joint 90 degrees: the upper half of the bar swings sideways.
  std::vector<glm::mat4> pose = renderer->model_info(*id).rest_joint_model;
  pose[1] = pose[1] * glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 0, 1));
  scene.characters[0].joint_model = pose;
  const RgbaImage bent = draw_and_read(*renderer, scene);
  auto diff = compare_images(bent, rest, 20);
  ASSERT_TRUE(diff);
  EXPECT_GT(diff->differing, 300u);
  expect_no_validation_messages(*renderer);
}

// A 1 m quad facing away from the test camera (its front is -Z), with one material.
Model back_facing_quad(bool double_sided) {
  Model model;
  model.source_path = "quad.glb";
  model.skeleton.joint_names = {"root"};
  model.skeleton.parents = {-1};
  model.skeleton.rest_local.resize(1);
  Primitive quad;
  quad.positions = {{-0.5f, 0.1f, 0.0f}, {0.5f, 0.1f, 0.0f}, {0.5f, 1.1f, 0.0f}, {-0.5f, 1.1f, 0.0f}};
  quad.normals.assign(4, glm::vec3(0.0f, 0.0f, -1.0f));
  quad.indices = {0, 2, 1, 0, 3, 2};  // counter-clockwise seen from -Z
  quad.material = 0;
  model.meshes.push_back({"quad", {quad}});
  Material material{"paint", glm::vec4(0.9f, 0.2f, 0.1f, 1.0f)};
  material.double_sided = double_sided;
  model.materials.push_back(material);
  MeshInstance instance;
  instance.mesh = 0;
  model.instances.push_back(instance);
  return model;
}

// glTF: a single-sided material is culled from behind; a double-sided one is drawn.
TEST(Renderer, BackFacesAreCulledUnlessTheMaterialIsDoubleSided) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Scene scene = test_scene();
  scene.ground = false;
  const RgbaImage empty = draw_and_read(*renderer, scene);
  for (bool double_sided : {false, true}) {
    auto id = renderer->add_model(back_facing_quad(double_sided));
    ASSERT_TRUE(id) << id.error().message;
    scene.characters = {{*id}};
    const RgbaImage image = draw_and_read(*renderer, scene);
    auto diff = compare_images(image, empty, 20);
    ASSERT_TRUE(diff);
    if (double_sided)
      EXPECT_GT(diff->differing, 2000u) << "the double-sided quad should cover part of the view";
    else
      EXPECT_EQ(diff->differing, 0u) << "the single-sided quad is seen from behind and should be culled";
  }
  expect_no_validation_messages(*renderer);
}

// Levels of detail at the default half-pixel budget: fewer triangles, the same picture (within
// 1% of pixels by more than 5/255; the golden tolerance is 0.1%).
TEST(Renderer, LevelsOfDetailDrawFewerTrianglesForTheSamePicture) {
  RgbaImage images[2];
  uint64_t triangles[2] = {0, 0}, shadow_triangles[2] = {0, 0};
  for (int lod = 0; lod < 2; ++lod) {
    RendererOptions options = test_options();
    options.lod_pixel_error = lod ? 0.5f : 0.0f;
    auto renderer = make_renderer(false, options);
    ASSERT_TRUE(renderer);
    Stage stage = load(*renderer, kScenario, kTrainer);
    images[lod] = draw_and_read(*renderer, stage.scene);
    triangles[lod] = renderer->last_frame_stats().triangles;
    shadow_triangles[lod] = renderer->last_frame_stats().shadow_triangles;
    expect_no_validation_messages(*renderer);
  }
  EXPECT_LT(triangles[1], triangles[0] * 3 / 4);
  EXPECT_LT(shadow_triangles[1], shadow_triangles[0] * 3 / 4);
  auto diff = compare_images(images[1], images[0], 5);
  ASSERT_TRUE(diff);
  EXPECT_LT(diff->fraction(), 0.01) << diff->differing << " pixels differ";
}

TEST(BadInput, MeshWithoutNormalsUsesFlatNormals) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Model model = two_joint_bar();
  model.meshes[0].primitives[0].normals.clear();
  auto id = renderer->add_model(model);
  ASSERT_TRUE(id) << id.error().message;
  const auto& warnings = renderer->model_info(*id).warnings;
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("flat"), std::string::npos);
  Scene scene = test_scene();
  scene.characters.push_back({*id});
  const RgbaImage image = draw_and_read(*renderer, scene);
  EXPECT_GT(non_uniform_fraction(image), 0.02);
  expect_no_validation_messages(*renderer);
}

TEST(BadInput, OutOfRangeJointIndicesAreDropped) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Model model = two_joint_bar();
  for (auto& j : model.meshes[0].primitives[0].joints) j.x = 40;  // the skin has 2 joints
  auto id = renderer->add_model(model);
  ASSERT_TRUE(id) << id.error().message;
  bool reported = false;
  for (const auto& w : renderer->model_info(*id).warnings) reported |= w.find("joint indices") != std::string::npos;
  EXPECT_TRUE(reported);
  Scene scene = test_scene();
  scene.characters.push_back({*id});
  draw_and_read(*renderer, scene);
  expect_no_validation_messages(*renderer);
}

TEST(BadInput, UndecodedTextureFallsBackToGrey) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Model model = two_joint_bar();
  model.images.push_back(dx::Image{"broken.png", 0, 0, {}});
  model.materials.push_back(Material{"textured", glm::vec4(1.0f), 0});
  model.meshes[0].primitives[0].material = 0;
  auto id = renderer->add_model(model);
  ASSERT_TRUE(id) << id.error().message;
  bool grey = false;
  for (const auto& w : renderer->model_info(*id).warnings) grey |= w.find("grey") != std::string::npos && w.find("broken.png") != std::string::npos;
  EXPECT_TRUE(grey);
  Scene scene = test_scene();
  scene.characters.push_back({*id});
  draw_and_read(*renderer, scene);
  expect_no_validation_messages(*renderer);
}

TEST(BadInput, MalformedMeshIsRejectedWithItsName) {
  auto renderer = make_renderer();
  ASSERT_TRUE(renderer);
  Model model = two_joint_bar();
  model.meshes[0].primitives[0].indices.push_back(999);
  model.meshes[0].primitives[0].indices.push_back(0);
  model.meshes[0].primitives[0].indices.push_back(1);
  auto id = renderer->add_model(model);
  ASSERT_FALSE(id);
  EXPECT_NE(id.error().message.find("bar"), std::string::npos);
  EXPECT_NE(id.error().message.find("999"), std::string::npos);
}

TEST(BadInput, MissingShaderFolderNamesTheFile) {
  RendererOptions options;
  options.shader_dir = "/nonexistent/shaders";
  options.ui = false;
  auto renderer = Renderer::create(options);
  ASSERT_FALSE(renderer);
  EXPECT_NE(renderer.error().message.find("/nonexistent/shaders/mesh.vert.spv"), std::string::npos);
  EXPECT_NE(renderer.error().message.find("cannot open"), std::string::npos);
}

TEST(BadInput, InvalidShaderFileIsRefused) {
  const fs::path dir = fs::temp_directory_path() / "deixis_bad_shaders";
  fs::create_directories(dir);
  for (const auto& entry : fs::directory_iterator(DEIXIS_SHADER_DIR))
    fs::copy_file(entry.path(), dir / entry.path().filename(), fs::copy_options::overwrite_existing);
  std::ofstream(dir / "mesh.frag.spv", std::ios::binary | std::ios::trunc) << "this is not SPIR-V, just text...";
  RendererOptions options;
  options.shader_dir = dir.string();
  options.ui = false;
  auto renderer = Renderer::create(options);
  ASSERT_FALSE(renderer);
  EXPECT_NE(renderer.error().message.find("mesh.frag.spv"), std::string::npos);
  EXPECT_NE(renderer.error().message.find("not a SPIR-V module"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Device, ForcingAMissingGpuListsTheDevices) {
  RendererOptions options;
  options.gpu.gpu = "no-such-gpu-xyz";
  options.ui = false;
  auto renderer = Renderer::create(options);
  ASSERT_FALSE(renderer);
  EXPECT_NE(renderer.error().message.find("no-such-gpu-xyz"), std::string::npos);
  EXPECT_NE(renderer.error().message.find("llvmpipe"), std::string::npos) << renderer.error().message;
}

TEST(Device, ForcingLavapipeByNameWorks) {
  RendererOptions options;
  options.gpu.gpu = "LLVMPIPE";  // case-insensitive substring
  options.ui = false;
  options.shader_dir = DEIXIS_SHADER_DIR;
  auto renderer = Renderer::create(options);
  ASSERT_TRUE(renderer) << renderer.error().message;
  EXPECT_NE((*renderer)->device_name().find("llvmpipe"), std::string::npos);
}

}  // namespace
}  // namespace dx::render

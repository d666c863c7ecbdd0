// What glTF 2.0 asks of the files save_gltf writes, checked on the bytes (GltfExportSpec, no
// validator needed), and every kind of glTF the project writes passes the Khronos glTF Validator with no error and no
// warning: the shipped content, `deixis point --out`, `deixis convert` (BVH and glTF input),
// `deixis db export`, and save_gltf on a synthetic skinned model. The validator is the npm package
// gltf-validator run by tools/gltf_validate.sh; these tests skip, saying why, when node or the
// package is missing (install: tools/gltf_validate.sh --dir <build>/tools/gltf-validator --install-only).
#include <gtest/gtest.h>

#include <cstdlib>

#include "asset_test_util.hpp"
#include "deixis/asset/gltf_export.hpp"
#include "deixis/asset/gltf_import.hpp"
#include "support/command.hpp"
#include "support/glb_file.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

constexpr int kUnavailable = 77;  // tools/gltf_validate.sh: no node, or the package is not installed

std::string validator_dir() {
  if (const char* dir = std::getenv("DEIXIS_GLTF_VALIDATOR_DIR"); dir && *dir) return dir;
  return (fs::path(DEIXIS_BIN_DIR).parent_path() / "tools" / "gltf-validator").string();
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

test::CommandResult run_validator(const std::vector<std::string>& files) {
  std::string command = quoted(std::string(DEIXIS_SOURCE_DIR) + "/tools/gltf_validate.sh") + " --dir " +
                        quoted(validator_dir());
  for (const auto& f : files) command += " " + quoted(f);
  return test::run_command(command);
}

std::vector<std::string> gltf_files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".glb" || ext == ".gltf") out.push_back(entry.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Without the package (or without node) the script says so and exits 77, which the tests below
// turn into a skip; it never installs anything unless asked to.
TEST(GltfValidateScript, MissingValidatorIsUnavailableNotAFailure) {
  const auto dir = test::scratch_dir("validator_absent");
  const auto result = test::run_command(quoted(std::string(DEIXIS_SOURCE_DIR) + "/tools/gltf_validate.sh") +
                                        " --dir " + quoted((dir / "none").string()) + " x.glb");
  EXPECT_EQ(result.exit_code, kUnavailable) << result.output;
  EXPECT_NE(result.output.find("validator unavailable"), std::string::npos) << result.output;
  EXPECT_FALSE(fs::exists(dir / "none"));
  EXPECT_EQ(test::run_command(quoted(std::string(DEIXIS_SOURCE_DIR) + "/tools/gltf_validate.sh")).exit_code, 2);
}

class GltfValidator : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto check = test::run_command(quoted(std::string(DEIXIS_SOURCE_DIR) + "/tools/gltf_validate.sh") +
                                         " --check --dir " + quoted(validator_dir()));
    if (check.exit_code == kUnavailable) GTEST_SKIP() << check.output;
    ASSERT_EQ(check.exit_code, 0) << check.output;
  }

  // Every file exists and the validator reports no error and no warning in any of them.
  static void expect_valid(const std::vector<std::string>& files) {
    ASSERT_FALSE(files.empty());
    for (const auto& f : files) ASSERT_TRUE(fs::exists(f)) << f << " was not written";
    const auto result = run_validator(files);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("0 errors, 0 warnings"), std::string::npos) << result.output;
  }

  static std::string deixis_ok(const std::string& args) {
    const auto result = test::run_deixis(args, true);
    EXPECT_EQ(result.exit_code, 0) << "deixis " << args << "\n" << result.output;
    return result.output;
  }

  // `deixis convert [options] IN OUT` into the test's scratch folder; returns OUT's path.
  static std::string convert(const fs::path& dir, const std::string& in, const std::string& out,
                             const std::string& options = "") {
    const std::string path = (dir / out).string();
    deixis_ok("convert " + options + " " + quoted(in) + " " + quoted(path));
    return path;
  }
};

// The validator itself is wired up: a file whose declared max is not its data's fails,
// naming the codes and JSON pointers.
TEST_F(GltfValidator, ReportsErrorsAndWarningsWithTheirPointers) {
  const auto dir = test::scratch_dir("validator_bad");
  std::vector<unsigned char> bin;
  for (float v : {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}) test::append(bin, v);  // POSITION
  const std::string gltf = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)" +
                           test::base64(bin) + R"("}],"bufferViews":[{"buffer":0,"byteLength":36,"target":34962}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1.1,1,0]}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  test::write_text(dir / "bad.gltf", gltf);
  const auto result = run_validator({(dir / "bad.gltf").string()});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("ACCESSOR_MAX_MISMATCH /accessors/0/max/0"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("1 errors"), std::string::npos) << result.output;
  const auto missing = run_validator({(dir / "missing.glb").string()});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("cannot read"), std::string::npos) << missing.output;
}

TEST_F(GltfValidator, ShippedContentIsValid) {
  const auto files = gltf_files_in(fs::path(DEIXIS_SOURCE_DIR) / "content");
  ASSERT_FALSE(files.empty());
  expect_valid(files);
}

TEST_F(GltfValidator, PointOutIsValid) {
  const auto dir = test::scratch_dir("validator_point");
  const std::string glb = (dir / "point.glb").string(), gltf = (dir / "point.gltf").string();
  deixis_ok("point --target valve_wheel --out " + quoted(glb));     // left arm, mirrored cluster
  deixis_ok("point --target control_panel --out " + quoted(gltf));  // right arm
  expect_valid({glb, gltf});
}

constexpr const char* kSmallBvh = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 90 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 20 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.033333
0 90 0 0 0 0 0 0 0
1 90 0 0 10 0 5 0 0
2 91 0 0 20 0 10 0 0
)";

TEST_F(GltfValidator, ConvertFromASmallBvhIsValid) {
  const auto dir = test::scratch_dir("validator_convert_small");
  test::write_text(dir / "small.bvh", kSmallBvh);
  const std::string in = (dir / "small.bvh").string();
  expect_valid({convert(dir, in, "small.glb"), convert(dir, in, "small_end_sites.gltf", "--end-sites")});
}

TEST_F(GltfValidator, ConvertFromRealBvhIsValid) {
  const std::string bandai = test::shared_data("bvh/bandai/dataset-2_raise-up-right-hand_normal_001.bvh");
  const std::string cmu = std::string(test::kAssimpModels) + "/BVH/01_01.bvh";
  if (!fs::exists(bandai) || !fs::exists(cmu)) GTEST_SKIP() << "absent: " << bandai << " or " << cmu;
  const auto dir = test::scratch_dir("validator_convert_real");
  expect_valid({convert(dir, bandai, "bandai.glb"), convert(dir, cmu, "cmu.glb")});
}

// glTF in: the trainer, a skinned mesh on a root node, no animation.
TEST_F(GltfValidator, ConvertFromTheTrainerIsValid) {
  const auto dir = test::scratch_dir("validator_convert_trainer");
  const std::string trainer = "content/characters/trainer.glb";
  expect_valid({convert(dir, trainer, "trainer.glb"), convert(dir, trainer, "trainer.gltf")});
}

// glTF in, with skinned meshes below animated nodes and 14 clips (RobotExpressive).
TEST_F(GltfValidator, ConvertFromRobotExpressiveIsValid) {
  const std::string robot = test::shared_data("characters/RobotExpressive.glb");
  if (!fs::exists(robot)) GTEST_SKIP() << "absent: " << robot;
  expect_valid({convert(test::scratch_dir("validator_convert_robot"), robot, "robot.glb")});
}

TEST_F(GltfValidator, DbExportIsValid) {
  const auto dir = test::scratch_dir("validator_db_export");
  deixis_ok("db export --cluster point --out " + quoted((dir / "sources").string()));
  deixis_ok("db export --cluster point --aligned --out " + quoted((dir / "aligned").string()));
  const auto files = gltf_files_in(dir);
  EXPECT_GE(files.size(), 2u);
  expect_valid(files);
}

// save_gltf on a model made here: a skinned mesh whose node is an animated, non-root joint and
// weights with zero-weight slots naming real joints; plus a rigid mesh below a joint.
Model skinned_model() {
  Model m;
  m.skeleton.joint_names = {"root", "upper", "lower"};
  m.skeleton.parents = {-1, 0, 1};
  m.skeleton.rest_local.resize(3);
  m.skeleton.rest_local[1].translation = {0.0f, 0.5f, 0.0f};
  m.skeleton.rest_local[2].translation = {0.0f, 0.4f, 0.0f};
  Primitive p;
  p.positions = {{0.1f, 0.0f, 0.0f}, {-0.1f, 0.3f, 0.0f}, {0.1f, 0.9f, 1.0f / 3.0f}};
  p.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  p.joints = {{0, 1, 2, 2}, {1, 2, 0, 0}, {2, 1, 1, 1}};
  p.weights = {{1, 0, 0, 0}, {0.7f, 0.3f, 0, 0}, {1, 0, 0, 0}};
  p.indices = {0, 1, 2};
  m.meshes.push_back({"body", {p}});
  Primitive rigid = p;
  rigid.joints.clear();
  rigid.weights.clear();
  m.meshes.push_back({"hat", {rigid}});
  Skin skin{"skin", {0, 1, 2}, {}};
  for (int j = 0; j < 3; ++j) skin.inverse_bind.push_back(glm::inverse(glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.3f * j, 0))));
  m.skins.push_back(skin);
  m.instances.push_back({0, 0, 1, glm::mat4(1.0f)});  // skinned, on the animated joint "upper"
  m.instances.push_back({1, -1, 2, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.1f, 0))});
  Motion motion;
  motion.name = "bend";
  motion.frame_rate = 30.0f;
  motion.resize(10, 3);
  for (size_t f = 0; f < 10; ++f) {
    motion.root_translations[f] = {0.01f * f, 0.0f, 0.0f};
    for (size_t j = 0; j < 3; ++j) motion.frame_rotations(f)[j] = glm::angleAxis(0.1f * f, glm::vec3(1, 0, 0));
  }
  m.animations.push_back(motion);
  return m;
}

TEST_F(GltfValidator, SaveGltfOfASkinnedModelIsValid) {
  const auto dir = test::scratch_dir("validator_save");
  const Model model = skinned_model();
  const std::string glb = (dir / "skinned.glb").string(), gltf = (dir / "skinned.gltf").string();
  ASSERT_TRUE(save_gltf(glb, model).ok());
  ASSERT_TRUE(save_gltf(gltf, model).ok());
  expect_valid({glb, gltf});
}

// The same rules checked on the written bytes, without the validator.
class GltfExportSpec : public ::testing::Test {
 protected:
  void SetUp() override {
    // A folder per test: ctest runs this fixture's tests at once, and scratch_dir() empties it.
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    path_ = (test::scratch_dir("export_spec_" + name) / "skinned.glb").string();
    ASSERT_TRUE(save_gltf(path_, skinned_model()).ok());
    std::string error;
    ASSERT_TRUE(test::read_glb(path_, glb_, error)) << error;
  }
  std::string path_;
  test::GlbFile glb_;
};

TEST_F(GltfExportSpec, FloatBoundsAreExactlyTheStoredFloats) {
  size_t checked = 0;
  const auto mismatches = test::float_bound_mismatches(glb_, checked);
  EXPECT_TRUE(mismatches.empty()) << mismatches.front();
  EXPECT_GE(checked, 2u * (3 + 1));  // at least POSITION and the animation's time input
  // 1/3 has no short decimal form: the bound is the float itself, not a rounding of it.
  const auto& position = glb_.doc["accessors"][glb_.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<size_t>()];
  EXPECT_EQ(position["max"][2].get<double>(), double(1.0f / 3.0f));
  EXPECT_EQ(position["min"][0].get<double>(), double(-0.1f));
}

TEST_F(GltfExportSpec, ZeroWeightSlotsNameJointZero) {
  size_t zero_slots = 0;
  EXPECT_EQ(test::zero_weight_slots_naming_a_joint(glb_, zero_slots), 0u);
  EXPECT_EQ(zero_slots, 3u + 2u + 3u);
}

TEST_F(GltfExportSpec, SkinnedMeshSitsOnAnUnanimatedRootNode) {
  EXPECT_EQ(test::channels_on_skinned_mesh_nodes(glb_), 0u);
  const auto& nodes = glb_.doc["nodes"];
  const auto& roots = glb_.doc["scenes"][0]["nodes"];
  size_t skinned = 0;
  for (size_t n = 0; n < nodes.size(); ++n)
    if (nodes[n].contains("skin")) {
      ++skinned;
      EXPECT_NE(std::find(roots.begin(), roots.end(), n), roots.end()) << "node " << n << " is not a root";
      EXPECT_FALSE(nodes[n].contains("matrix"));
    }
  EXPECT_EQ(skinned, 1u);
  // The joint the mesh was attached to still moves; the rigid mesh keeps its offset below its joint.
  size_t upper_channels = 0;
  for (const auto& channel : glb_.doc["animations"][0]["channels"]) upper_channels += channel["target"]["node"] == 1;
  EXPECT_EQ(upper_channels, 1u);
  auto back = load_gltf(path_);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->skins[0].joints, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(back->instances.size(), 2u);
  EXPECT_EQ(back->instances[0].skin + back->instances[1].skin, 0 + -1);  // one skinned, one rigid
  EXPECT_EQ(back->meshes[0].primitives[0].positions, skinned_model().meshes[0].primitives[0].positions);
  EXPECT_EQ(back->meshes[0].primitives[0].joints[1], glm::u16vec4(1, 2, 0, 0));
  EXPECT_EQ(back->meshes[0].primitives[0].joints[0], glm::u16vec4(0, 0, 0, 0));
}

}  // namespace
}  // namespace dx

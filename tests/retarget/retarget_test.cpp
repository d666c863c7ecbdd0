// Retargeting gesture clusters by humanoid roles (plugins/retarget, engine/ops/retarget):
// roles from VRM 0.x / 1.0 extensions and Mixamo names of characters the tests write, bone
// directions kept across proportions, A-pose rests, rotated joint frames and facing, the hips
// offset scaled by the legs, the cache, the missing-role error, and pointing on the target
// character within 0.1 mm (in process and through `deixis point` / `deixis run`).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "deixis/gesture/database.hpp"
#include "deixis/ops/blend.hpp"
#include "deixis/ops/retarget.hpp"
#if __has_include("deixis/render/image.hpp")
#include "deixis/render/image.hpp"
#endif
#include "support/bvh_clip.hpp"
#include "support/command.hpp"
#include "support/isolated_host.hpp"
#include "support/plugins.hpp"
#include "test_characters.hpp"

namespace fs = std::filesystem;

namespace dx {
namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(DEIXIS_TEST_BINARY_DIR) / "retarget_scratch";
  fs::create_directories(dir);
  return dir / name;
}

// The default scenario naming `character` (a file in scratch()) as its own, with `sequences`
// when given, saved as scratch()/`file`.
fs::path scenario_naming(const std::string& character, const std::string& file,
                         const nlohmann::json& sequences = nullptr) {
  std::ifstream in(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
  nlohmann::json scenario = nlohmann::json::parse(in);
  scenario["character"]["model"] = fs::path(character).filename().string();
  if (!sequences.is_null()) scenario["sequences"] = sequences;
  const fs::path path = scratch(file);
  std::ofstream(path) << scenario.dump(2);
  return path;
}

#define REQUIRE_RETARGET_PLUGINS()        \
  DEIXIS_REQUIRE_PLUGIN("retarget");      \
  DEIXIS_REQUIRE_PLUGIN("inverse_blending"); \
  DEIXIS_REQUIRE_PLUGIN("mirror")

// A host with the animation plugins the pointing pipeline uses.
const PluginHost& host() {
  static PluginHost* h = [] {
    auto* made = new PluginHost(test::isolated_host_options());
    for (const char* name : {"retarget", "inverse_blending", "ik", "mirror"})
      made->load(std::string(DEIXIS_PLUGIN_DIR) + "/" + name + ".so");
    return made;
  }();
  return *h;
}

const GestureCluster& trainer_cluster() {
  static const GestureCluster cluster = [] {
    auto db = GestureDatabase::open(std::string(DEIXIS_SOURCE_DIR) + "/content/gestures/default.db", DbOpenMode::kReadOnly);
    if (!db) throw std::runtime_error(db.error().message);
    auto c = db->load_cluster("point");
    if (!c) throw std::runtime_error(c.error().message);
    return std::move(*c);
  }();
  return cluster;
}

const Model& trainer() {
  static const Model model = test::load_trainer();
  return model;
}

// Long legs (x1.2), short arms, A-pose, every joint frame turned; VRM 1.0 roles on
// meaningless names, with the trainer's meshes following the new bones.
std::string other_body_vrm1(const std::string& file = "other_body_vrm1.gltf") {
  Skeleton s = trainer().skeleton;
  test::reproportion(s, 1.2f);
  test::a_pose(s);
  const Skeleton reshaped = s;
  test::rotate_joint_frames(s);
  const Model meshes = test::with_meshes(trainer(), reshaped, s);
  const auto roles = test::anonymise(s);
  return test::write_character(scratch(file), s, &meshes, [&](nlohmann::json& doc) { test::add_vrm1(doc, roles); });
}

ops::RetargetCharacter load(const std::string& path) {
  auto c = ops::load_retarget_character(path);
  if (!c) throw std::runtime_error(c.error().message);
  return std::move(*c);
}

GestureCluster retarget(const ops::RetargetCharacter& character, ops::RetargetReport* report = nullptr) {
  auto out = ops::retarget_cluster(host(), "test", trainer_cluster(), character, report);
  if (!out) throw std::runtime_error(out.error().message);
  return std::move(*out);
}

float angle_deg(const glm::vec3& a, const glm::vec3& b) {
  return degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

bool descends(const Skeleton& s, int joint, int ancestor) {
  for (int j = s.parents[size_t(joint)]; j >= 0; j = s.parents[size_t(j)])
    if (j == ancestor) return true;
  return false;
}

// The largest angle between a bone's direction on the source (turned by `facing`) and on the
// target, over every role bone both skeletons carry rigidly (the end joint below the role's).
struct DirectionCheck {
  float worst_deg = 0.0f;
  std::string worst_bone;
  int bones = 0;
};
DirectionCheck compare_directions(const GestureCluster& source, const GestureCluster& target, const glm::quat& facing) {
  const HumanoidMapping src = *map_humanoid(source.skeleton);
  const HumanoidMapping dst = *map_humanoid(target.skeleton);  // role-named by the retargeting
  DirectionCheck check;
  for (size_t e = 0; e < source.examples.size(); ++e) {
    const Motion& ms = source.examples[e].motion;
    const Motion& mt = target.examples[e].motion;
    for (size_t f : {size_t(0), source.stroke_frame / 2, source.stroke_frame, ms.frame_count() - 1}) {
      const auto ps = model_matrices(source.skeleton, ms.frame(f));
      const auto pt = model_matrices(target.skeleton, mt.frame(f));
      for (const auto& [role, sj] : src.roles) {
        auto tj = dst.joint(role);
        if (!tj) continue;
        // The bone to the next role along the chain, when that is the same role on both
        // sides (else a role between them on one side bends it) and hangs below the joint.
        auto first_mapped = [&](const HumanoidMapping& m) -> std::string {
          for (const std::string& end : humanoid_bone_end_roles(role))
            if (m.joint(end)) return end;
          return {};
        };
        const std::string end = first_mapped(src);
        if (end.empty() || end != first_mapped(dst)) continue;
        {
          auto se = src.joint(end);
          auto te = dst.joint(end);
          if (!descends(source.skeleton, *se, sj) || !descends(target.skeleton, *te, *tj)) continue;
          const glm::vec3 ds = facing * (position_of(ps[size_t(*se)]) - position_of(ps[size_t(sj)]));
          const glm::vec3 dt = position_of(pt[size_t(*te)]) - position_of(pt[size_t(*tj)]);
          const float a = angle_deg(ds, dt);
          if (e == 0 && f == 0) ++check.bones;
          if (a > check.worst_deg) check.worst_deg = a, check.worst_bone = role + "->" + end;
        }
      }
    }
  }
  return check;
}

// ---- Role mapping ------------------------------------------------------------------------

// Roles of `path` must be the trainer's (the same joints, by index) for every role the trainer has.
void expect_trainer_roles(const std::string& path, const std::string& expected_source) {
  const ops::RetargetCharacter c = load(path);
  auto mapping = map_humanoid(c.skeleton, c.humanoid);
  ASSERT_TRUE(mapping.ok()) << mapping.error().message;
  EXPECT_EQ(mapping->source, expected_source);
  const HumanoidMapping reference = *map_humanoid(trainer().skeleton);
  for (const auto& [role, joint] : reference.roles) {
    auto got = mapping->joint(role);
    ASSERT_TRUE(got.has_value()) << path << ": role " << role << " missing";
    EXPECT_EQ(c.skeleton.joint_names[size_t(*got)], c.skeleton.joint_names[size_t(joint)]) << role;
  }
  EXPECT_TRUE(mapping->missing_required.empty());
}

TEST(RetargetRoles, Vrm0ExtensionGivesTheRolesOfMeaninglessNames) {
  Skeleton s = trainer().skeleton;
  const auto roles = test::anonymise(s);
  const std::string path = test::write_character(scratch("vrm0_roles.gltf"), s, nullptr,
                                                 [&](nlohmann::json& doc) { test::add_vrm0(doc, roles); });
  ASSERT_FALSE(map_humanoid(s)->missing_required.empty()) << "the names alone must not give the roles";
  expect_trainer_roles(path, "vrm");
}

TEST(RetargetRoles, Vrm1ExtensionGivesTheRolesOfMeaninglessNames) {
  expect_trainer_roles(other_body_vrm1("vrm1_roles.gltf"), "vrm");
}

TEST(RetargetRoles, MixamoNamesGiveTheRoles) {
  Skeleton s = trainer().skeleton;
  test::mixamo_names(s);
  ASSERT_TRUE(s.find("mixamorig:RightArm").has_value());
  ASSERT_TRUE(s.find("mixamorig:RightHandIndex1").has_value());
  const std::string path = test::write_character(scratch("mixamo_roles.gltf"), s, nullptr, [](nlohmann::json&) {});
  expect_trainer_roles(path, "names");
  const ops::RetargetCharacter c = load(path);
  EXPECT_EQ(c.skeleton.joint_names[size_t(*map_humanoid(c.skeleton)->joint("rightUpperArm"))], "mixamorig:RightArm");
}

TEST(RetargetRoles, BoneEndRolesFollowTheChains) {
  EXPECT_EQ(humanoid_bone_end_roles("rightUpperArm"), std::vector<std::string>{"rightLowerArm"});
  EXPECT_EQ(humanoid_bone_end_roles("leftHand").front(), "leftMiddleProximal");
  EXPECT_EQ(humanoid_bone_end_roles("hips").front(), "spine");
  EXPECT_TRUE(humanoid_bone_end_roles("head").empty());
  EXPECT_TRUE(humanoid_bone_end_roles("rightIndexDistal").empty());
  for (std::string_view role : humanoid_role_names())
    for (const std::string& end : humanoid_bone_end_roles(role)) EXPECT_TRUE(is_humanoid_role(end)) << role << " -> " << end;
}

// ---- Retargeting -------------------------------------------------------------------------

TEST(Retarget, TheClustersOwnSkeletonIsNotRetargeted) {
  REQUIRE_RETARGET_PLUGINS();
  ops::RetargetReport report;
  const GestureCluster same = retarget(load(test::trainer_path()), &report);
  EXPECT_FALSE(report.retargeted);
  EXPECT_EQ(same.skeleton.joint_names, trainer_cluster().skeleton.joint_names);
  EXPECT_EQ(same.examples[3].motion.rotations, trainer_cluster().examples[3].motion.rotations);
}

TEST(Retarget, BoneDirectionsMatchOnOtherProportionsAnAPoseAndRotatedJointFrames) {
  REQUIRE_RETARGET_PLUGINS();
  ops::RetargetReport report;
  const GestureCluster on_other = retarget(load(other_body_vrm1()), &report);
  ASSERT_TRUE(report.retargeted);
  EXPECT_EQ(on_other.examples.size(), trainer_cluster().examples.size());
  EXPECT_NEAR(report.translation_scale, 1.2f, 1e-4f) << "legs 1.2 times as long";
  const DirectionCheck check = compare_directions(trainer_cluster(), on_other, glm::quat(1, 0, 0, 0));
  EXPECT_GE(check.bones, 30) << "spine, arms, legs and fingers compared";
  EXPECT_LT(check.worst_deg, 0.05f) << check.worst_bone;
  // Without the rest alignment the A-pose arms would hang 40 degrees low: the check can fail.
  const HumanoidMapping dst = *map_humanoid(on_other.skeleton);
  const auto rest = test::rest_model(on_other.skeleton);
  const glm::vec3 rest_arm = position_of(rest[size_t(*dst.joint("leftLowerArm"))]) - position_of(rest[size_t(*dst.joint("leftUpperArm"))]);
  EXPECT_GT(angle_deg(rest_arm, glm::vec3(1, 0, 0)), 35.0f) << "the target's rest really is an A-pose";
}

TEST(Retarget, TheHipsMoveByTheSourceOffsetScaledByTheLegs) {
  REQUIRE_RETARGET_PLUGINS();
  // The shipped examples keep the hips still: these sway and bob them (a few centimetres).
  GestureCluster source = trainer_cluster();
  for (GestureExample& e : source.examples)
    for (size_t f = 0; f < e.motion.frame_count(); ++f)
      e.motion.root_translations[f] += glm::vec3(0.04f * std::sin(0.2f * f), 0.02f * std::cos(0.3f * f), 0.03f * std::sin(0.1f * f));
  auto retargeted = ops::retarget_cluster(host(), "test", source, load(other_body_vrm1("hips_vrm1.gltf")));
  ASSERT_TRUE(retargeted.ok()) << retargeted.error().message;
  const GestureCluster& on_other = *retargeted;
  const int sh = *map_humanoid(source.skeleton)->joint("hips");
  const int th = *map_humanoid(on_other.skeleton)->joint("hips");
  const glm::vec3 s_rest = position_of(test::rest_model(source.skeleton)[size_t(sh)]);
  const glm::vec3 t_rest = position_of(test::rest_model(on_other.skeleton)[size_t(th)]);
  float largest_offset = 0.0f;
  for (size_t e = 0; e < source.examples.size(); e += 5)
    for (size_t f = 0; f < source.frame_count; f += 7) {
      const glm::vec3 s = position_of(model_matrices(source.skeleton, source.examples[e].motion.frame(f))[size_t(sh)]);
      const glm::vec3 t = position_of(model_matrices(on_other.skeleton, on_other.examples[e].motion.frame(f))[size_t(th)]);
      EXPECT_LT(glm::length((t - t_rest) - 1.2f * (s - s_rest)), 1e-5f) << "example " << e << " frame " << f;
      largest_offset = std::max(largest_offset, glm::length(s - s_rest));
    }
  EXPECT_GT(largest_offset, 0.005f) << "the examples move the hips (else the check says nothing)";
}

TEST(Retarget, AVrm0CharacterFacingMinusZKeepsTheDirectionsTurnedWithIt) {
  REQUIRE_RETARGET_PLUGINS();
  Skeleton s = trainer().skeleton;
  test::face_minus_z(s);
  test::rotate_joint_frames(s, 11);
  const auto roles = test::anonymise(s);
  const std::string path = test::write_character(scratch("vrm0_minus_z.gltf"), s, nullptr,
                                                 [&](nlohmann::json& doc) { test::add_vrm0(doc, roles); });
  const GestureCluster on_other = retarget(load(path));
  const DirectionCheck check = compare_directions(trainer_cluster(), on_other, glm::angleAxis(kPi, glm::vec3(0, 1, 0)));
  EXPECT_GE(check.bones, 30);
  EXPECT_LT(check.worst_deg, 0.05f) << check.worst_bone;
}

TEST(Retarget, AMixamoCharacterWithOtherProportions) {
  REQUIRE_RETARGET_PLUGINS();
  Skeleton s = trainer().skeleton;
  test::reproportion(s, 0.9f);
  test::mixamo_names(s);
  const std::string path = test::write_character(scratch("mixamo_body.gltf"), s, nullptr, [](nlohmann::json&) {});
  ops::RetargetReport report;
  const GestureCluster on_other = retarget(load(path), &report);
  EXPECT_NEAR(report.translation_scale, 0.9f, 1e-4f);
  const DirectionCheck check = compare_directions(trainer_cluster(), on_other, glm::quat(1, 0, 0, 0));
  EXPECT_LT(check.worst_deg, 0.05f) << check.worst_bone;
}

TEST(Retarget, RobotExpressiveFromSharedData) {
  REQUIRE_RETARGET_PLUGINS();
  const std::string path = std::string(DEIXIS_SHARED_DATA_DIR) + "/characters/RobotExpressive.glb";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent (shared/data not beside the project)";
  ops::RetargetReport report;
  const GestureCluster on_robot = retarget(load(path), &report);
  EXPECT_TRUE(report.retargeted);
  EXPECT_GE(report.roles, 30u);
  const DirectionCheck check = compare_directions(trainer_cluster(), on_robot, glm::quat(1, 0, 0, 0));
  EXPECT_GE(check.bones, 15) << "spine, arms and fingers (its feet hang off the root, not the legs)";
  EXPECT_LT(check.worst_deg, 0.05f) << check.worst_bone;
}

TEST(Retarget, AMissingRoleIsAnErrorNamingTheRoleAndTheFile) {
  REQUIRE_RETARGET_PLUGINS();
  Skeleton s = trainer().skeleton;
  auto roles = test::anonymise(s);
  roles.erase("rightHand");
  const std::string path = test::write_character(scratch("no_right_hand.gltf"), s, nullptr,
                                                 [&](nlohmann::json& doc) { test::add_vrm1(doc, roles); });
  auto out = ops::retarget_cluster(host(), "test", trainer_cluster(), load(path));
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message.find("'rightHand'"), std::string::npos) << out.error().message;
  EXPECT_NE(out.error().message.find(path), std::string::npos) << out.error().message;
}

TEST(Retarget, OncePerClusterAndCharacter) {
  REQUIRE_RETARGET_PLUGINS();
  const ops::RetargetCharacter character = load(other_body_vrm1("cache_vrm1.gltf"));
  ops::RetargetedClusters cache;
  auto first = cache.get(host(), "test", trainer_cluster(), character);
  ASSERT_TRUE(first.ok()) << first.error().message;
  auto again = cache.get(host(), "test", trainer_cluster(), character);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*first, *again) << "the same retargeted cluster";
  EXPECT_EQ(cache.retarget_count(), 1u);
  GestureCluster changed = trainer_cluster();  // as after a demonstration refined an example
  changed.examples[0].motion.rotations[5] = glm::normalize(changed.examples[0].motion.rotations[5] * glm::quat(0.99f, 0.1f, 0, 0));
  ASSERT_TRUE(cache.get(host(), "test", changed, character).ok());
  EXPECT_EQ(cache.retarget_count(), 2u) << "a changed cluster is retargeted again";
}

// ---- Pointing on the retargeted character --------------------------------------------------

TEST(RetargetPoint, TheFingerRayOnTheTargetCharacterMeetsTheTargetWithinATenthOfAMillimetre) {
  REQUIRE_RETARGET_PLUGINS();
  const GestureCluster on_other = retarget(load(other_body_vrm1("point_vrm1.gltf")));
  const glm::vec3 targets[] = {{-0.6f, 1.5f, 2.0f}, {-0.2f, 1.0f, 1.6f}, {0.5f, 1.3f, 2.2f}, {0.9f, 1.7f, 1.5f}};
  for (const glm::vec3& target : targets) {
    const Arm arm = target.x > 0.0f ? Arm::kLeft : Arm::kRight;  // the left one mirrored on the character
    auto source = ops::make_cluster_source(host(), "test", on_other, arm);
    ASSERT_TRUE(source.ok()) << source.error().message;
    ops::BlendRequest request;
    request.target = target;
    auto result = ops::BlendClient(host(), "test", **source).solve(request);
    ASSERT_TRUE(result.ok()) << result.error().message;
    ASSERT_TRUE(result->ok()) << ops::blend_status_name(result->status) << ": " << result->reason;
    // The ray measured here, on the character's skeleton with its own pointer rig.
    auto rig = make_pointer_rig(on_other.skeleton, arm, on_other.pointing);
    ASSERT_TRUE(rig.ok()) << rig.error().message;
    const PointingFrame frame = rig->evaluate(model_matrices(on_other.skeleton, result->motion.frame(on_other.stroke_frame)));
    const glm::vec3 to_target = target - frame.fingertip;
    EXPECT_GT(glm::dot(to_target, frame.direction), 0.0f);
    EXPECT_LT(glm::length(glm::cross(to_target, frame.direction)), 1e-4f) << "metres off the ray, target " << target.x;
  }
}

nlohmann::json parse_json(const std::string& text) { return nlohmann::json::parse(text, nullptr, false); }

TEST(RetargetPoint, PointCharacterRetargetsWritesTheCharacterAndRendersIt) {
  REQUIRE_RETARGET_PLUGINS();
  const std::string character = other_body_vrm1("cli_vrm1.gltf");
  const fs::path out = scratch("cli_point.glb"), png = scratch("cli_point.png"), trainer_png = scratch("cli_trainer.png");
  fs::remove(out);
  fs::remove(png);
  auto result = test::run_deixis("point --at -0.4,1.4,2 --json --character " + character + " --out " + out.string() +
                                 " --render " + png.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = parse_json(result.output);
  ASSERT_FALSE(json.is_discarded()) << result.output;
  EXPECT_EQ(json["status"], "ok");
  EXPECT_LT(json["final_error_mm"].get<double>(), 0.1);
  EXPECT_EQ(json["character"]["file"], character);
  EXPECT_TRUE(json["character"]["retargeted"].get<bool>());
  // --out: the character's own joints (its names, its meshes), not the trainer's.
  GltfImportOptions options;
  auto written = load_gltf(out.string(), options);
  ASSERT_TRUE(written.ok()) << written.error().message;
  EXPECT_TRUE(written->skeleton.find("bone_33").has_value());
  EXPECT_FALSE(written->skeleton.find("RightUpperArm").has_value());
  EXPECT_FALSE(written->meshes.empty());
#if __has_include("deixis/render/image.hpp")
  ASSERT_TRUE(fs::exists(png));
  ASSERT_EQ(test::run_deixis("point --at -0.4,1.4,2 --render " + trainer_png.string()).exit_code, 0);
  auto a = render::read_png(png.string());
  auto b = render::read_png(trainer_png.string());
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->pixels.size(), b->pixels.size());
  size_t differing = 0;
  for (size_t i = 0; i < a->pixels.size(); i += 4) differing += a->pixels[i] != b->pixels[i] || a->pixels[i + 1] != b->pixels[i + 1];
  EXPECT_GT(differing, a->pixels.size() / 4 / 100) << "the other character is drawn, not the trainer";
#endif
}

TEST(RetargetPoint, PointWithACharacterLackingARoleFailsNamingIt) {
  REQUIRE_RETARGET_PLUGINS();
  Skeleton s = trainer().skeleton;
  auto roles = test::anonymise(s);
  roles.erase("leftUpperLeg");
  const std::string path = test::write_character(scratch("cli_no_leg.gltf"), s, nullptr,
                                                 [&](nlohmann::json& doc) { test::add_vrm0(doc, roles); });
  auto result = test::run_deixis("point --at 0.3,1.4,2 --character " + path, true);
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("'leftUpperLeg'"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find(path), std::string::npos) << result.output;
}

// A scenario that names the character: point and run both retarget to it.
TEST(RetargetPoint, AScenarioNamingACharacterPointsWithIt) {
  REQUIRE_RETARGET_PLUGINS();
  const std::string character = other_body_vrm1("scenario_character.gltf");
  const fs::path scenario_path = scenario_naming(character, "scenario.json");
  auto point = test::run_deixis("point --scenario " + scenario_path.string() + " --target valve_wheel --json");
  ASSERT_EQ(point.exit_code, 0) << point.output;
  const nlohmann::json json = parse_json(point.output);
  EXPECT_EQ(json["character"]["file"], character);
  EXPECT_TRUE(json["character"]["retargeted"].get<bool>());
  EXPECT_LT(json["final_error_mm"].get<double>(), 0.1);

  const fs::path report = scratch("run_report.json");
  fs::remove(report);
  auto run = test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(DEIXIS_BIN_DIR) +
                               "/deixis run --size 160x120 --frames 2 --frames-dir - --scenario " + scenario_path.string() +
                               " --select valve_wheel --report " + report.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream report_in(report);
  const nlohmann::json run_json = nlohmann::json::parse(report_in, nullptr, false);
  ASSERT_FALSE(run_json.is_discarded());
  EXPECT_EQ(run_json["status"], "ok") << run_json.dump(2);
  EXPECT_TRUE(run_json["character"]["retargeted"].get<bool>()) << run_json.dump(2);
  EXPECT_LT(run_json["final_error_mm"].get<double>(), 0.1);
}

TEST(RetargetPoint, RunWithACharacterLackingARoleFailsNamingIt) {
  REQUIRE_RETARGET_PLUGINS();
  Skeleton s = trainer().skeleton;
  auto roles = test::anonymise(s);
  roles.erase("head");
  const std::string path = test::write_character(scratch("run_no_head.gltf"), s, nullptr,
                                                 [&](nlohmann::json& doc) { test::add_vrm1(doc, roles); });
  auto run = test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(DEIXIS_BIN_DIR) +
                               "/deixis run --size 160x120 --frames 1 --frames-dir - --character " + path);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("'head'"), std::string::npos) << run.output;
}

// A character whose roles only a mapping file gives: the trainer in an A-pose with anonymous
// joint names and no VRM data, as scratch()/`stem`.gltf, and its mapping file (role -> joint
// name) as scratch()/`stem`_roles.json.
struct MappedCharacter {
  std::string file, mapping;
};
MappedCharacter mapped_character(const std::string& stem) {
  Skeleton s = trainer().skeleton;
  test::a_pose(s);
  const Skeleton posed = s;
  const Model meshes = test::with_meshes(trainer(), posed, s);
  nlohmann::json roles;
  for (const auto& [role, joint] : test::anonymise(s)) roles[role] = s.joint_names[size_t(joint)];
  MappedCharacter out;
  out.file = test::write_character(scratch(stem + ".gltf"), s, &meshes, [](nlohmann::json&) {});
  out.mapping = scratch(stem + "_roles.json").string();
  std::ofstream(out.mapping) << roles.dump(2);
  return out;
}

// `run --character FILE --mapping FILE`: the roles come from the mapping file, the cluster is
// retargeted to the character and it points; without --mapping the missing role is named, and
// --mapping without --character is bad usage.
TEST(RetargetPoint, RunWithAMappingFileRetargetsToTheCharacter) {
  REQUIRE_RETARGET_PLUGINS();
  const MappedCharacter mapped = mapped_character("run_mapped");
  const fs::path report = scratch("run_mapped_report.json");
  fs::remove(report);
  const std::string run = "run --offscreen --size 96x72 --frames 2 --frames-dir - --select valve_wheel --character " +
                          mapped.file;
  auto pointed = test::run_deixis(run + " --mapping " + mapped.mapping + " --report " + report.string(), true);
  ASSERT_EQ(pointed.exit_code, 0) << pointed.output;
  std::ifstream report_in(report);
  const nlohmann::json json = nlohmann::json::parse(report_in, nullptr, false);
  ASSERT_FALSE(json.is_discarded()) << pointed.output;
  EXPECT_EQ(json["status"], "ok") << json.dump(2);
  EXPECT_TRUE(json["character"]["retargeted"].get<bool>()) << json.dump(2);
  auto unmapped = test::run_deixis(run, true);
  EXPECT_EQ(unmapped.exit_code, 1) << unmapped.output;
  EXPECT_NE(unmapped.output.find("no joint has the humanoid role"), std::string::npos) << unmapped.output;
  auto alone = test::run_deixis("run --offscreen --frames 1 --frames-dir - --mapping " + mapped.mapping, true);
  EXPECT_EQ(alone.exit_code, 2) << alone.output;
  EXPECT_NE(alone.output.find("it needs --character"), std::string::npos) << alone.output;
}

// `run --demonstrate` in `scenario`: the simulated vest plays `clip` (looped) onto the stage's
// character, A records, Plus stores loop 1's segment in a copy of the shipped database. The
// example it created, as stored.
GestureExample demonstrated(const fs::path& scenario, const fs::path& clip, const std::string& tag) {
  const fs::path db = scratch("demonstrated_" + tag + ".db");
  fs::remove(db);
  fs::copy_file(std::string(DEIXIS_SOURCE_DIR) + "/content/gestures/default.db", db);
  const double duration = test::bvh_duration_s(clip);
  const double lead_s = 4.0 + 3.0;  // the vest's T-pose, then settling on the clip's first pose
  const double plus_s = lead_s + 1.5 * duration, end_s = plus_s + 0.5;
  const std::string vest = "--device \"sim_device motion=" + clip.string() +
                           " clock=virtual loop=1 noise_deg=0.5 tpose_s=4 settle_s=3 buttons=0.8:a," +
                           std::to_string(plus_s) + ":plus\"";
  auto run = test::run_deixis("run --demonstrate --offscreen --clock virtual --input-hz 120 --frames " +
                              std::to_string(int(end_s * 10)) + " --frames-dir - --size 96x72 --calibrate-at 0.5 --db " +
                              db.string() + " " + vest + " --scenario " + scenario.string(), true);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  auto opened = GestureDatabase::open(db.string(), DbOpenMode::kReadOnly);
  if (!opened) throw std::runtime_error(opened.error().message);
  auto cluster = opened->load_cluster("point");
  if (!cluster) throw std::runtime_error(cluster.error().message);
  for (GestureExample& e : cluster->examples)
    if (e.name == "demo_001") return std::move(e);
  ADD_FAILURE() << tag << ": no example demo_001 was created\n" << run.output;
  return {};
}

// A demonstration on another character (other proportions, an A-pose rest, other joint frames
// and names) is retargeted back to the trainer's skeleton, the one the clusters are kept on,
// and points where the same demonstration made on the trainer points.
TEST(RetargetPoint, DemonstratingOnAnotherCharacterStoresTheTakeOnTheTrainersSkeleton) {
  REQUIRE_RETARGET_PLUGINS();
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  const fs::path clips = scratch("demonstrated_clips");
  fs::remove_all(clips);
  auto exported = test::run_deixis("db export --db " + std::string(DEIXIS_SOURCE_DIR) +
                                   "/content/gestures/default.db --cluster point --format bvh --out " + clips.string(), true);
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  const fs::path clip = clips / "point_right_middle_far.bvh";
  const GestureExample on_trainer =
      demonstrated(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json", clip, "trainer");
  const GestureExample on_other =
      demonstrated(scenario_naming(other_body_vrm1("demonstrated_other.gltf"), "demonstrated_other.json"), clip, "other");
  // Roles from a mapping file instead: anonymous names, no VRM data, an A-pose.
  const MappedCharacter mapped = mapped_character("demonstrated_mapped");
  fs::path mapped_scenario = scenario_naming(mapped.file, "demonstrated_mapped.json");
  {
    std::ifstream in(mapped_scenario);
    nlohmann::json scenario = nlohmann::json::parse(in);
    in.close();
    scenario["character"]["humanoid_mapping"] = fs::path(mapped.mapping).filename().string();
    std::ofstream(mapped_scenario) << scenario.dump(2);
  }
  const GestureExample on_mapped = demonstrated(mapped_scenario, clip, "mapped");
  ASSERT_FALSE(on_trainer.name.empty());
  for (const GestureExample* e : {&on_other, &on_mapped}) {
    ASSERT_FALSE(e->name.empty());
    EXPECT_EQ(e->skeleton.joint_names, trainer().skeleton.joint_names);
    EXPECT_EQ(e->skeleton.parents, trainer().skeleton.parents);
    const float apart = angle_deg(e->stroke.direction, on_trainer.stroke.direction);
    std::printf("stroke direction %.4f deg from the trainer's demonstration\n", apart);
    EXPECT_LT(apart, 5.0f) << (e == &on_other ? "VRM 1.0 character" : "mapping-file character");
  }
}

// `render sequence` draws and points with the scenario's character, or --character instead: the
// cluster is retargeted to the character drawn and the finger ray at the stroke reaches the
// target (the summary's ray, from the retargeted skeleton); a character lacking a role fails.
TEST(RetargetPoint, RenderSequenceRetargetsToTheScenariosCharacterOrCharacter) {
  REQUIRE_RETARGET_PLUGINS();
  const std::string named = other_body_vrm1("sequence_scenario.gltf"), flag = other_body_vrm1("sequence_flag.gltf");
  const fs::path scenario_path = scenario_naming(
      named, "sequence_scenario.json",
      nlohmann::json::parse(R"([{"name": "one", "steps": [{"type": "point", "object": "valve_wheel"}]}])"));
  for (const std::string& character : {named, flag}) {
    const fs::path out = scratch("sequence_" + fs::path(character).stem().string());
    fs::remove_all(out);
    const std::string option = character == flag ? " --character " + flag : "";
    auto result = test::run_deixis("render sequence --size 96x72 --fps 4 --sequence one --scenario " + scenario_path.string() +
                                   option + " --out " + out.string(), true);
    ASSERT_EQ(result.exit_code, 0) << result.output;
    std::ifstream summary_in(out / "summary.json");
    const nlohmann::json summary = nlohmann::json::parse(summary_in, nullptr, false);
    ASSERT_FALSE(summary.is_discarded()) << result.output;
    EXPECT_EQ(summary["character"]["file"], character) << summary.dump(2);
    EXPECT_TRUE(summary["character"]["retargeted"].get<bool>());
    const nlohmann::json& step = summary["steps"][0];
    EXPECT_EQ(step["status"], "ok") << step.dump();
    EXPECT_LT(step["pointing_error_mm"].get<double>(), 1.0) << "the retargeted finger ray misses: " << step.dump();
  }
  Skeleton s = trainer().skeleton;
  auto roles = test::anonymise(s);
  roles.erase("rightHand");
  const std::string broken = test::write_character(scratch("sequence_no_hand.gltf"), s, nullptr,
                                                   [&](nlohmann::json& doc) { test::add_vrm1(doc, roles); });
  auto refused = test::run_deixis("render sequence --size 96x72 --fps 4 --sequence one --scenario " + scenario_path.string() +
                                  " --character " + broken + " --out " + scratch("sequence_no_hand").string(), true);
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("'rightHand'"), std::string::npos) << refused.output;
}

}  // namespace
}  // namespace dx

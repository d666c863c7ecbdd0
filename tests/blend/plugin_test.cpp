// The blend.inverse operation through the C ABI and the plugin host.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>

#include "deixis/ops/blend.hpp"
#include "deixis/ops/cluster_source.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "ik_solver.hpp"
#include "synthetic.hpp"
#include "support/plugins.hpp"

namespace dx::blend {
namespace {

struct AbiCluster {
  test::SyntheticCluster data = test::make_cluster(8);
  std::vector<int32_t> parents;
  std::vector<dx_vec3> rest_t;
  std::vector<dx_quat> rest_r;
  std::vector<std::vector<dx_vec3>> roots;
  std::vector<std::vector<dx_quat>> rotations;
  std::vector<dx_motion_view> views;
  dx_blend_inverse_args args{};

  AbiCluster() {
    for (size_t j = 0; j < data.skeleton.size(); ++j) {
      parents.push_back(data.skeleton.parents[j]);
      const auto& t = data.skeleton.rest_local[j];
      rest_t.push_back({t.translation.x, t.translation.y, t.translation.z});
      rest_r.push_back({t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w});
    }
    for (const Motion& m : data.motions) {
      roots.emplace_back();
      rotations.emplace_back();
      for (const glm::vec3& r : m.root_translations) roots.back().push_back({r.x, r.y, r.z});
      for (const glm::quat& q : m.rotations) rotations.back().push_back({q.x, q.y, q.z, q.w});
    }
    for (size_t i = 0; i < data.motions.size(); ++i)
      views.push_back({uint32_t(data.motions[i].frame_count()), uint32_t(data.skeleton.size()), 30.0f, roots[i].data(),
                       rotations[i].data()});
    args.struct_size = sizeof(args);
    args.skeleton = {uint32_t(data.skeleton.size()), parents.data(), rest_t.data(), rest_r.data(), nullptr, nullptr};
    args.example_count = uint32_t(views.size());
    args.examples = views.data();
    args.stroke_frame = uint32_t(data.stroke_frame);
    args.clavicle = data.arm.clavicle;
    args.upper_arm = data.arm.upper_arm;
    args.forearm = data.arm.forearm;
    args.hand = data.arm.hand;
    args.pointer_base = data.arm.pointer_base;
    args.pointer_tip = data.arm.pointer_tip;
    args.head = data.arm.head;
    args.tip_offset = -1.0f;
  }
};

std::string plugin_path() { return std::string(DEIXIS_PLUGIN_DIR) + "/inverse_blending.so"; }

TEST(BlendInverseOperation, SynthesizesThroughTheAbi) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  PluginHost host(options);
  const PluginRecord& record = host.load(plugin_path());
  ASSERT_EQ(record.status, PluginStatus::Ok) << record.reason;
  ASSERT_NE(host.find_operation("blend.inverse"), nullptr);
  const PluginRecord& ik = host.load(std::string(DEIXIS_PLUGIN_DIR) + "/ik.so");  // the arm IK, ik.arm
  ASSERT_EQ(ik.status, PluginStatus::Ok) << ik.reason;

  AbiCluster c;
  auto prepared = prepare_cluster(c.data.skeleton, c.data.arm, c.data.pointers(), c.data.stroke_frame);
  ASSERT_TRUE(prepared.ok());
  const glm::vec3 target = prepared->shoulder_at_stroke + 2.0f * test::direction(-30, 10);
  c.args.target = {target.x, target.y, target.z};

  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  std::vector<dx_vec3> out_roots(frames);
  std::vector<dx_quat> out_rotations(frames * joints);
  std::vector<float> weights(c.views.size());
  dx_blend_inverse_results results{};
  results.struct_size = sizeof(results);
  results.motion = {uint32_t(frames), uint32_t(joints), out_roots.data(), out_rotations.data(), 0, 0.0f};
  results.weights = weights.data();
  const Status s = host.invoke("blend.inverse", &c.args, &results);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(results.status, DX_BLEND_OK) << results.reason;
  EXPECT_EQ(results.motion.frame_count, frames);
  EXPECT_LT(results.final_error_mm, 0.1f);

  // The motion that came back points at the target (FK here).
  Motion motion;
  motion.resize(frames, joints);
  for (size_t k = 0; k < out_rotations.size(); ++k)
    motion.rotations[k] = glm::quat(out_rotations[k].w, out_rotations[k].x, out_rotations[k].y, out_rotations[k].z);
  for (size_t f = 0; f < frames; ++f) motion.root_translations[f] = {out_roots[f].x, out_roots[f].y, out_roots[f].z};
  const auto model = model_matrices(c.data.skeleton, motion.frame(c.data.stroke_frame));
  EXPECT_LT(pointing_error(pointer_ray(c.data.skeleton, c.data.arm, model, -1.0f), target).distance, 1e-4f);
  float sum = 0.0f;
  for (float w : weights) sum += w;
  EXPECT_NEAR(sum, 1.0f, 1e-4f);

  // Too small a buffer is refused, not overrun.
  results.motion.frame_capacity = uint32_t(frames - 1);
  const Status small = host.invoke("blend.inverse", &c.args, &results);
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.message().find("frames"), std::string::npos) << small.message();

  // A bad arm is an invalid argument with a reason.
  results.motion.frame_capacity = uint32_t(frames);
  c.args.forearm = 0;
  const Status bad = host.invoke("blend.inverse", &c.args, &results);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("forearm"), std::string::npos) << bad.message();
}

// Output buffers of one blend.inverse call.
struct AbiResults {
  std::vector<dx_vec3> roots;
  std::vector<dx_quat> rotations;
  std::vector<dx_ray> rays;
  dx_blend_inverse_results results{};

  AbiResults(size_t frames, size_t joints) : roots(frames), rotations(frames * joints), rays(frames) {
    results.struct_size = sizeof(results);
    results.motion = {uint32_t(frames), uint32_t(joints), roots.data(), rotations.data(), 0, 0.0f};
  }
};

std::unique_ptr<PluginHost> host_with(const std::vector<std::string>& plugins) {
  PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  auto host = std::make_unique<PluginHost>(options);
  for (const std::string& name : plugins) {
    const PluginRecord& record = host->load(std::string(DEIXIS_PLUGIN_DIR) + "/" + name + ".so");
    EXPECT_EQ(record.status, PluginStatus::Ok) << record.reason;
  }
  return host;
}

glm::vec3 target_of(const AbiCluster& c) {
  auto prepared = prepare_cluster(c.data.skeleton, c.data.arm, c.data.pointers(), c.data.stroke_frame);
  return prepared->shoulder_at_stroke + 2.0f * test::direction(-30, 10);
}

TEST(BlendInverseOperation, IkArmComesFromTheIkPluginThroughFindOperation) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  AbiCluster c;
  const glm::vec3 target = target_of(c);
  c.args.target = {target.x, target.y, target.z};
  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  for (uint32_t solver : {DX_BLEND_IK_BUILTIN, DX_BLEND_IK_LIMITS, DX_BLEND_IK_NOLIMITS}) {
    c.args.ik_solver = solver;
    {
      auto alone = host_with({"inverse_blending"});
      AbiResults out(frames, joints);
      const Status s = alone->invoke("blend.inverse", &c.args, &out.results);
      ASSERT_FALSE(s.ok()) << "no ik plugin loaded";
      EXPECT_NE(s.message().find("blend.inverse needs the operation 'ik.arm'"), std::string::npos) << s.message();
    }
    auto both = host_with({"inverse_blending", "ik"});
    AbiResults out(frames, joints);
    const Status s = both->invoke("blend.inverse", &c.args, &out.results);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(out.results.status, DX_BLEND_OK) << out.results.reason;
    EXPECT_LT(out.results.final_error_mm, 1.0f);
  }
  c.args.ik_solver = 7;
  auto both = host_with({"inverse_blending", "ik"});
  AbiResults out(frames, joints);
  const Status bad = both->invoke("blend.inverse", &c.args, &out.results);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("ik_solver 7"), std::string::npos) << bad.message();
}

TEST(BlendInverseOperation, Version2FieldsMatchTheLibraryAndVersion1CallersStillWork) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  AbiCluster c;
  auto prepared = prepare_cluster(c.data.skeleton, c.data.arm, c.data.pointers(), c.data.stroke_frame);
  const glm::vec3 target = target_of(c);
  c.args.target = {target.x, target.y, target.z};
  auto direct = solve(*prepared, target, test::with_ik());
  ASSERT_TRUE(direct.ok());
  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  auto host = host_with({"inverse_blending", "ik"});

  AbiResults v2(frames, joints);
  std::vector<dx_blend_iteration> history(8);
  v2.results.history = history.data();
  v2.results.history_capacity = uint32_t(history.size());
  v2.results.frame_rays = v2.rays.data();
  ASSERT_TRUE(host->invoke("blend.inverse", &c.args, &v2.results).ok());
  EXPECT_EQ(v2.results.history_count, uint32_t(direct->history.size()));
  for (size_t i = 0; i < direct->history.size(); ++i)
    EXPECT_NEAR(history[i].pointing_error_mm, direct->history[i].pointing_error_mm, 1e-3f);
  EXPECT_NEAR(v2.results.cone_axis.x, direct->cone_axis.x, 1e-6f);
  EXPECT_NEAR(v2.results.cone_apex.y, direct->cone_apex.y, 1e-6f);
  EXPECT_NEAR(v2.results.final_ray.direction.z, direct->final_ray.direction.z, 1e-6f);
  const dx_ray& stroke = v2.rays[c.data.stroke_frame];
  EXPECT_NEAR(stroke.origin.x, direct->final_ray.origin.x, 1e-5f) << "the ray of the stroke frame is the final ray";
  EXPECT_GT(v2.results.solve_cpu_ms, 0.0f);

  // A version-1 caller: smaller structs; the appended fields are not touched.
  AbiResults v1(frames, joints);
  v1.results.struct_size = DX_BLEND_INVERSE_RESULTS_V1_SIZE;
  v1.results.solve_cpu_ms = -7.0f;
  dx_blend_inverse_args args = c.args;
  args.struct_size = DX_BLEND_INVERSE_ARGS_V1_SIZE;
  args.ik_solver = 99;  // beyond the caller's struct: must not be read
  ASSERT_TRUE(host->invoke("blend.inverse", &args, &v1.results).ok());
  EXPECT_EQ(v1.results.final_error_mm, v2.results.final_error_mm);
  EXPECT_EQ(v1.results.solve_cpu_ms, -7.0f);
  args.struct_size = DX_BLEND_INVERSE_ARGS_V1_SIZE - 4;
  EXPECT_FALSE(host->invoke("blend.inverse", &args, &v1.results).ok());
}

// Version 4: turning and gaze through the ABI; version-3 callers get neither.
TEST(BlendInverseOperation, Version4TurnsAndLooksAndOlderCallersGetNeither) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  AbiCluster c;
  auto prepared = prepare_cluster(c.data.skeleton, c.data.arm, c.data.pointers(), c.data.stroke_frame);
  const glm::vec3 behind = prepared->shoulder_at_stroke + 2.0f * test::direction(170, 0);
  c.args.target = {behind.x, behind.y, behind.z};
  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  auto host = host_with({"inverse_blending", "ik"});
  ASSERT_GE(host->find_operation("blend.inverse")->version, 4u);

  AbiResults v4(frames, joints);
  ASSERT_TRUE(host->invoke("blend.inverse", &c.args, &v4.results).ok());
  EXPECT_EQ(v4.results.status, DX_BLEND_OK) << v4.results.reason;
  EXPECT_GT(std::fabs(v4.results.turn_deg), 90.0f);
  EXPECT_LT(v4.results.final_error_mm, 0.1f);
  EXPECT_EQ(v4.results.gaze_applied, 1u);

  dx_blend_inverse_args args = c.args;
  args.turn = DX_BLEND_TURN_OFF;
  AbiResults off(frames, joints);
  ASSERT_TRUE(host->invoke("blend.inverse", &args, &off.results).ok());
  EXPECT_EQ(off.results.status, DX_BLEND_INSUFFICIENT_EXAMPLES);
  EXPECT_EQ(off.results.turn_deg, 0.0f);

  // A version-3 caller: no turn (insufficient_examples as before), and its results struct ends before turn_deg.
  args = c.args;
  args.struct_size = DX_BLEND_INVERSE_ARGS_V3_SIZE;
  args.turn = 77;  // beyond the caller's struct: never read
  AbiResults v3(frames, joints);
  v3.results.struct_size = DX_BLEND_INVERSE_RESULTS_V2_SIZE;
  v3.results.turn_deg = -5.0f;
  ASSERT_TRUE(host->invoke("blend.inverse", &args, &v3.results).ok());
  EXPECT_EQ(v3.results.status, DX_BLEND_INSUFFICIENT_EXAMPLES);
  EXPECT_EQ(v3.results.turn_deg, -5.0f);

  args = c.args;
  args.gaze = 9;
  AbiResults bad(frames, joints);
  const Status s = host->invoke("blend.inverse", &args, &bad.results);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("gaze 9"), std::string::npos) << s.message();
}

// Version 5: the character's arm limits (args.ik_limits) reach ik.arm; NULL is the humanoid table.
dx_ik_limits abi_limits(const ArmLimits& l) {
  return {sizeof(dx_ik_limits), l.enabled ? 1u : 0u, l.shoulder_swing_max_deg, l.shoulder_swing_forward_deg,
          l.shoulder_swing_up_deg, l.shoulder_twist_min_deg, l.shoulder_twist_max_deg, l.elbow_flexion_min_deg,
          l.elbow_flexion_max_deg, l.wrist_swing_max_deg, l.wrist_twist_min_deg, l.wrist_twist_max_deg};
}

// Every range 1 deg wide (ik.arm widens them to hold the blend itself, not the correction).
dx_ik_limits stiff_limits() {
  ArmLimits stiff;
  stiff.shoulder_swing_max_deg = stiff.wrist_swing_max_deg = 1.0f;
  stiff.shoulder_swing_forward_deg = stiff.shoulder_swing_up_deg = 0.0f;
  stiff.shoulder_twist_min_deg = stiff.wrist_twist_min_deg = -0.5f;
  stiff.shoulder_twist_max_deg = stiff.wrist_twist_max_deg = 0.5f;
  stiff.elbow_flexion_min_deg = 0.0f;
  stiff.elbow_flexion_max_deg = 1.0f;
  return abi_limits(stiff);
}

bool same_motion(const AbiResults& a, const AbiResults& b) {
  return std::memcmp(a.rotations.data(), b.rotations.data(), a.rotations.size() * sizeof(dx_quat)) == 0;
}

TEST(BlendInverseOperation, Version5PassesTheCharactersLimitsToIkArm) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  AbiCluster c;
  const glm::vec3 target = target_of(c);
  c.args.target = {target.x, target.y, target.z};
  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  auto host = host_with({"inverse_blending", "ik"});
  ASSERT_GE(host->find_operation("blend.inverse")->version, 5u);
  auto solve_with = [&](const dx_blend_inverse_args& args, AbiResults& out) {
    const Status s = host->invoke("blend.inverse", &args, &out.results);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(out.results.status, DX_BLEND_OK) << out.results.reason;
  };
  AbiResults table(frames, joints), unlimited(frames, joints);
  solve_with(c.args, table);  // ik_limits NULL: the humanoid table
  dx_blend_inverse_args args = c.args;
  args.ik_solver = DX_BLEND_IK_NOLIMITS;
  solve_with(args, unlimited);

  // The humanoid table given explicitly is the default, bit for bit; limits switched off are NOLIMITS.
  const dx_ik_limits humanoid = abi_limits(ArmLimits::humanoid()), off = abi_limits(ArmLimits::unlimited());
  AbiResults explicit_table(frames, joints), switched_off(frames, joints);
  args = c.args;
  args.ik_limits = &humanoid;
  solve_with(args, explicit_table);
  EXPECT_TRUE(same_motion(explicit_table, table));
  args.ik_limits = &off;
  solve_with(args, switched_off);
  EXPECT_TRUE(same_motion(switched_off, unlimited));

  // A stiff character: the arm cannot follow the correction the table allows, so the motion
  // differs from the table's.
  const dx_ik_limits stiff = stiff_limits();
  args.ik_limits = &stiff;
  AbiResults limited(frames, joints);
  ASSERT_TRUE(host->invoke("blend.inverse", &args, &limited.results).ok());
  EXPECT_FALSE(same_motion(limited, table)) << "the character's limits did not reach ik.arm";
  args.ik_solver = DX_BLEND_IK_NOLIMITS;  // NOLIMITS never reads them
  AbiResults ignored(frames, joints);
  solve_with(args, ignored);
  EXPECT_TRUE(same_motion(ignored, unlimited));

  // A version-4 caller's struct ends before ik_limits: never read (here it points at garbage).
  args = c.args;
  args.struct_size = DX_BLEND_INVERSE_ARGS_V4_SIZE;
  args.ik_limits = reinterpret_cast<const dx_ik_limits*>(&frames);
  AbiResults v4(frames, joints);
  solve_with(args, v4);
  EXPECT_TRUE(same_motion(v4, table));

  // Bad limits are refused with a reason naming the field.
  dx_ik_limits small = humanoid;
  small.struct_size = 8;
  args = c.args;
  args.ik_limits = &small;
  AbiResults bad(frames, joints);
  Status s = host->invoke("blend.inverse", &args, &bad.results);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("args.ik_limits: struct_size 8"), std::string::npos) << s.message();
  dx_ik_limits reversed = humanoid;
  reversed.elbow_flexion_min_deg = 120.0f;
  reversed.elbow_flexion_max_deg = 30.0f;
  args.ik_limits = &reversed;
  s = host->invoke("blend.inverse", &args, &bad.results);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("elbow_flexion"), std::string::npos) << s.message();
}

// blend.prepare / blend.release and blend.inverse's `cluster` handle (version 3).

// blend.prepare's args from the cluster fields of blend.inverse's.
dx_blend_prepare_args prepare_args(const dx_blend_inverse_args& a) {
  dx_blend_prepare_args p{};
  p.struct_size = sizeof(p);
  p.skeleton = a.skeleton;
  p.example_count = a.example_count;
  p.examples = a.examples;
  p.stroke_frame = a.stroke_frame;
  p.clavicle = a.clavicle;
  p.upper_arm = a.upper_arm;
  p.forearm = a.forearm;
  p.hand = a.hand;
  p.pointer_base = a.pointer_base;
  p.pointer_tip = a.pointer_tip;
  p.head = a.head;
  p.tip_offset = a.tip_offset;
  p.hand_axis = a.hand_axis;
  return p;
}

dx_blend_cluster prepare_on(const PluginHost& host, const dx_blend_inverse_args& a, dx_blend_prepare_results* out = nullptr) {
  const dx_blend_prepare_args args = prepare_args(a);
  dx_blend_prepare_results results{};
  results.struct_size = sizeof(results);
  const Status s = host.invoke("blend.prepare", &args, &results);
  EXPECT_TRUE(s.ok()) << s.message();
  if (out) *out = results;
  return results.cluster;
}

Status release_on(const PluginHost& host, dx_blend_cluster cluster) {
  dx_blend_release_args args{sizeof(args), cluster};
  dx_blend_release_results results{sizeof(results)};
  return host.invoke("blend.release", &args, &results);
}

// Everything blend.inverse wrote, byte for byte.
void expect_identical(const AbiResults& a, const AbiResults& b, const std::vector<float>& wa, const std::vector<float>& wb) {
  EXPECT_EQ(a.results.status, b.results.status);
  EXPECT_EQ(a.results.motion.frame_count, b.results.motion.frame_count);
  EXPECT_EQ(std::memcmp(a.roots.data(), b.roots.data(), a.roots.size() * sizeof(dx_vec3)), 0);
  EXPECT_EQ(std::memcmp(a.rotations.data(), b.rotations.data(), a.rotations.size() * sizeof(dx_quat)), 0);
  EXPECT_EQ(std::memcmp(a.rays.data(), b.rays.data(), a.rays.size() * sizeof(dx_ray)), 0);
  EXPECT_EQ(wa, wb);
  EXPECT_EQ(a.results.iterations, b.results.iterations);
  EXPECT_EQ(a.results.final_error_mm, b.results.final_error_mm);
  EXPECT_EQ(a.results.final_error_deg, b.results.final_error_deg);
  EXPECT_EQ(a.results.blend_error_mm, b.results.blend_error_mm);
  EXPECT_EQ(a.results.max_correction_deg, b.results.max_correction_deg);
  EXPECT_EQ(std::memcmp(&a.results.cone_apex, &b.results.cone_apex, sizeof(dx_vec3)), 0);
  EXPECT_EQ(std::memcmp(&a.results.final_ray, &b.results.final_ray, sizeof(dx_ray)), 0);
  EXPECT_STREQ(a.results.reason, b.results.reason);
}

TEST(BlendPrepare, HandleGivesTheSameResultsAsTheViews) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  auto host = host_with({"inverse_blending", "ik"});
  ASSERT_GE(host->find_operation("blend.inverse")->version, 3u);
  AbiCluster c;
  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  dx_blend_prepare_results info{};
  const dx_blend_cluster cluster = prepare_on(*host, c.args, &info);
  ASSERT_NE(cluster, nullptr);
  EXPECT_EQ(info.frame_count, frames);
  EXPECT_EQ(info.joint_count, joints);
  EXPECT_EQ(info.example_count, c.views.size());

  const glm::vec3 base = target_of(c);
  for (uint32_t solver : {DX_BLEND_IK_BUILTIN, DX_BLEND_IK_LIMITS, DX_BLEND_IK_NOLIMITS}) {
    for (const glm::vec3& offset : {glm::vec3(0.0f), glm::vec3(0.5f, -0.3f, 0.2f), glm::vec3(-4.0f, 3.0f, -6.0f)}) {
      SCOPED_TRACE(testing::Message() << "ik_solver " << solver << " offset " << offset.x);
      const glm::vec3 target = base + offset;
      dx_blend_inverse_args args = c.args;
      args.target = {target.x, target.y, target.z};
      args.ik_solver = solver;
      AbiResults copy(frames, joints), handle(frames, joints);
      std::vector<float> wc(c.views.size()), wh(c.views.size());
      copy.results.weights = wc.data();
      handle.results.weights = wh.data();
      copy.results.frame_rays = copy.rays.data();
      handle.results.frame_rays = handle.rays.data();
      ASSERT_TRUE(host->invoke("blend.inverse", &args, &copy.results).ok());
      args.cluster = cluster;
      const Status s = host->invoke("blend.inverse", &args, &handle.results);
      ASSERT_TRUE(s.ok()) << s.message();
      expect_identical(copy, handle, wc, wh);
    }
  }

  // With a handle the views are not read: the plugin holds its own copy.
  dx_blend_inverse_args args = c.args;
  args.target = {base.x, base.y, base.z};
  AbiResults before(frames, joints), after(frames, joints);
  std::vector<float> wb(c.views.size()), wa(c.views.size());
  before.results.weights = wb.data();
  after.results.weights = wa.data();
  args.cluster = cluster;
  ASSERT_TRUE(host->invoke("blend.inverse", &args, &before.results).ok());
  for (auto& r : c.rotations) std::fill(r.begin(), r.end(), dx_quat{0, 0, 0, 0});
  args.skeleton = {};
  args.examples = nullptr;
  args.forearm = 0;
  const Status s = host->invoke("blend.inverse", &args, &after.results);
  ASSERT_TRUE(s.ok()) << s.message();
  expect_identical(before, after, wb, wa);
  EXPECT_TRUE(release_on(*host, cluster).ok());
}

TEST(BlendPrepare, ReleaseIsSafeForNullStaleAndForeignHandles) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  auto host = host_with({"inverse_blending", "ik"});
  AbiCluster c;
  EXPECT_TRUE(release_on(*host, nullptr).ok()) << "NULL is a no-op";

  int not_a_cluster = 0;
  const Status foreign = release_on(*host, reinterpret_cast<dx_blend_cluster>(&not_a_cluster));
  ASSERT_FALSE(foreign.ok());
  EXPECT_NE(foreign.message().find("not a cluster of blend.prepare"), std::string::npos) << foreign.message();
  EXPECT_EQ(not_a_cluster, 0);

  const dx_blend_cluster cluster = prepare_on(*host, c.args);
  ASSERT_NE(cluster, nullptr);
  ASSERT_TRUE(release_on(*host, cluster).ok());
  const Status twice = release_on(*host, cluster);
  ASSERT_FALSE(twice.ok()) << "a second release is refused, not a double free";
  EXPECT_NE(twice.message().find("released already"), std::string::npos) << twice.message();

  // blend.inverse with a released or foreign handle: an invalid argument with the reason, once prefixed.
  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  for (dx_blend_cluster bad : {cluster, reinterpret_cast<dx_blend_cluster>(&not_a_cluster)}) {
    dx_blend_inverse_args args = c.args;
    args.cluster = bad;
    AbiResults out(frames, joints);
    const Status s = host->invoke("blend.inverse", &args, &out.results);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.message(), "operation 'blend.inverse': args.cluster is not a cluster of blend.prepare of this plugin "
                           "(released already?)");
  }

  // Handles still held at unload are freed by the plugin's shutdown (ASan: no leak).
  EXPECT_NE(prepare_on(*host, c.args), nullptr);
  host.reset();
}

TEST(BlendPrepare, BadClusterIsRefusedWithAReasonAndNoHandle) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  auto host = host_with({"inverse_blending", "ik"});
  AbiCluster c;
  dx_blend_prepare_args args = prepare_args(c.args);
  args.forearm = 0;
  dx_blend_prepare_results results{};
  results.struct_size = sizeof(results);
  results.cluster = reinterpret_cast<dx_blend_cluster>(&results);
  const Status s = host->invoke("blend.prepare", &args, &results);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("forearm"), std::string::npos) << s.message();
  EXPECT_EQ(results.cluster, nullptr);
  args = prepare_args(c.args);
  args.struct_size = 8;
  EXPECT_FALSE(host->invoke("blend.prepare", &args, &results).ok());
}

// A version-2 caller's struct ends before `cluster`: whatever lies beyond is not read.
TEST(BlendPrepare, Version2CallersNeverReadTheHandle) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  auto host = host_with({"inverse_blending", "ik"});
  AbiCluster c;
  const glm::vec3 target = target_of(c);
  dx_blend_inverse_args args = c.args;
  args.target = {target.x, target.y, target.z};
  args.struct_size = DX_BLEND_INVERSE_ARGS_V2_SIZE;
  int junk = 0;
  args.cluster = reinterpret_cast<dx_blend_cluster>(&junk);
  AbiResults out(c.data.motions[0].frame_count(), c.data.skeleton.size());
  const Status s = host->invoke("blend.inverse", &args, &out.results);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(out.results.status, DX_BLEND_OK);
}

// The error text names the operation once (the host's prefix; the plugin adds none).
TEST(BlendInverseOperation, ErrorsNameTheOperationOnce) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  auto host = host_with({"inverse_blending", "ik"});
  AbiCluster c;
  c.args.forearm = 0;
  AbiResults out(c.data.motions[0].frame_count(), c.data.skeleton.size());
  const Status s = host->invoke("blend.inverse", &c.args, &out.results);
  ASSERT_FALSE(s.ok());
  const std::string prefix = "operation 'blend.inverse': ";
  EXPECT_EQ(s.message().rfind(prefix, 0), 0u) << s.message();
  EXPECT_EQ(s.message().find("blend.inverse", prefix.size()), std::string::npos) << s.message();
}

// The host-side client: prepares once when the plugin can, releases when destroyed.
std::unique_ptr<ops::ClusterSource> source_of(const test::SyntheticCluster& data) {
  auto s = std::make_unique<ops::ClusterSource>();
  s->cluster.skeleton = data.skeleton;
  s->cluster.stroke_frame = data.stroke_frame;
  s->cluster.frame_count = data.motions[0].frame_count();
  s->motions = data.motions;
  const ArmJoints& a = data.arm;
  s->joints = {a.clavicle, a.upper_arm, a.forearm, a.hand, a.pointer_base, a.pointer_tip, a.head, a.hand_axis};
  return s;
}

TEST(BlendClient, PreparesOnceAndSolvesLikeTheCopyPath) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  auto host = host_with({"inverse_blending", "ik"});
  const auto data = test::make_cluster(8);
  const auto source = source_of(data);
  AbiCluster c;  // the same synthetic cluster, as raw views (copy path)
  const glm::vec3 target = target_of(c);
  for (ops::IkChoice ik : {ops::IkChoice::Builtin, ops::IkChoice::Limits}) {
    const ops::BlendClient client(*host, "test", *source);
    ASSERT_TRUE(client.prepared()) << client.unprepared_reason();
    EXPECT_EQ(client.unprepared_reason(), "");
    auto r = client.solve({.target = target, .ik = ik, .frame_rays = true});
    ASSERT_TRUE(r.ok()) << r.error().message;

    dx_blend_inverse_args args = c.args;
    args.target = {target.x, target.y, target.z};
    args.cone_half_angle_deg = 45.0f;
    args.max_iterations = 8;
    args.ik_solver = uint32_t(ik);
    AbiResults copy(data.motions[0].frame_count(), data.skeleton.size());
    ASSERT_TRUE(host->invoke("blend.inverse", &args, &copy.results).ok());
    EXPECT_EQ(r->final_error_mm, copy.results.final_error_mm);
    EXPECT_EQ(r->iterations, int(copy.results.iterations));
    ASSERT_EQ(r->motion.rotations.size(), copy.rotations.size());
    for (size_t k = 0; k < copy.rotations.size(); ++k) {
      const glm::quat& q = r->motion.rotations[k];
      ASSERT_TRUE(q.x == copy.rotations[k].x && q.y == copy.rotations[k].y && q.z == copy.rotations[k].z &&
                  q.w == copy.rotations[k].w)
          << "rotation " << k;
    }
  }
}

// BlendRequest::ik_limits reaches ik.arm through the client (blend.inverse version 5).
TEST(BlendClient, PassesTheCharactersLimits) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  auto host = host_with({"inverse_blending", "ik"});
  const auto data = test::make_cluster(8);
  const auto source = source_of(data);
  AbiCluster c;
  const ops::BlendClient client(*host, "test", *source);
  ops::BlendRequest request{.target = target_of(c)};
  auto table = client.solve(request);
  request.ik_limits = abi_limits(ArmLimits::humanoid());
  auto explicit_table = client.solve(request);
  request.ik_limits = stiff_limits();
  auto stiff = client.solve(request);
  ASSERT_TRUE(table.ok() && explicit_table.ok() && stiff.ok());
  EXPECT_TRUE(table->motion.rotations == explicit_table->motion.rotations);
  EXPECT_FALSE(table->motion.rotations == stiff->motion.rotations);
  request.ik_limits->struct_size = 4;
  auto bad = client.solve(request);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("args.ik_limits: struct_size 4"), std::string::npos) << bad.error().message;
}

// A plugin whose blend.inverse predates version 3 (no blend.prepare): the client passes the
// views on every call and says why it did not prepare.
TEST(BlendClient, WithoutBlendPrepareTakesTheCopyPath) {
  const std::string old = std::string(DEIXIS_BLEND_FIXTURE_DIR) + "/fixture_old_blend_inverse.so";
  if (!std::filesystem::exists(old)) GTEST_SKIP() << "fixture not built: " << old;
  PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  PluginHost host(options);
  const PluginRecord& record = host.load(old);
  ASSERT_EQ(record.status, PluginStatus::Ok) << record.reason;
  ASSERT_EQ(host.find_operation("blend.prepare"), nullptr);
  const auto data = test::make_cluster(4);
  const auto source = source_of(data);
  const ops::BlendClient client(host, "point", *source);
  EXPECT_FALSE(client.prepared());
  EXPECT_NE(client.unprepared_reason().find("version 2 without blend.prepare"), std::string::npos)
      << client.unprepared_reason();
  auto r = client.solve({});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->final_error_mm, 42.0f) << "answered by the old plugin from the views";
  EXPECT_EQ(r->iterations, int(sizeof(dx_blend_inverse_args))) << "the client still sends its whole struct";
}

TEST(BlendClient, WithoutThePluginSaysWhichOperationIsMissing) {
  PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  PluginHost empty(options);
  const auto data = test::make_cluster(4);
  const auto source = source_of(data);
  const ops::BlendClient client(empty, "point", *source);
  EXPECT_FALSE(client.prepared());
  auto r = client.solve({});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("point needs the operation 'blend.inverse'"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace dx::blend

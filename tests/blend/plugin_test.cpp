// The blend.inverse operation through the C ABI and the plugin host.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "deixis/plugin/plugin_host.hpp"
#include "synthetic.hpp"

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
  if (!std::filesystem::exists(plugin_path())) GTEST_SKIP() << "plugin not built: " << plugin_path();
  PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  PluginHost host(options);
  const PluginRecord& record = host.load(plugin_path());
  ASSERT_EQ(record.status, PluginStatus::Ok) << record.reason;
  ASSERT_NE(host.find_operation("blend.inverse"), nullptr);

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
  if (!std::filesystem::exists(plugin_path())) GTEST_SKIP() << "plugin not built: " << plugin_path();
  AbiCluster c;
  const glm::vec3 target = target_of(c);
  c.args.target = {target.x, target.y, target.z};
  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  for (uint32_t solver : {DX_BLEND_IK_LIMITS, DX_BLEND_IK_NOLIMITS}) {
    c.args.ik_solver = solver;
    {
      auto alone = host_with({"inverse_blending"});
      AbiResults out(frames, joints);
      const Status s = alone->invoke("blend.inverse", &c.args, &out.results);
      ASSERT_FALSE(s.ok()) << "no ik plugin loaded";
      EXPECT_NE(s.message().find("needs the operation 'ik.arm'"), std::string::npos) << s.message();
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
  if (!std::filesystem::exists(plugin_path())) GTEST_SKIP() << "plugin not built: " << plugin_path();
  AbiCluster c;
  auto prepared = prepare_cluster(c.data.skeleton, c.data.arm, c.data.pointers(), c.data.stroke_frame);
  const glm::vec3 target = target_of(c);
  c.args.target = {target.x, target.y, target.z};
  auto direct = solve(*prepared, target);
  ASSERT_TRUE(direct.ok());
  const size_t frames = c.data.motions[0].frame_count(), joints = c.data.skeleton.size();
  auto host = host_with({"inverse_blending"});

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

}  // namespace
}  // namespace dx::blend

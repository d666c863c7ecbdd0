// The `mirror` plugin through the C ABI: registration of "motion.mirror" with a minimal host,
// a mirrored motion equal to the library's, and a too-small output buffer refused.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <deixis/plugin.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "arm_fixtures.hpp"
#include "deixis/core/quat.hpp"
#include "motion_mirror.hpp"

namespace dx {
namespace {

std::vector<dx_operation_desc> g_registered;

dx_result register_operation(dx_host, const dx_operation_desc* desc) {
  g_registered.push_back(*desc);
  return DX_OK;
}
dx_void_fn get_proc(const char* name) {
  return std::strcmp(name, "dx_register_operation") == 0 ? reinterpret_cast<dx_void_fn>(&register_operation) : nullptr;
}

class MirrorPlugin : public ::testing::Test {
 protected:
  void SetUp() override { load(1, DX_ABI_VERSION); }
  // Loads mirror.so as a host speaking ABI [min_abi, max_abi] would.
  void load(uint32_t min_abi, uint32_t max_abi) {
    if (info_.shutdown) info_.shutdown(state_);
    if (library_) dlclose(library_);
    library_ = nullptr;
    info_ = {};
    state_ = nullptr;
    const std::string path = std::string(DEIXIS_PLUGIN_DIR) + "/mirror.so";
    library_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(library_, nullptr) << dlerror();
    auto negotiate = reinterpret_cast<dx_plugin_negotiate_fn>(dlsym(library_, DX_PLUGIN_ENTRY_NAME));
    ASSERT_NE(negotiate, nullptr);
    dx_negotiate_request request{sizeof(request), min_abi, max_abi, &get_proc};
    info_.struct_size = sizeof(info_);
    ASSERT_EQ(negotiate(&request, &info_), DX_OK);
    EXPECT_EQ(info_.abi_version, max_abi < DX_ABI_VERSION ? max_abi : DX_ABI_VERSION);
    g_registered.clear();
    dx_host_info host{sizeof(host), info_.abi_version, nullptr, &get_proc};
    char error[256] = "";
    ASSERT_EQ(info_.init(&host, &state_, error, sizeof(error)), DX_OK) << error;
    ASSERT_EQ(g_registered.size(), 1u);
    op_ = g_registered[0];
    ASSERT_STREQ(op_.name, "motion.mirror");
  }
  void TearDown() override {
    if (info_.shutdown) info_.shutdown(state_);
    if (library_) dlclose(library_);
  }

  void* library_ = nullptr;
  dx_plugin_info info_{};
  void* state_ = nullptr;
  dx_operation_desc op_{};
};

TEST_F(MirrorPlugin, MirrorsLikeTheLibrary) {
  test::HumanoidSpec spec;
  spec.random_rest = true;
  const Skeleton s = test::make_humanoid(spec);
  Motion motion;
  motion.name = "m";
  motion.resize(6, s.size());
  std::mt19937 rng(1);
  for (glm::quat& q : motion.rotations) q = test::random_rotation(rng);
  for (glm::vec3& t : motion.root_translations) t = glm::vec3(0.1f, 1.0f, 0.2f);
  const Motion expected = *mirror_motion(s, motion);

  std::vector<int32_t> parents(s.parents.begin(), s.parents.end());
  std::vector<dx_vec3> translations;
  std::vector<dx_quat> rotations;
  std::vector<const char*> names;
  for (size_t i = 0; i < s.size(); ++i) {
    const Transform& t = s.rest_local[i];
    translations.push_back({t.translation.x, t.translation.y, t.translation.z});
    rotations.push_back({t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w});
    names.push_back(s.joint_names[i].c_str());
  }
  std::vector<dx_vec3> in_t;
  std::vector<dx_quat> in_r;
  for (const glm::vec3& t : motion.root_translations) in_t.push_back({t.x, t.y, t.z});
  for (const glm::quat& q : motion.rotations) in_r.push_back({q.x, q.y, q.z, q.w});

  dx_mirror_args args{};
  args.struct_size = sizeof(args);
  args.skeleton = {uint32_t(s.size()), parents.data(), translations.data(), rotations.data(), nullptr, names.data()};
  args.motion = {6, uint32_t(s.size()), 30.0f, in_t.data(), in_r.data()};
  std::vector<dx_vec3> out_t(6);
  std::vector<dx_quat> out_r(6 * s.size());
  dx_motion_buffer buffer{6, uint32_t(s.size()), out_t.data(), out_r.data(), 0, 0.0f};
  dx_mirror_result result{};
  result.struct_size = sizeof(result);
  result.out = &buffer;
  char error[256] = "";
  ASSERT_EQ(op_.invoke(op_.user_data, &args, &result, error, sizeof(error)), DX_OK) << error;
  EXPECT_EQ(result.method_used, DX_MIRROR_REST_DELTA);
  EXPECT_EQ(result.pair_count, 7u);
  EXPECT_EQ(buffer.frame_count, 6u);
  for (size_t i = 0; i < out_r.size(); ++i)
    EXPECT_LT(rotation_distance_deg(glm::quat(out_r[i].w, out_r[i].x, out_r[i].y, out_r[i].z), expected.rotations[i]), 1e-4f);
  EXPECT_FLOAT_EQ(out_t[0].x, -0.1f);

  buffer.frame_capacity = 5;
  EXPECT_EQ(op_.invoke(op_.user_data, &args, &result, error, sizeof(error)), DX_BUFFER_TOO_SMALL);
  EXPECT_NE(std::string(error).find("fewer frames"), std::string::npos) << error;
}

// ABI 2 changed only the device part: an ABI-1 host still gets motion.mirror; a host with no
// version in common is refused, the info naming the version the plugin wants.
TEST_F(MirrorPlugin, SpeaksAbi1And2AndRefusesOthers) {
  ASSERT_NO_FATAL_FAILURE(load(1, 1));
  ASSERT_NO_FATAL_FAILURE(load(2, 2));
  auto negotiate = reinterpret_cast<dx_plugin_negotiate_fn>(dlsym(library_, DX_PLUGIN_ENTRY_NAME));
  dx_negotiate_request request{sizeof(request), DX_ABI_VERSION + 1, DX_ABI_VERSION + 1, &get_proc};
  dx_plugin_info info{};
  info.struct_size = sizeof(info);
  EXPECT_EQ(negotiate(&request, &info), DX_ABI_MISMATCH);
  EXPECT_EQ(info.abi_version, DX_ABI_VERSION);
}

}  // namespace
}  // namespace dx

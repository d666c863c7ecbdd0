// The ECS-driven app loop: devices drive the character, swaps, faults, determinism.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "deixis/anim/humanoid.hpp"
#include "deixis/core/quat.hpp"
#include "deixis/runtime/systems.hpp"
#include "runtime_test_util.hpp"

namespace dx::runtime {
namespace {

using test::offscreen_options;
using test::test_host;

// The last orientation sample of every channel that sim_device delivers in `reads` reads,
// read straight from the plugin (not through the runtime).
std::map<std::string, glm::quat> last_orientations(PluginHost& host, const std::string& config, int reads) {
  auto device = host.open_device("sim_device", config);
  EXPECT_TRUE(device) << device.error().message;
  std::map<std::string, glm::quat> last;
  if (!device) return last;
  const std::vector<dx_channel_info> channels = device->channels();
  std::vector<dx_sample> samples(256);
  for (int i = 0; i < reads; ++i) {
    auto n = device->read(samples);
    EXPECT_TRUE(n) << n.error().message;
    if (!n) break;
    for (uint32_t k = 0; k < *n; ++k) {
      const dx_sample& s = samples[k];
      if (s.type != DX_CHANNEL_ORIENTATION) continue;
      last[channels.at(s.channel).name] =
          glm::quat(s.data.orientation[3], s.data.orientation[0], s.data.orientation[1], s.data.orientation[2]);
    }
  }
  return last;
}

// Model-space rotation of joint `role` in the pose the renderer was given.
glm::quat drawn_rotation(App& app, const char* role) {
  const render::Scene& scene = *app.world().resource<render::Scene>();
  const render::ModelInfo& info = app.renderer().model_info(scene.characters.at(0).model);
  auto mapping = map_humanoid(info.model.skeleton);
  EXPECT_TRUE(mapping);
  const int joint = *mapping->joint(role);
  const glm::mat4& m = scene.characters.at(0).joint_model.at(size_t(joint));
  return glm::normalize(glm::quat_cast(glm::mat3(m)));
}

glm::quat rest_rotation(App& app, const char* role) {
  const render::Scene& scene = *app.world().resource<render::Scene>();
  const render::ModelInfo& info = app.renderer().model_info(scene.characters.at(0).model);
  const int joint = *map_humanoid(info.model.skeleton)->joint(role);
  return glm::normalize(glm::quat_cast(glm::mat3(info.rest_joint_model.at(size_t(joint)))));
}

void expect_pose_follows(App& app, const std::map<std::string, glm::quat>& samples) {
  for (const SiteRole& site : vest_site_roles()) {
    auto it = samples.find(site.site);
    if (it == samples.end()) continue;
    const glm::quat expected = it->second * rest_rotation(app, site.role);
    EXPECT_LT(rotation_distance_deg(drawn_rotation(app, site.role), expected), 0.05) << site.site;
  }
}

TEST(App, VirtualSimDeviceDrivesTheDrawnPose) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  AppOptions options = offscreen_options(10);
  const std::string config = "clock=virtual rate=120 seed=3";
  options.devices = {{"sim_device", config}};
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  // 10 frames of 4 steps at 120 Hz: one read a step; the first two are reset and sync.
  const uint64_t steps = (*app)->world().clock().steps();
  ASSERT_EQ(steps, 40u);
  const auto expected = last_orientations(*host, config, int(steps));
  ASSERT_EQ(expected.size(), 5u);
  expect_pose_follows(**app, expected);
  // The pose is the device's, not the rest pose.
  EXPECT_GT(rotation_distance_deg(drawn_rotation(**app, "rightLowerArm"), rest_rotation(**app, "rightLowerArm")), 1.0);
}

TEST(App, SwappingTheDeviceMidRunFollowsTheNewOne) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  AppOptions options = offscreen_options(12);
  options.devices = {{"sim_device", "clock=virtual seed=3"}};
  DeviceAction swap;
  swap.kind = DeviceAction::Replace;
  swap.frame = 6;
  swap.spec = {"sim_device", "clock=virtual seed=9"};
  options.device_actions = {swap};
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  // The replacement opened before frame 6 has run 6 frames x 4 steps of reads.
  expect_pose_follows(**app, last_orientations(*host, "clock=virtual seed=9", 24));
  const auto snapshot = (*app)->devices().snapshot(0);
  ASSERT_EQ(snapshot.size(), 1u);
  EXPECT_EQ(snapshot[0].spec, "sim_device clock=virtual seed=9");
  EXPECT_EQ(snapshot[0].status, SlotStatus::Streaming);
  EXPECT_EQ((*app)->world().count<DeviceInput>(), 1u);  // the old device's entity is gone
}

TEST(App, EntitiesForObjectsCharacterCameraAndDevices) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  AppOptions options = offscreen_options(2);
  options.devices = {{"sim_device", "clock=virtual"}};
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  ecs::World& world = (*app)->world();
  EXPECT_EQ(world.count<SceneObject>(), (*app)->stage().scene.objects.size());
  EXPECT_EQ(world.count<Character>(), 1u);
  EXPECT_EQ(world.count<CameraView>(), 1u);
  EXPECT_EQ(world.count<DeviceInput>(), 1u);
  EXPECT_EQ(world.count<DeviceDrive>(), 1u);
  std::vector<std::string> names;
  for (const ecs::SystemInfo& s : world.systems()) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"device_poll", "device_lifecycle", "view_input", "animation_playback",
                                             "vest_calibrate", "device_drive", "forward_kinematics", "scene_sync", "draw"}));
}

TEST(App, MissingPluginIsAFailedDeviceAndTheAppRuns) {
  auto host = test_host();
  AppOptions options = offscreen_options(3);
  options.devices = {{"no_such_plugin", "x=1"}};
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  EXPECT_EQ((*app)->result().frames_drawn, 3);
  const auto report = (*app)->report(false);
  ASSERT_EQ(report["devices"].size(), 1u);
  EXPECT_EQ(report["devices"][0]["status"], "failed");
  EXPECT_NE(report["devices"][0]["reason"].get<std::string>().find("no_such_plugin"), std::string::npos)
      << report.dump();
}

TEST(App, UnpluggedDeviceIsReopenedAndTheAppRuns) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  AppOptions options = offscreen_options(30);  // 1 s of virtual time
  options.devices = {{"sim_device", "clock=virtual fail_after=20"}};
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  EXPECT_EQ((*app)->result().frames_drawn, 30);
  const auto snapshot = (*app)->devices().snapshot(0);
  ASSERT_EQ(snapshot.size(), 1u);
  EXPECT_GE(snapshot[0].reopens, 1u);  // lost after 20 frames, reopened with back-off
  EXPECT_GT(snapshot[0].samples, 20u);
}

TEST(App, BrokenDevicePluginsAreReportedAndTheAppRuns) {
  auto host = test_host();
  for (const char* name : {"fixture_throws_in_open", "fixture_garbage_read"}) {
    const std::string path = std::string(DEIXIS_PLUGIN_FIXTURE_DIR) + "/" + name + ".so";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is not built";
    ASSERT_EQ(host->load(path).status, PluginStatus::Ok) << path;
  }
  AppOptions options = offscreen_options(75);  // 2.5 s of virtual time: past the 2 s watchdog
  options.devices = {{"fixture_throws_in_open", ""}, {"fixture_garbage_read", ""}};
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  EXPECT_EQ((*app)->result().frames_drawn, 75);
  const auto report = (*app)->report(false);
  ASSERT_EQ(report["devices"].size(), 2u) << report.dump(2);
  for (const auto& device : report["devices"]) {
    EXPECT_NE(device["status"], "streaming") << device.dump();
    EXPECT_GT(device["errors"].get<int>(), 0) << device.dump();
    EXPECT_EQ(device["samples"], 0) << device.dump();
  }
  EXPECT_NE(report["devices"][0]["reason"].get<std::string>().find("exception"), std::string::npos)
      << report["devices"][0].dump();
  EXPECT_EQ((*app)->world().count<DeviceDrive>(), 0u);  // nothing valid to drive the character with
}

TEST(App, EverySampleOfTheDeviceIsConsumed) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  AppOptions options = offscreen_options(6);
  options.devices = {{"sim_device", "clock=virtual frames=7"}};  // several device frames per step
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  const auto snapshot = (*app)->devices().snapshot(0);
  ASSERT_EQ(snapshot.size(), 1u);
  uint64_t consumed = 0;
  (*app)->world().each<DeviceInput>([&](DeviceInput& input) { consumed += input.samples_consumed; });
  EXPECT_GT(snapshot[0].samples, 0u);
  EXPECT_EQ(consumed, snapshot[0].samples);
}

TEST(App, VirtualRunsReportTheSame) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto run_once = [] {
    auto host = test_host();
    AppOptions options = offscreen_options(8);
    options.devices = {{"sim_device", "clock=virtual seed=5"}};
    auto app = App::create(options, *host);
    EXPECT_TRUE(app) << app.error().message;
    if (!app) return std::string();
    EXPECT_TRUE((*app)->run());
    const render::Scene& scene = *(*app)->world().resource<render::Scene>();
    std::string bytes = (*app)->report(false).dump();
    const auto& joints = scene.characters.at(0).joint_model;
    bytes.append(reinterpret_cast<const char*>(joints.data()), joints.size() * sizeof(glm::mat4));
    return bytes;
  };
  const std::string a = run_once();
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, run_once());
}

TEST(App, ClickSelectsTheObjectUnderTheCursor) {
  auto host = test_host();
  AppOptions options = offscreen_options(1);
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ecs::World& world = (*app)->world();
  const render::Scene& scene = (*app)->stage().scene;
  // Project the first selectable object's anchor into a 96x72 view and click there.
  int target = -1;
  for (size_t i = 0; i < scene.objects.size() && target < 0; ++i)
    if (scene.objects[i].selectable) target = int(i);
  ASSERT_GE(target, 0);
  const glm::vec3 centre = glm::vec3(scene.objects[size_t(target)].transform[3]);
  const glm::vec4 clip = scene.camera.projection(96.0f / 72.0f) * scene.camera.view() * glm::vec4(centre, 1.0f);
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  FrameInput& input = *world.resource<FrameInput>();
  input.window_size = {96.0f, 72.0f};
  input.clicks.push_back({(ndc.x * 0.5f + 0.5f) * 96.0f, (ndc.y * 0.5f + 0.5f) * 72.0f});
  ASSERT_TRUE((*app)->frame());
  EXPECT_EQ(world.resource<Selection>()->object, target);
  EXPECT_EQ(world.resource<render::Scene>()->selected, target);
}

// ---- the vest: calibration requested at a scenario time --------------------------------------

namespace vest_tests {

// Named after the test too: ctest runs the tests that write the same vest at once.
std::string write_vest(const std::string& name, const std::string& json) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("deixis_app_" + test + "_" + name + ".json");
  std::ofstream(path) << json;
  return path.string();
}

const char* kNorthVest = R"({"name": "north", "heading": "north", "countdown_s": 0, "sites": [
  {"site": "spine"}, {"site": "head"}, {"site": "right_upper_arm"}, {"site": "right_forearm"}, {"site": "right_hand"}]})";

std::unique_ptr<App> run_app(PluginHost& host, const std::string& config, double calibrate_at_s) {
  AppOptions options = offscreen_options(10);
  options.devices = {{"sim_device", config}};
  options.vest_file = write_vest("north", kNorthVest);
  options.calibrate_at_s = calibrate_at_s;
  auto app = App::create(options, host);
  EXPECT_TRUE(app) << app.error().message;
  if (!app) return nullptr;
  EXPECT_TRUE((*app)->run());
  return std::move(*app);
}

TEST(AppVest, CalibrationTakesTheReadingsOfItsMomentAsTheTPose) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  const std::string config = "clock=virtual rate=120 seed=4";
  auto plain = run_app(*host, config, -1);
  auto calibrated = run_app(*host, config, 0.2);
  ASSERT_TRUE(plain && calibrated);
  const auto report = calibrated->report(false);
  ASSERT_TRUE(report["vest"].is_object()) << report.dump(2);
  EXPECT_EQ(report["vest"]["state"], "calibrated") << report["vest"].dump();
  EXPECT_EQ(report["vest"]["name"], "north");
  EXPECT_EQ(report["vest"]["sites"].size(), 5u);
  EXPECT_TRUE(report["vest"]["missing"].empty()) << report["vest"].dump();
  EXPECT_EQ(plain->report(false)["vest"]["state"], "uncalibrated");
  // Uncalibrated the drawn rotation is c_now * rest, calibrated (c_now * c_cal^-1) * rest: the
  // two give back c_cal, which must be what the sensor read at 0.2 s.
  for (const char* role : {"rightLowerArm", "head"}) {
    const glm::quat rest = rest_rotation(*plain, role);
    const glm::quat c_cal = rest * glm::inverse(drawn_rotation(*calibrated, role)) * drawn_rotation(*plain, role) * glm::inverse(rest);
    const std::string site = std::strcmp(role, "head") == 0 ? "head" : "right_forearm";
    float best = 180;
    for (int reads = 20; reads <= 30; ++reads) {
      best = std::min(best, rotation_distance_deg(c_cal, last_orientations(*host, config, reads).at(site)));
    }
    EXPECT_LT(best, 0.01f) << role;
    EXPECT_GT(rotation_distance_deg(drawn_rotation(*calibrated, role), drawn_rotation(*plain, role)), 0.5f) << role;
  }
}

// The countdown outlasts the simulated T-pose (0.5 s): the calibration is taken in the motion's
// first pose, and the message says which site turned meanwhile. Held through: no such words.
TEST(AppVest, MovingDuringTheCountdownIsNamedInTheMessage) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  const std::string motion = std::string(DEIXIS_SOURCE_DIR) + "/tests/vest_sim/data/wave.bvh";
  auto message = [&](const std::string& tpose_s) {
    AppOptions options = offscreen_options(40);
    options.devices = {{"sim_device", "clock=virtual rate=120 motion=" + motion + " tpose_s=" + tpose_s}};
    options.vest_file = write_vest("countdown", R"({"name": "countdown", "heading": "north", "countdown_s": 0.6, "sites": [
      {"site": "spine"}, {"site": "head"}, {"site": "right_upper_arm"}, {"site": "right_forearm"}, {"site": "right_hand"}]})");
    options.calibrate_at_s = 0.1;
    auto app = App::create(options, *host);
    EXPECT_TRUE(app) << app.error().message;
    if (!app) return std::string();
    EXPECT_TRUE((*app)->run());
    const auto vest = (*app)->report(false)["vest"];
    EXPECT_EQ(vest["state"], "calibrated") << vest.dump();
    return vest["message"].get<std::string>();
  };
  const std::string moved = message("0.5");
  EXPECT_NE(moved.find("turned"), std::string::npos) << moved;
  EXPECT_NE(moved.find("hold the T-pose until it ends"), std::string::npos) << moved;
  const std::string held = message("2");
  EXPECT_EQ(held.find("turned"), std::string::npos) << held;
}

TEST(AppVest, CalibratingWhileSensorsAreSilentFailsNamingTheSite) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  auto app = run_app(*host, "clock=virtual rate=120", 0.0);  // the first step: reset, nothing read yet
  ASSERT_TRUE(app);
  const auto vest = app->report(false)["vest"];
  ASSERT_TRUE(vest.is_object());
  EXPECT_EQ(vest["state"], "failed");
  EXPECT_NE(vest["message"].get<std::string>().find("site 'spine' has no reading"), std::string::npos) << vest.dump();
}

// The glove values of the last read of sim_device after `reads` reads.
std::vector<float> last_glove(PluginHost& host, const std::string& config, int reads) {
  auto device = host.open_device("sim_device", config);
  std::vector<float> last;
  if (!device) return last;
  std::vector<dx_sample> samples(256);
  for (int i = 0; i < reads; ++i) {
    auto n = device->read(samples);
    if (!n) break;
    for (uint32_t k = 0; k < *n; ++k) {
      if (samples[k].type == DX_CHANNEL_ANALOG && samples[k].data.analog.count == 15)
        last.assign(samples[k].data.analog.values, samples[k].data.analog.values + 15);
    }
  }
  return last;
}

TEST(AppVest, TheGloveBendsTheFingers) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  const std::string config = "clock=virtual rate=120 seed=4";
  AppOptions options = offscreen_options(10);
  options.devices = {{"sim_device", config}};  // the built-in vest: its glove is the channel "glove"
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  const std::vector<float> glove = last_glove(*host, config, int((*app)->world().clock().steps()));
  ASSERT_EQ(glove.size(), 15u);
  // Value 3 is rightIndexProximal (sim_device has no "roles" command: the documented default
  // order), which bends 80 degrees at flexion 1.
  const glm::quat local = glm::inverse(drawn_rotation(**app, "rightHand")) * drawn_rotation(**app, "rightIndexProximal");
  const glm::quat rest = glm::inverse(rest_rotation(**app, "rightHand")) * rest_rotation(**app, "rightIndexProximal");
  EXPECT_NEAR(rotation_distance_deg(local, rest), 80.0f * glove[3], 0.5f) << "flexion " << glove[3];
  EXPECT_GT(glove[3], 0.05f);  // a bend to see
}

TEST(AppVest, SitesNoDeviceFeedsAreNamed) {
  DEIXIS_REQUIRE_PLUGIN("sim_device");
  auto host = test_host();
  AppOptions options = offscreen_options(4);
  options.devices = {{"sim_device", "clock=virtual"}};
  options.vest_file = write_vest("legs", R"({"name": "legs", "sites": [{"site": "head"}, {"site": "left_foot"}]})");
  auto app = App::create(options, *host);
  ASSERT_TRUE(app) << app.error().message;
  ASSERT_TRUE((*app)->run());
  const auto vest = (*app)->report(false)["vest"];
  ASSERT_EQ(vest["sites"].size(), 1u) << vest.dump();
  ASSERT_EQ(vest["missing"].size(), 1u) << vest.dump();
  EXPECT_EQ(vest["missing"][0], "left_foot (no device has an orientation channel 'left_foot')");
}

TEST(AppVest, ABrokenVestFileStopsTheAppNamingThePath) {
  auto host = test_host();
  AppOptions options = offscreen_options(1);
  options.vest_file = write_vest("broken", R"({"sites": [{"site": "head", "chanel": "x"}]})");
  auto app = App::create(options, *host);
  ASSERT_FALSE(app);
  EXPECT_NE(app.error().message.find("/sites/0/chanel: unknown key"), std::string::npos) << app.error().message;
  EXPECT_NE(app.error().message.find(options.vest_file), std::string::npos) << app.error().message;
}

}  // namespace vest_tests

}  // namespace
}  // namespace dx::runtime

// `deixis render sequence` on lavapipe, run as a user would: a short sequence renders to as
// many frames as its duration asks, at each stroke the drawn finger ray reaches the target,
// captions show, and a step that cannot be synthesized fails with its index and reason.
// Small images and a low frame rate keep each run to a few seconds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "deixis/asset/scenario.hpp"
#include "deixis/render/image.hpp"
#include "deixis/render/scene.hpp"
#include "support/caption_pixels.hpp"
#include "support/command.hpp"
#include "support/plugins.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;
constexpr double kFps = 8.0;
// Two targets on either side of the trainer that the solver reaches from where it stands.
constexpr const char* kLeftTarget = "valve_wheel";
constexpr const char* kRightTarget = "control_panel";

// Per test: ctest runs the tests at once, and several write room.json.
fs::path temp_path(const std::string& name) { return test::test_temp_path("deixis_render_sequence_", name); }

// The default room with the test's sequences, the character by absolute path (the file lives in /tmp).
std::string write_room() {
  auto s = load_scenario(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
  EXPECT_TRUE(s.ok()) << s.error().message;
  s->character.model = s->resolve(s->character.model);
  using T = SequenceStepType;
  s->sequences = {
      {"two", {{T::kCaption, "", "Valve", "", 0}, {T::kPoint, kLeftTarget, "", "", 0.25f}, {T::kCaption, "", "", "", 0},
               {T::kPoint, kRightTarget, "", "", 0}}},
      {"look", {{T::kCamera, "", "", "side", 0}, {T::kHold, "", "", "", 0.25f}, {T::kLookAtCamera, "", "", "", 1}}},
      {"pause", {{T::kCamera, "", "", "side", 0}, {T::kHold, "", "", "", 0.5f}}},
  };
  const std::string path = temp_path("room.json").string();
  EXPECT_TRUE(save_scenario(path, *s).ok());
  return path;
}

test::CommandResult render_sequence(const std::string& args) {
  return test::run_deixis("render sequence --size 160x120 --fps " + std::to_string(int(kFps)) + " " + args, true);
}

glm::vec3 vec(const nlohmann::json& j) { return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>()}; }

std::string frame_file(const fs::path& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05d.png", index);
  return (dir / name).string();
}

TEST(RenderSequence, FramesMatchTheDurationAndTheRayReachesEachTargetAtItsStroke) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const std::string room = write_room();
  const fs::path out = temp_path("two");
  fs::remove_all(out);
  auto result = render_sequence("--scenario " + room + " --sequence two --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;

  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(summary.is_discarded()) << "summary.json is JSON";
  const int frames = summary["frames"].get<int>();
  int pngs = 0;
  for (const auto& entry : fs::directory_iterator(out)) pngs += entry.path().extension() == ".png";
  EXPECT_EQ(pngs, frames);
  ASSERT_TRUE(fs::exists(frame_file(out, frames - 1)));

  // The steps tile the timeline; the frame count is the duration at the frame rate.
  const auto& steps = summary["steps"];
  ASSERT_EQ(steps.size(), 4u);
  double t = 0.0;
  for (const auto& step : steps) {
    EXPECT_NEAR(step["start_s"].get<double>(), t, 1e-9) << step.dump();
    EXPECT_EQ(step["start_frame"].get<int>(), int(std::lround(step["start_s"].get<double>() * kFps)));
    EXPECT_EQ(step["end_frame"].get<int>(), int(std::lround(step["end_s"].get<double>() * kFps)));
    t = step["end_s"].get<double>();
  }
  EXPECT_NEAR(summary["duration_s"].get<double>(), t, 1e-9);
  EXPECT_EQ(frames, int(std::lround(t * kFps)));

  auto room_file = load_scenario(room);
  ASSERT_TRUE(room_file.ok());
  for (int i : {1, 3}) {
    const auto& step = steps[size_t(i)];
    const double duration = step["end_s"].get<double>() - step["start_s"].get<double>();
    EXPECT_GT(duration, 1.0) << "a whole gesture, rest to stroke to rest: " << step.dump();
    EXPECT_LT(duration, 10.0) << step.dump();
    ASSERT_EQ(step.value("status", ""), "ok") << step.dump();
    const int stroke = step["stroke_frame"].get<int>();
    EXPECT_GE(stroke, step["start_frame"].get<int>());
    EXPECT_LT(stroke, step["end_frame"].get<int>());
    // The ray drawn at the stroke frame, against the anchor read from the room file.
    const glm::vec3 target = room_file->object(step["object"].get<std::string>())->anchor_world();
    const glm::vec3 origin = vec(step["finger_ray"]["origin"]);
    const glm::vec3 direction = glm::normalize(vec(step["finger_ray"]["direction"]));
    const float along = glm::dot(target - origin, direction);
    EXPECT_GT(along, 0.0f) << "the target lies ahead of the finger";
    const float miss_m = glm::length(target - (origin + along * direction));
    EXPECT_LT(miss_m, 0.01f) << step["object"] << ": the finger ray passes " << miss_m << " m from the target";
    EXPECT_LT(glm::length(vec(step["ray_end"]) - target), 0.01f);
  }
  EXPECT_EQ(steps[1]["arm"], "left");   // the valve is on the trainer's left (+X)
  EXPECT_EQ(steps[3]["arm"], "right");

  // The caption shows during the first gesture and is cleared for the second.
  const size_t with_caption = test::white_caption_pixels(frame_file(out, steps[1]["stroke_frame"].get<int>()));
  const size_t without = test::white_caption_pixels(frame_file(out, steps[3]["stroke_frame"].get<int>()));
  EXPECT_GT(with_caption, 5u) << "caption text in the bottom band";
  EXPECT_LT(without, with_caption / 4 + 1);
}

// Pixels that differ by more than a few levels in any channel between two frames.
size_t changed_pixels(const std::string& a_png, const std::string& b_png) {
  auto a = render::read_png(a_png), b = render::read_png(b_png);
  if (!a || !b || a->pixels.size() != b->pixels.size()) return 0;
  size_t changed = 0;
  for (size_t i = 0; i + 3 < a->pixels.size(); i += 4)
    changed += std::abs(a->pixels[i] - b->pixels[i]) + std::abs(a->pixels[i + 1] - b->pixels[i + 1]) +
                   std::abs(a->pixels[i + 2] - b->pixels[i + 2]) > 12;
  return changed;
}

// look_at_camera after a cut to the "side" camera (about 47 degrees to the trainer's right):
// gaze.look turns the head to the camera's position read from the file, and back; the frames
// of the look show the head moving while the standing body does not.
TEST(RenderSequence, LookAtCameraTurnsTheHeadToTheCamera) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const std::string room = write_room();
  const fs::path out = temp_path("look");
  fs::remove_all(out);
  // Large enough for the head to cover some pixels.
  auto result = test::run_deixis("render sequence --size 320x240 --fps " + std::to_string(int(kFps)) + " --scenario " + room +
                                     " --sequence look --out " + out.string(), true);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(summary.is_discarded());
  const nlohmann::json& look = summary["steps"][2];
  ASSERT_EQ(look["type"], "look_at_camera") << look.dump();
  EXPECT_EQ(look["end_frame"].get<int>() - look["start_frame"].get<int>(), int(kFps)) << "one second at the frame rate";
  EXPECT_EQ(summary["frames"].get<int>(), int(std::lround((0.25 + 1.0) * kFps)));
  auto room_file = load_scenario(room);
  ASSERT_TRUE(room_file.ok());
  EXPECT_LT(glm::length(vec(look["look_at_world"]) - room_file->camera("side")->position), 1e-4f) << look.dump();
  EXPECT_FALSE(look["gaze_limited"].get<bool>()) << look.dump();
  EXPECT_LT(look["gaze_error_deg"].get<double>(), 3.0) << "the head faces the camera while held: " << look.dump();
  EXPECT_GT(look["head_turn_deg"].get<double>(), 20.0) << "a real turn, not a nod: " << look.dump();
  // The hold's last frame and the look's first are the same pose; the middle of the look is not.
  const int first = look["start_frame"].get<int>();
  EXPECT_LT(changed_pixels(frame_file(out, first - 1), frame_file(out, first)), 20u);
  EXPECT_GT(changed_pixels(frame_file(out, first), frame_file(out, first + int(kFps) / 2)), 20u) << "the head turned";
}

// The finger ray's colour (PointingSession's kRayColor 1, 0.3, 0.1: 255, 76, 26 in the PNG, a
// little lighter where the thin line blends with what is behind it): strong red, far less green,
// little blue. The selection's highlight (226, 185, 97) and the target marker (yellow) are not.
bool ray_coloured(const uint8_t* p) { return p[0] > 200 && p[0] - p[1] > 90 && p[2] < 90 && p[1] >= p[2]; }

// Whether a pixel within `radius` of `at` is ray-coloured in `with` and differs from `without`
// (the same frame rendered without the overlay), so it is the drawn ray, not the scene.
bool ray_near(const render::RgbaImage& with, const render::RgbaImage& without, glm::vec2 at, int radius) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = int(std::lround(at.x)) + dx, y = int(std::lround(at.y)) + dy;
      if (x < 0 || y < 0 || x >= int(with.width) || y >= int(with.height)) continue;
      const size_t i = 4 * (size_t(y) * with.width + size_t(x));
      if (ray_coloured(&with.pixels[i]) && std::memcmp(&with.pixels[i], &without.pixels[i], 3) != 0) return true;
    }
  return false;
}

// Where the scenario camera `name` shows a world point in a width x height image.
glm::vec2 project(const Scenario& s, const std::string& name, glm::vec3 p, glm::vec2 size) {
  const ScenarioCamera& c = *s.camera(name);
  render::Camera camera;
  camera.position = c.position;
  camera.target = c.target;
  camera.fov_y_deg = c.fov_deg;
  const glm::vec4 clip = camera.projection(size.x / size.y) * camera.view() * glm::vec4(p, 1.0f);
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;  // Vulkan: y down
  return {(ndc.x * 0.5f + 0.5f) * size.x, (ndc.y * 0.5f + 0.5f) * size.y};
}

// The stroke frames themselves: the ray drawn in the frame (its pixels, where the same frame
// without the overlay has none) passes through the target anchor, projected by the scenario's
// camera, and goes on beyond it as drawn. (The fingertip is only centimetres from the valve at
// the stroke, so the stretch behind the target is the part of the ray that shows.)
TEST(RenderSequence, TheStrokeFramesShowTheFingerRayReachingEachTarget) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const std::string room = write_room();
  const fs::path with = temp_path("ray_with"), without = temp_path("ray_without");
  const std::string args = "render sequence --size 320x240 --fps 4 --scenario " + room + " --sequence two --out ";
  ASSERT_EQ(test::run_deixis(args + with.string(), true).exit_code, 0);
  auto plain = test::run_deixis(args + without.string() + " --overlay none", true);
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  std::ifstream in(with / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(summary.is_discarded());
  auto room_file = load_scenario(room);
  ASSERT_TRUE(room_file.ok());
  const glm::vec2 size(320.0f, 240.0f);
  for (int i : {1, 3}) {
    const auto& step = summary["steps"][size_t(i)];
    const std::string object = step["object"].get<std::string>();
    const int stroke = step["stroke_frame"].get<int>();
    auto a = render::read_png(frame_file(with, stroke)), b = render::read_png(frame_file(without, stroke));
    ASSERT_TRUE(a && b) << frame_file(with, stroke);
    const glm::vec3 target = room_file->object(object)->anchor_world();
    const glm::vec3 origin = vec(step["finger_ray"]["origin"]);
    const glm::vec3 direction = glm::normalize(vec(step["finger_ray"]["direction"]));
    const float to_target = glm::length(target - origin);
    const glm::vec2 at_target = project(*room_file, "default", target, size);
    const glm::vec2 beyond = project(*room_file, "default", origin + direction * (to_target + 0.16f), size);
    ASSERT_GT(glm::length(beyond - at_target), 5.0f) << object << ": the drawn ray spans some pixels beyond the target";
    EXPECT_TRUE(ray_near(*a, *b, at_target, 2)) << object << ": the drawn ray does not pass the target's pixel " << at_target.x
                                                << "," << at_target.y;
    for (float past_m : {0.08f, 0.16f})
      EXPECT_TRUE(ray_near(*a, *b, project(*room_file, "default", origin + direction * (to_target + past_m), size), 2))
          << object << ": no ray " << past_m << " m beyond the target";
    size_t ray_pixels = 0;
    for (size_t k = 0; k < a->pixels.size(); k += 4)
      ray_pixels += ray_coloured(&a->pixels[k]) && std::memcmp(&a->pixels[k], &b->pixels[k], 3) != 0;
    EXPECT_GT(ray_pixels, 3u);
    EXPECT_LT(ray_pixels, a->pixels.size() / 4 / 50) << "the ray is a line, not a flood";
  }
}

// The shipped tour stays renderable: every point step is synthesized and hits its target
// (tiny frames at 2 fps: this checks the gestures, not the pictures).
TEST(RenderSequence, TheDefaultTourRenders) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const fs::path out = temp_path("tour");
  fs::remove_all(out);
  auto result = test::run_deixis("render sequence --sequence tour --size 64x48 --fps 2 --json --out " + out.string(), true);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(summary.is_discarded());
  int points = 0, looks = 0;
  for (const auto& step : summary["steps"]) {
    if (step["type"] == "look_at_camera") {  // from the default camera straight ahead: within the neck's reach
      ++looks;
      EXPECT_FALSE(step["gaze_limited"].get<bool>()) << step.dump();
      EXPECT_LT(step["gaze_error_deg"].get<double>(), 3.0) << step.dump();
    }
    if (step["type"] != "point") continue;
    ++points;
    EXPECT_EQ(step.value("status", ""), "ok") << step.dump();
    EXPECT_LT(step["pointing_error_mm"].get<double>(), 10.0) << step.dump();
  }
  EXPECT_GE(points, 3);
  EXPECT_GE(looks, 1);
}

TEST(RenderSequence, AStepThatCannotBeSynthesizedFailsWithItsIndexAndReason) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const std::string room = write_room();
  const fs::path out = temp_path("fail");
  fs::remove_all(out);
  // No gesture database: the point step says which step, which object and why.
  auto no_db = render_sequence("--scenario " + room + " --sequence two --db /nonexistent/gestures.db --out " + out.string());
  EXPECT_EQ(no_db.exit_code, 1) << no_db.output;
  EXPECT_NE(no_db.output.find("step 1 (point valve_wheel): unavailable: "), std::string::npos) << no_db.output;
  EXPECT_NE(no_db.output.find("/nonexistent/gestures.db"), std::string::npos) << no_db.output;
  EXPECT_FALSE(fs::exists(frame_file(out, 0))) << "nothing is rendered before every step is planned";

  auto unknown = render_sequence("--scenario " + room + " --sequence nope --out " + out.string());
  EXPECT_EQ(unknown.exit_code, 1) << unknown.output;
  EXPECT_NE(unknown.output.find("no sequence 'nope' (sequences: two, look, pause)"), std::string::npos) << unknown.output;
  auto fps = render_sequence("--scenario " + room + " --sequence two --fps 0 --out " + out.string());
  EXPECT_EQ(fps.exit_code, 2) << fps.output;
}

// On a terminal stderr shows each frame as it is rendered and its step; piped, nothing of it.
// (`script`, util-linux's, Essential in Debian, runs the command on a pseudo-terminal.)
TEST(RenderSequence, ProgressShowsOnATerminalOnly) {
  if (test::run_shell("command -v script >/dev/null 2>&1").exit_code != 0)
    GTEST_SKIP() << "script (util-linux) is not installed: no pseudo-terminal to render on";
  const std::string room = write_room();
  const fs::path out = temp_path("progress");
  const std::string args = "render sequence --size 64x48 --fps 8 --scenario " + room + " --sequence pause --out " + out.string();
  auto on_terminal = test::run_shell("script -qec 'env -u DEIXIS_PLUGIN_PATH " + std::string(DEIXIS_BIN_DIR) + "/deixis " +
                                     args + "' /dev/null");
  ASSERT_EQ(on_terminal.exit_code, 0) << on_terminal.output;
  EXPECT_NE(on_terminal.output.find("rendering frame 1/4"), std::string::npos) << on_terminal.output;
  EXPECT_NE(on_terminal.output.find("rendering frame 4/4  step 1 (hold)"), std::string::npos) << on_terminal.output;
  auto piped = render_sequence("--scenario " + room + " --sequence pause --out " + out.string());
  ASSERT_EQ(piped.exit_code, 0) << piped.output;
  EXPECT_EQ(piped.output.find("rendering frame"), std::string::npos) << piped.output;
}

TEST(RenderSequence, AnMp4NeedsFfmpeg) {
  const std::string room = write_room();
  const fs::path video = temp_path("pause.mp4");
  fs::remove(video);
  const bool have_ffmpeg = test::run_shell("command -v ffmpeg >/dev/null 2>&1").exit_code == 0;
  auto result = render_sequence("--scenario " + room + " --sequence pause --out " + video.string());
  if (!have_ffmpeg) {
    EXPECT_EQ(result.exit_code, 1) << result.output;
    EXPECT_NE(result.output.find("ffmpeg is missing"), std::string::npos) << result.output;
    EXPECT_FALSE(fs::exists(video));
    GTEST_SKIP() << "ffmpeg is not installed: checked the refusal only, not the encoding";
  }
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_GT(fs::file_size(video), 0u);
  EXPECT_TRUE(fs::exists(temp_path("pause_frames") / "frame_00003.png"));  // 0.5 s at 8 fps
  EXPECT_FALSE(fs::exists(temp_path("pause_frames") / "frame_00004.png"));
  // The video holds the same frames at the same rate (ffprobe comes with ffmpeg).
  auto probe = test::run_shell("ffprobe -v error -select_streams v:0 -show_entries stream=nb_frames,r_frame_rate -of csv=p=0 " +
                               video.string());
  EXPECT_EQ(probe.output, "8/1,4\n") << "ffprobe: " << probe.output;
}

}  // namespace
}  // namespace dx

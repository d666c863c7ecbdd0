// `deixis render sequence` on lavapipe, run as a user would: a short sequence renders to as
// many frames as its duration asks, at each stroke the drawn finger ray reaches the target,
// captions show, and a step that cannot be synthesized fails with its index and reason.
// Small images and a low frame rate keep each run to a few seconds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "deixis/asset/scenario.hpp"
#include "deixis/render/image.hpp"
#include "support/command.hpp"
#include "support/plugins.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;
constexpr double kFps = 8.0;
// Two targets on either side of the trainer that the solver reaches from where it stands.
constexpr const char* kLeftTarget = "valve_wheel";
constexpr const char* kRightTarget = "control_panel";

fs::path temp_path(const std::string& name) { return test::temp_path("deixis_render_sequence_", name); }

// The default room with the test's sequences, the character by absolute path (the file lives in /tmp).
std::string write_room() {
  auto s = load_scenario(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
  EXPECT_TRUE(s.ok()) << s.error().message;
  s->character.model = s->resolve(s->character.model);
  using T = SequenceStepType;
  s->sequences = {
      {"two", {{T::kCaption, "", "Valve", "", 0}, {T::kPoint, kLeftTarget, "", "", 0.25f}, {T::kCaption, "", "", "", 0},
               {T::kPoint, kRightTarget, "", "", 0}}},
      {"look", {{T::kHold, "", "", "", 0.25f}, {T::kLookAtCamera, "", "", "", 1}}},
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

// Pixels in the caption band (the bottom quarter) that are near white: caption text.
size_t white_caption_pixels(const std::string& png) {
  auto image = render::read_png(png);
  if (!image) return 0;
  size_t white = 0;
  for (uint32_t y = image->height * 3 / 4; y < image->height; ++y)
    for (uint32_t x = 0; x < image->width; ++x) {
      const uint8_t* p = &image->pixels[4 * (size_t(y) * image->width + x)];
      white += p[0] > 235 && p[1] > 235 && p[2] > 235;
    }
  return white;
}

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
  const size_t with_caption = white_caption_pixels(frame_file(out, steps[1]["stroke_frame"].get<int>()));
  const size_t without = white_caption_pixels(frame_file(out, steps[3]["stroke_frame"].get<int>()));
  EXPECT_GT(with_caption, 5u) << "caption text in the bottom band";
  EXPECT_LT(without, with_caption / 4 + 1);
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
  int points = 0;
  for (const auto& step : summary["steps"]) {
    if (step["type"] != "point") continue;
    ++points;
    EXPECT_EQ(step.value("status", ""), "ok") << step.dump();
    EXPECT_LT(step["pointing_error_mm"].get<double>(), 10.0) << step.dump();
  }
  EXPECT_GE(points, 3);
}

TEST(RenderSequence, AStepThatCannotBeSynthesizedFailsWithItsIndexAndReason) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const std::string room = write_room();
  const fs::path out = temp_path("fail");
  fs::remove_all(out);
  auto look = render_sequence("--scenario " + room + " --sequence look --out " + out.string());
  EXPECT_EQ(look.exit_code, 1) << look.output;
  EXPECT_NE(look.output.find("sequence 'look': step 1 (look_at_camera): cannot be synthesized"), std::string::npos)
      << look.output;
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

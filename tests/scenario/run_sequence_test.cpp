// `deixis run --sequence NAME` offscreen, in virtual time: the trainer performs the steps in
// the app's world (its systems, the pointing session, gaze.look, the camera entity) with the
// same timing `deixis render sequence` gives them, and the camera cut shows in the frames.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "deixis/asset/scenario.hpp"
#include "deixis/render/image.hpp"
#include "support/caption_pixels.hpp"
#include "support/command.hpp"
#include "support/plugins.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;
constexpr double kFrameHz = 10.0;  // scenario seconds per offscreen frame: 0.1

// Per test: ctest runs the tests at once, and both write room.json.
fs::path temp_path(const std::string& name) { return test::test_temp_path("deixis_run_sequence_", name); }

// The default room with one sequence of every step type that takes time offscreen.
std::string write_room() {
  auto s = load_scenario(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
  EXPECT_TRUE(s.ok()) << s.error().message;
  s->character.model = s->resolve(s->character.model);
  using T = SequenceStepType;
  s->sequences = {{"all", {{T::kCaption, "", "Valve", "", 0},
                           {T::kPoint, "valve_wheel", "", "", 0.25f},
                           {T::kWaitClick, "", "", "", 0.5f},
                           {T::kCaption, "", "", "", 0},  // cleared: the look's frames show none
                           {T::kLookAtCamera, "", "", "", 1.0f},
                           {T::kCamera, "", "", "side", 0},
                           {T::kPoint, "control_panel", "", "", 0}}}};
  const std::string path = temp_path("room.json").string();
  EXPECT_TRUE(save_scenario(path, *s).ok());
  return path;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

// Share of pixels that differ clearly between two frames.
double changed_share(const fs::path& a_png, const fs::path& b_png) {
  auto a = render::read_png(a_png.string()), b = render::read_png(b_png.string());
  if (!a || !b || a->pixels.size() != b->pixels.size() || a->pixels.empty()) return -1.0;
  size_t changed = 0;
  for (size_t i = 0; i + 3 < a->pixels.size(); i += 4)
    changed += std::abs(a->pixels[i] - b->pixels[i]) + std::abs(a->pixels[i + 1] - b->pixels[i + 1]) +
                   std::abs(a->pixels[i + 2] - b->pixels[i + 2]) > 24;
  return double(changed) / double(a->pixels.size() / 4);
}

fs::path frame_png(const fs::path& dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d.png", frame);
  return dir / name;
}

TEST(RunSequence, OffscreenTheTrainerPerformsEveryStepAsTheRenderTimesIt) {
  DEIXIS_REQUIRE_PLUGIN("inverse_blending");
  const std::string room = write_room();
  const fs::path rendered = temp_path("rendered"), frames = temp_path("frames"), report = temp_path("report.json");
  fs::remove_all(rendered);
  fs::remove_all(frames);
  fs::remove(report);
  auto render = test::run_deixis("render sequence --size 64x48 --fps 2 --scenario " + room + " --sequence all --out " +
                                     rendered.string(), true);
  ASSERT_EQ(render.exit_code, 0) << render.output;
  const nlohmann::json summary = read_json(rendered / "summary.json");
  const double duration = summary["duration_s"].get<double>();
  const int frame_count = int(std::ceil(duration * kFrameHz)) + 5;  // the whole sequence and a little more

  auto run = test::run_deixis("run --offscreen --size 160x120 --clock virtual --frame-hz 10 --input-hz 100 --frames " +
                                  std::to_string(frame_count) + " --frames-dir " + frames.string() + " --scenario " + room +
                                  " --sequence all --report " + report.string(), true);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json played = read_json(report)["sequence"];
  ASSERT_TRUE(played.is_object()) << run.output;
  EXPECT_EQ(played["sequence"], "all");
  EXPECT_EQ(played["state"], "finished") << played.dump();
  EXPECT_EQ(played["error"], "");
  const nlohmann::json& steps = played["steps"];
  ASSERT_EQ(steps.size(), summary["steps"].size()) << played.dump();
  const double step_s = 1.0 / 100.0;  // the run's time advances by fixed steps of 1 / input-hz
  for (size_t i = 0; i < steps.size(); ++i) {
    const nlohmann::json& mine = steps[i];
    const nlohmann::json& theirs = summary["steps"][i];
    ASSERT_EQ(mine["type"], theirs["type"]) << i;
    ASSERT_TRUE(mine["end_s"].is_number()) << mine.dump();
    if (i > 0) {
      EXPECT_DOUBLE_EQ(mine["start_s"].get<double>(), steps[i - 1]["end_s"].get<double>()) << "steps follow each other";
    }
    const double length = mine["end_s"].get<double>() - mine["start_s"].get<double>();
    const double expected = theirs["end_s"].get<double>() - theirs["start_s"].get<double>();
    EXPECT_NEAR(length, expected, 1.5 * step_s) << "step " << i << " (" << mine["type"] << ") lasts as the render times it";
    if (mine["type"] == "point") {
      EXPECT_EQ(mine.value("status", ""), "ok") << mine.dump();
    }
  }
  EXPECT_GT(steps[1]["end_s"].get<double>() - steps[1]["start_s"].get<double>(), 1.0) << "a whole gesture";

  // The cut to "side" changes the whole view; the frames within the look before it hardly change.
  const double cut_s = steps[5]["start_s"].get<double>();
  const int after_cut = int(std::ceil(cut_s * kFrameHz)) + 1, before_cut = after_cut - 3;
  ASSERT_TRUE(fs::exists(frame_png(frames, after_cut))) << frame_png(frames, after_cut);
  EXPECT_GT(changed_share(frame_png(frames, before_cut), frame_png(frames, after_cut)), 0.3) << "the view cut";
  const double within = changed_share(frame_png(frames, before_cut - 1), frame_png(frames, before_cut));
  EXPECT_GE(within, 0.0);
  EXPECT_LT(within, 0.05) << "the head turning changes a few pixels only";

  // The caption "Valve" shows in the frames until it is cleared: a frame late in the wait_click
  // (the trainer standing still) against one early in the look, in nearly the same pose.
  const int cleared = int(std::ceil(steps[3]["start_s"].get<double>() * kFrameHz));
  const size_t with_caption = test::white_caption_pixels(frame_png(frames, cleared - 2).string());
  const size_t without = test::white_caption_pixels(frame_png(frames, cleared + 2).string());
  EXPECT_GT(with_caption, 5u) << "caption text in the bottom band of " << frame_png(frames, cleared - 2);
  EXPECT_LT(without, with_caption / 4 + 1) << frame_png(frames, cleared + 2);
}

TEST(RunSequence, AnUnknownSequenceIsAClearError) {
  const std::string room = write_room();
  auto run = test::run_deixis("run --offscreen --size 64x48 --frames 1 --frames-dir - --scenario " + room + " --sequence nope", true);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("--sequence: " + room + ": no sequence 'nope' (sequences: all)"), std::string::npos) << run.output;
  auto bare = test::run_deixis("run --offscreen --size 64x48 --frames 1 --frames-dir - --scenario none --character " +
                                   std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb --sequence all", true);
  EXPECT_EQ(bare.exit_code, 1) << bare.output;
  EXPECT_NE(bare.output.find("--sequence all: give --scenario FILE"), std::string::npos) << bare.output;
}

}  // namespace
}  // namespace dx

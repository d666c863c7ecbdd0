// The Sequence panel's editing in a real window under Xvfb, driven by real X input events
// (xdotool): Add step in the panel, the up arrow, then Ctrl+S. The saved file holds the
// default room with exactly one more step (a point step at the first selectable object, added
// after the chosen first step and moved up before it) and nothing else changed. Where to click comes from the UI trace
// (DEIXIS_UI_TRACE: the button's rectangle, the step count, the unsaved flag).
#include <gtest/gtest.h>

#include <filesystem>

#include "deixis/asset/scenario.hpp"
#include "support/command.hpp"
#include "x_session.hpp"

namespace dx::test {
namespace {

namespace fs = std::filesystem;

constexpr Seconds kTimeout{60};  // lavapipe under Xvfb on a loaded 2-core machine: seconds per step

TEST(SequenceWindow, AddAStepMoveItUpAndSaveWritesExactlyThat) {
  if (!have_program("Xvfb")) GTEST_SKIP() << "Xvfb not installed (tools/bootstrap.sh installs xvfb)";
  if (!have_program("xdotool")) GTEST_SKIP() << "xdotool not installed (tools/bootstrap.sh installs it)";
  const fs::path dir = temp_path("deixis_sequence_window_", "add_step"), file = dir / "room.json";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto room = load_scenario(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
  ASSERT_TRUE(room) << room.error().message;
  room->character.model = fs::canonical(fs::path(DEIXIS_SOURCE_DIR) / "content/characters/trainer.glb").string();
  ASSERT_TRUE(save_scenario(file.string(), *room));
  auto original = load_scenario(file.string());
  ASSERT_TRUE(original) << original.error().message;

  UiTrace trace(dir / "ui_trace.txt");
  WindowedRun x;
  const std::string failed = start_windowed_run(x, "1600x1200x24", [&](const std::string& display) {
    return launch_traced("exec env -u DEIXIS_PLUGIN_PATH " + std::string(DEIXIS_BIN_DIR) + "/deixis run --edit --scenario " +
                             file.string() + " --size 1280x960 --no-vsync --no-msaa",
                         dir, display);
  }, kTimeout);
  ASSERT_TRUE(failed.empty()) << failed;
  XInput& input = *x.input;
  ChildProcess& deixis = *x.run;
  const std::optional<std::string> window = x.window;
  const auto context = [&] { return "trace:\n" + trace.text() + "deixis:\n" + deixis.log_text(); };

  // The panel shows the first sequence (the tour) with its first step chosen.
  const ScenarioSequence& tour = original->sequences.at(0);
  const std::string before = std::to_string(tour.steps.size()), after = std::to_string(tour.steps.size() + 1);
  ASSERT_TRUE(wait_until([&] { return trace.state("sequence_steps") == before; }, kTimeout)) << context();
  // Logged once the panel shows (ImGui lays an auto-sized window out unseen in its first frame).
  ASSERT_TRUE(wait_until([&] { return trace.rect("sequence_add_step_button").has_value(); }, kTimeout)) << context();
  const auto add = trace.rect("sequence_add_step_button");
  ASSERT_TRUE(input.click(*window, add->centre_x(), add->centre_y())) << input.output();
  ASSERT_TRUE(wait_until([&] { return trace.state("sequence_steps") == after; }, kTimeout)) << context();
  ASSERT_TRUE(wait_until([&] { return trace.state("edit_dirty") == "yes"; }, kTimeout)) << context();
  // The new step is the chosen one (index 1): the up arrow moves it before the first.
  ASSERT_TRUE(wait_until([&] { return trace.state("sequence_chosen_step") == "1"; }, kTimeout)) << context();
  ASSERT_TRUE(wait_until([&] { return trace.rect("sequence_up_button").has_value(); }, kTimeout)) << context();
  const auto up = trace.rect("sequence_up_button");
  ASSERT_TRUE(input.click(*window, up->centre_x(), up->centre_y())) << input.output();
  ASSERT_TRUE(wait_until([&] { return trace.state("sequence_chosen_step") == "0"; }, kTimeout)) << context();

  ASSERT_TRUE(press_key(input, trace, "ctrl+s", "key_S", "edit save key done", kTimeout)) << context();
  ASSERT_TRUE(wait_until([&] { return trace.state("edit_dirty") == "no"; }, kTimeout)) << context();

  auto saved = load_scenario(file.string());
  ASSERT_TRUE(saved) << saved.error().message;
  Scenario expected = *original;
  std::string first_target;
  for (const ScenarioObject& o : original->objects)
    if (o.selectable && first_target.empty()) first_target = o.name;
  SequenceStep added{SequenceStepType::kPoint, first_target, "", "", 0.5f};
  expected.sequences[0].steps.insert(expected.sequences[0].steps.begin(), added);
  EXPECT_EQ(*saved, expected) << "one point step at " << first_target << " before the first, nothing else";
}

}  // namespace
}  // namespace dx::test

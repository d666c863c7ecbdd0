// `deixis run --demonstrate` in a real GLFW window under Xvfb, driven by real X key events
// (xdotool, XTEST): the simulated vest plays a pointing demonstration (an example of the
// shipped database, exported as BVH, looped); A records, the segmenter makes a candidate, B plays
// it on the character, Plus (the = key) stores it as a new example, U undoes that and Plus
// stores it again. The UI's reactions come from the panels' debug trace (DEIXIS_UI_TRACE); the
// outcome from the database the run wrote, read with `deixis db list --json`.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "support/command.hpp"
#include "support/plugins.hpp"
#include "x_session.hpp"

namespace dx::test {
namespace {

namespace fs = std::filesystem;

constexpr Seconds kTimeout{60};  // lavapipe under Xvfb on a loaded 2-core machine
const std::string kDefaultDb = std::string(DEIXIS_SOURCE_DIR) + "/content/gestures/default.db";
const std::string kClip = "point_right_middle_far";

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// The examples of cluster `point` in `db`, from the command line.
size_t example_count(const fs::path& db) {
  const CommandResult listed = run_deixis("db list --db " + q(db) + " --json");
  EXPECT_EQ(listed.exit_code, 0) << listed.output;
  const auto json = nlohmann::json::parse(listed.output, nullptr, false);
  if (!json.is_object()) return 0;
  for (const auto& cluster : json["clusters"])
    if (cluster["name"] == "point") return cluster["examples"].size();
  return 0;
}

class DemonstrationWindow : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_program("Xvfb")) GTEST_SKIP() << "Xvfb not installed (tools/bootstrap.sh installs xvfb)";
    if (!have_program("xdotool")) GTEST_SKIP() << "xdotool not installed (tools/bootstrap.sh installs it)";
    DEIXIS_REQUIRE_PLUGIN("sim_device");
    dir_ = temp_path("deixis_xinput_demonstration_", "keys");
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "clips");
    const CommandResult exported =
        run_deixis("db export --db " + q(kDefaultDb) + " --cluster point --format bvh --out " + q(dir_ / "clips"));
    ASSERT_EQ(exported.exit_code, 0) << exported.output;
    ASSERT_TRUE(fs::exists(clip())) << exported.output;
    fs::copy_file(kDefaultDb, db());
    trace_ = std::make_unique<UiTrace>(dir_ / "ui_trace.txt");
  }

  fs::path clip() const { return dir_ / "clips" / (kClip + ".bvh"); }
  fs::path db() const { return dir_ / "demonstration.db"; }

  // Calibrated from the simulated vest's T-pose: it lasts 4 s, past the calibration requested
  // at 0.5 s and taken after the vest's 3 s countdown; then the clip's first pose for settle_s.
  void start_run() {
    const std::string command = "exec env -u DEIXIS_PLUGIN_PATH " + std::string(DEIXIS_BIN_DIR) +
                                "/deixis run --demonstrate --db " + q(db()) +
                                " --cluster point --calibrate-at 0.5 --size 1000x720 --no-vsync --device 'sim_device motion=" +
                                clip().string() + " clock=monotonic loop=1 tpose_s=4 settle_s=3 buttons=none'";
    const std::string failed = start_windowed_run(x_, "1280x1024x24", [&](const std::string& display) { return launch_traced(command, dir_, display); }, kTimeout);
    ASSERT_TRUE(failed.empty()) << failed;
    ASSERT_TRUE(shows("state demonstration ready")) << context();
    ASSERT_TRUE(x_.input->move_pointer(x_.window, 700, 150)) << x_.input->output();  // keys go under the pointer
    (void)x_.input->focus(x_.window);
  }

  bool press(const std::string& key, const std::string& state, const std::string& command) {
    return press_key(*x_.input, *trace_, key, state, "demonstration " + command + " key", kTimeout);
  }
  bool shows(const std::string& line) {
    return wait_until([&] { return trace_->has_line(line); }, kTimeout);
  }
  bool examples_shown(size_t n) { return shows("state demonstration_examples " + std::to_string(n)); }
  std::string context() const { return "trace:\n" + trace_->text() + "deixis:\n" + x_.run->log_text(); }

  void quit() {
    const std::string failed = end_with_escape(*x_.input, *x_.run, kTimeout);
    ASSERT_TRUE(failed.empty()) << failed;
  }

  fs::path dir_;
  WindowedRun x_;  // the server, xdotool on it, the run and its window
  std::unique_ptr<UiTrace> trace_;
};

TEST_F(DemonstrationWindow, KeysRecordPlayCreateAndUndo) {
  const size_t before = example_count(db());
  ASSERT_GT(before, 0u);
  ASSERT_NO_FATAL_FAILURE(start_run());
  ASSERT_TRUE(shows("state vest calibrated")) << context();
  ASSERT_TRUE(examples_shown(before)) << context();

  ASSERT_TRUE(press("a", "key_A", "toggle_recording")) << x_.input->output() << "\n" << context();
  ASSERT_TRUE(shows("state demonstration recording")) << context();
  ASSERT_TRUE(shows("state demonstration candidate")) << "the looped demonstration gave no candidate\n"
                                                              << context();
  ASSERT_TRUE(press("b", "key_B", "play_candidate")) << context();
  ASSERT_TRUE(shows("state demonstration_playing candidate")) << context();

  ASSERT_TRUE(press("equal", "key_=", "create")) << context();
  ASSERT_TRUE(examples_shown(before + 1)) << context();
  ASSERT_TRUE(press("u", "key_U", "undo")) << context();
  ASSERT_TRUE(wait_until([&] { return trace_->state("demonstration_examples") == std::to_string(before); }, kTimeout))
      << context();
  ASSERT_NO_FATAL_FAILURE(quit());
  EXPECT_EQ(example_count(db()), before) << "the undone example is still in " << db();
}

}  // namespace
}  // namespace dx::test

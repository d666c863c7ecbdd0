// `deixis run` in a real GLFW window under Xvfb, driven by real X input events (xdotool, XTEST):
// the R key and the Record button record the streaming devices, the C key and the Calibrate
// button start the vest's countdown and then calibrate it. Widget positions and the UI's
// reactions come from the panels' debug trace (DEIXIS_UI_TRACE); outcomes from the files the run
// writes: the recording, `deixis recording info --json`, and the --report JSON.
#include <gtest/gtest.h>

#include <cstdlib>

#include <cctype>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/command.hpp"
#include "support/plugins.hpp"
#include "x_session.hpp"

namespace dx::test {
namespace {

namespace fs = std::filesystem;

// Generous: lavapipe under Xvfb on a loaded 2-core machine can take seconds per step.
constexpr Seconds kTimeout{60};
const std::string kMotion = std::string(DEIXIS_SOURCE_DIR) + "/tests/vest_sim/data/wave.bvh";
const std::vector<std::string> kVestSites = {"spine", "head", "right_upper_arm", "right_forearm", "right_hand"};

// .dxrec files in `dir`, and their bytes on disk with SQLite's write-ahead log.
std::vector<fs::path> recordings(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".dxrec") out.push_back(e.path());
  return out;
}

uintmax_t bytes_on_disk(const fs::path& recording) {
  std::error_code ec;
  uintmax_t total = 0;
  for (const fs::path& p : {recording, fs::path(recording.string() + "-wal")}) {
    const uintmax_t size = fs::file_size(p, ec);
    if (!ec) total += size;
  }
  return total;
}

class WindowInput : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_program("Xvfb")) GTEST_SKIP() << "Xvfb not installed (tools/bootstrap.sh installs xvfb)";
    if (!have_program("xdotool")) GTEST_SKIP() << "xdotool not installed (tools/bootstrap.sh installs it)";
    DEIXIS_REQUIRE_PLUGIN("sim_device");
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = temp_path("deixis_xinput_test_", name);
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "recordings");
    trace_ = std::make_unique<UiTrace>(dir_ / "ui_trace.txt");
  }

  // Starts the run and waits until its window is up and both buttons have been drawn.
  void start_run() {
    const std::string command = "exec env -u DEIXIS_PLUGIN_PATH " + std::string(DEIXIS_BIN_DIR) +
                                "/deixis run --size 1000x720 --no-vsync --record-dir " + (dir_ / "recordings").string() +
                                " --report " + report_path().string() + " --device 'sim_device motion=" + kMotion +
                                " clock=monotonic'";
    const std::string failed = start_windowed_run(x_, "1280x1024x24", [&](const std::string& display) { return launch_traced(command, dir_, display); }, kTimeout);
    ASSERT_TRUE(failed.empty()) << failed;
    ASSERT_TRUE(wait_until([&] { return trace_->rect("record_button") && trace_->rect("calibrate_button"); }, kTimeout))
        << "the panels never drew their buttons\ntrace:\n" << trace_->text() << x_.run->log_text();
    // Keys go to the window under the pointer (no window manager): put it on the 3D view.
    ASSERT_TRUE(x_.input->move_pointer(x_.window, 700, 150)) << x_.input->output();
    (void)x_.input->focus(x_.window);
  }

  // `key` (a lower-case letter's X keysym) until the UI logs `event` (x_session.hpp).
  bool press(const std::string& key, const std::string& event) {
    const std::string state = "key_" + std::string(1, char(std::toupper(static_cast<unsigned char>(key[0]))));
    return press_key(*x_.input, *trace_, key, state, event, kTimeout);
  }

  // Clicks the centre of widget `name`'s latest rectangle and waits until the UI logs `event`.
  bool click(const std::string& name, const std::string& event) {
    const size_t before = trace_->count("event " + event);
    const auto rect = trace_->rect(name);
    if (!rect || !x_.input->click(x_.window, rect->centre_x(), rect->centre_y())) return false;
    return wait_until([&] { return trace_->count("event " + event) > before; }, kTimeout);
  }

  bool trace_shows(const std::string& line) {
    return wait_until([&] { return trace_->has_line(line); }, kTimeout);
  }

  // Escape closes the window; the run writes its report and exits 0.
  void quit() {
    const std::string failed = end_with_escape(*x_.input, *x_.run, kTimeout);
    ASSERT_TRUE(failed.empty()) << failed;
  }

  // After the first R or Record: one recording appears and keeps growing while devices stream.
  fs::path expect_recording_grows() {
    std::vector<fs::path> files;
    EXPECT_TRUE(wait_until([&] { return !(files = recordings(dir_ / "recordings")).empty(); }, kTimeout))
        << "no .dxrec in " << (dir_ / "recordings") << "\n" << x_.run->log_text();
    if (files.empty()) return {};
    EXPECT_EQ(files.size(), 1u);
    const uintmax_t first = bytes_on_disk(files[0]);
    EXPECT_TRUE(wait_until([&] { return bytes_on_disk(files[0]) > first; }, kTimeout))
        << files[0] << " stayed at " << first << " bytes";
    return files[0];
  }

  // `deixis recording info --json` of a stopped recording: the sim_device with samples on
  // every vest channel.
  void expect_recording_has_samples(const fs::path& recording) {
    const CommandResult info = run_deixis("recording info --json " + recording.string());
    ASSERT_EQ(info.exit_code, 0) << info.output;
    const auto json = nlohmann::json::parse(info.output, nullptr, false);
    ASSERT_FALSE(json.is_discarded()) << info.output;
    ASSERT_EQ(json["devices"].size(), 1u) << info.output;
    EXPECT_EQ(json["devices"][0]["name"], "sim_device");
    EXPECT_GT(json["duration_s"].get<double>(), 0.0) << info.output;
    for (const std::string& site : kVestSites) {
      bool found = false;
      for (const auto& channel : json["devices"][0]["channels"]) {
        if (channel["name"] != site) continue;
        found = true;
        EXPECT_GT(channel["samples"].get<uint64_t>(), 0u) << site << " in " << info.output;
      }
      EXPECT_TRUE(found) << "no channel " << site << " in " << info.output;
    }
  }

  nlohmann::json report() const {
    return nlohmann::json::parse(std::ifstream(report_path()), nullptr, false);
  }
  fs::path report_path() const { return dir_ / "report.json"; }
  std::string context() const { return "trace:\n" + trace_->text() + "deixis:\n" + x_.run->log_text(); }

  fs::path dir_;
  WindowedRun x_;  // the server, xdotool on it, the run and its window
  std::unique_ptr<UiTrace> trace_;
};

// R starts and stops a recording; C counts down and calibrates; Escape ends the run.
TEST_F(WindowInput, KeysRecordAndCalibrate) {
  ASSERT_NO_FATAL_FAILURE(start_run());
  ASSERT_TRUE(press("r", "record start key")) << x_.input->output() << "\n" << context();
  const fs::path recording = expect_recording_grows();
  ASSERT_TRUE(press("r", "record stop key")) << context();
  ASSERT_FALSE(recording.empty());
  expect_recording_has_samples(recording);

  ASSERT_TRUE(trace_->has_line("state vest uncalibrated")) << context();
  ASSERT_TRUE(press("c", "calibrate key")) << context();
  ASSERT_TRUE(trace_shows("state vest countdown")) << context();
  ASSERT_TRUE(trace_shows("state vest calibrated")) << context();
  ASSERT_NO_FATAL_FAILURE(quit());

  const nlohmann::json json = report();
  ASSERT_FALSE(json.is_discarded()) << context();
  EXPECT_EQ(json["vest"]["state"], "calibrated") << json.dump();
  EXPECT_NE(json["vest"]["message"].get<std::string>().find("calibrated 5 sites"), std::string::npos) << json.dump();
  ASSERT_EQ(json["devices"].size(), 1u);
  EXPECT_EQ(json["devices"][0]["status"], "streaming") << json.dump();
  EXPECT_EQ(recordings(dir_ / "recordings").size(), 1u) << "a second R press started another recording";
}

// The Record button (then Stop recording, in the same place) and the Calibrate button, clicked
// at the rectangles the panels report; a run ended during the countdown reports it.
TEST_F(WindowInput, ButtonsRecordAndCalibrate) {
  ASSERT_NO_FATAL_FAILURE(start_run());
  ASSERT_TRUE(click("record_button", "record start button")) << x_.input->output() << "\n" << context();
  const fs::path recording = expect_recording_grows();
  ASSERT_TRUE(click("record_button", "record stop button")) << x_.input->output() << "\n" << context();
  ASSERT_FALSE(recording.empty());
  expect_recording_has_samples(recording);

  ASSERT_TRUE(click("calibrate_button", "calibrate button")) << x_.input->output() << "\n" << context();
  ASSERT_TRUE(trace_shows("state vest countdown")) << context();
  // At most a tenth of a second of scenario time passes per frame, so the 3 s countdown is still
  // running when the next frame sees Escape.
  ASSERT_NO_FATAL_FAILURE(quit());
  const nlohmann::json json = report();
  ASSERT_FALSE(json.is_discarded()) << context();
  EXPECT_EQ(json["vest"]["state"], "countdown") << json.dump();
  EXPECT_FALSE(trace_->has_line("state vest calibrated")) << context();
}

}  // namespace
}  // namespace dx::test

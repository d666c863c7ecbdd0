// The editor in a real window under Xvfb, driven by real X input events (xdotool, XTEST), as
// issue 12 asks: click an object, drag its X arrow, undo, redo, save with Ctrl+S; the saved file
// has the moved position and nothing else changed, and the last frame shows the handles.
// Where to click comes from the test's own projection of the scenario's camera (the editor's
// ViewProjection) and from the editor's debug trace (DEIXIS_UI_TRACE: handle positions, the
// selection, the drag); outcomes from the file the editor saved and the --screenshot it wrote.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "deixis/asset/scenario.hpp"
#include "deixis/editor/gizmo.hpp"
#include "deixis/render/image.hpp"
#include "support/command.hpp"
#include "x_session.hpp"

namespace dx::test {
namespace {

namespace fs = std::filesystem;

constexpr Seconds kTimeout{60};  // lavapipe under Xvfb on a loaded 2-core machine: seconds per step
constexpr int kWidth = 1280, kHeight = 960;  // the default panels leave the middle of the room free
const char* const kObject = "fire_extinguisher";  // clear of every panel at this size

glm::vec2 parse_point(const std::string& text) {
  glm::vec2 p(-1.0f);
  std::istringstream(text) >> p.x >> p.y;
  return p;
}

glm::vec3 parse_vec3(const std::string& text) {
  glm::vec3 v(NAN);
  std::istringstream(text) >> v.x >> v.y >> v.z;
  return v;
}

// Pixels within `radius` of `centre` whose colour is dominated by channel `channel` (0 R, 1 G, 2 B).
int dominated_pixels(const render::RgbaImage& image, glm::vec2 centre, int radius, int channel) {
  int count = 0;
  for (int y = int(centre.y) - radius; y <= int(centre.y) + radius; ++y)
    for (int x = int(centre.x) - radius; x <= int(centre.x) + radius; ++x) {
      if (x < 0 || y < 0 || x >= int(image.width) || y >= int(image.height)) continue;
      const uint8_t* p = &image.pixels[(size_t(y) * image.width + size_t(x)) * 4];
      const int c = p[channel], o1 = p[(channel + 1) % 3], o2 = p[(channel + 2) % 3];
      count += c > 120 && c > o1 + 60 && c > o2 + 60;
    }
  return count;
}

class EditorWindow : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_program("Xvfb")) GTEST_SKIP() << "Xvfb not installed (tools/bootstrap.sh installs xvfb)";
    if (!have_program("xdotool")) GTEST_SKIP() << "xdotool not installed (tools/bootstrap.sh installs it)";
    dir_ = temp_path("deixis_editor_window_", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A copy of the default room; the trainer named by its absolute path (Deixis's own content).
    auto room = load_scenario(std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json");
    ASSERT_TRUE(room) << room.error().message;
    room->character.model = fs::canonical(fs::path(DEIXIS_SOURCE_DIR) / "content/characters/trainer.glb").string();
    ASSERT_TRUE(save_scenario(file().string(), *room));
    auto copy = load_scenario(file().string());
    ASSERT_TRUE(copy) << copy.error().message;
    original_ = *copy;
    ASSERT_NO_FATAL_FAILURE(start_xvfb());
    trace_ = std::make_unique<UiTrace>(dir_ / "ui_trace.txt");
  }

  void start_xvfb() {
    std::string error;
    xvfb_.reset();
    xvfb_ = Xvfb::start("1600x1200x24", error);
    ASSERT_TRUE(xvfb_) << error;
    input_ = std::make_unique<XInput>(xvfb_->display());
  }

  fs::path file() const { return dir_ / "room.json"; }
  fs::path screenshot() const { return dir_ / "last_frame.png"; }
  std::string context() const { return "trace:\n" + trace_->text() + "deixis:\n" + (deixis_ ? deixis_->log_text() : ""); }

  // Starts the editor and waits for its window. When deixis finds no X server on the display
  // Xvfb reported (seen once with other test runs starting servers at the same moment: the
  // number was taken or dropped), a fresh server is started, up to three times.
  void start_editor() {
    for (int attempt = 0; attempt < 3 && window_.empty(); ++attempt) {
      if (attempt > 0) ASSERT_NO_FATAL_FAILURE(start_xvfb());
      launch();
      wait_until([&] { return !deixis_->running() || !(window_ = input_->find_window("Deixis", Seconds(0.2)).value_or("")).empty(); },
                 kTimeout);
      if (window_.empty()) std::fprintf(stderr, "attempt %d: no window on %s:\n%s", attempt + 1, xvfb_->display().c_str(),
                                        deixis_->log_text().c_str());
    }
    ASSERT_FALSE(window_.empty()) << "no Deixis window on " << xvfb_->display() << "\n" << context();
    ASSERT_TRUE(shows("edit_selection", "none")) << "the editor never drew\n" << context();
  }

  void launch() {
    const std::string command = "exec env -u DEIXIS_PLUGIN_PATH " + std::string(DEIXIS_BIN_DIR) + "/deixis run --edit --scenario " +
                                file().string() + " --size " + std::to_string(kWidth) + "x" + std::to_string(kHeight) +
                                " --no-vsync --no-msaa --screenshot " + screenshot().string();
    deixis_ = std::make_unique<ChildProcess>(
        command, dir_ / "deixis.log",
        std::vector<std::string>{"DISPLAY=" + xvfb_->display(), "DEIXIS_UI_TRACE=" + (dir_ / "ui_trace.txt").string()});
  }

  bool shows(const std::string& state, const std::string& value) {
    return wait_until([&] { return trace_->state(state) == value; }, kTimeout);
  }
  bool logged(const std::string& event) {
    return wait_until([&] { return trace_->has_line("event " + event); }, kTimeout);
  }
  bool xdotool(const std::string& args) {
    return run_command("DISPLAY=" + xvfb_->display() + " xdotool " + args).exit_code == 0;
  }

  // Ctrl + `key` held until the trace logs `event`, then released until the editor saw the
  // release (ImGui samples keys once a frame; a lost release is sent again, as tests/xinput does).
  bool ctrl_press(char key, const std::string& event) {
    const std::string combo = std::string("ctrl+") + key;
    const size_t before = trace_->count("event " + event);
    if (!input_->key_down(combo)) return false;
    const bool seen = wait_until([&] { return trace_->count("event " + event) > before; }, kTimeout);
    bool released = false;
    const std::string state = std::string("key_") + char(std::toupper(key));
    for (int attempt = 0; attempt < 3 && !released; ++attempt) {
      input_->key_up(combo);
      released = wait_until([&] { return trace_->state(state) == "up"; }, kTimeout / 3);
    }
    return seen && released;
  }

  // Clicks the object's centre where the scenario's default camera shows it (the test's own
  // projection) and waits until the editor selected it.
  void select_by_click(const ScenarioObject& object) {
    const ScenarioCamera* camera = original_.camera("default");
    ASSERT_NE(camera, nullptr);
    render::Camera view_camera;
    view_camera.position = camera->position;
    view_camera.target = camera->target;
    view_camera.fov_y_deg = camera->fov_deg;
    const auto view = editor::ViewProjection::of(view_camera, {float(kWidth), float(kHeight)});
    const std::optional<glm::vec2> at = view.to_screen(object.transform.position);
    ASSERT_TRUE(at);
    ASSERT_TRUE(input_->click(window_, int(at->x), int(at->y))) << input_->output();
    ASSERT_TRUE(shows("edit_selection", object.name)) << "clicked at " << at->x << "," << at->y << "\n" << context();
  }

  // Presses on the X arrow, moves right in steps (each seen by a frame), releases.
  void drag_x_arrow(float pixels) {
    ASSERT_TRUE(wait_until([&] { return !trace_->state("handle_move_x").empty(); }, kTimeout)) << context();
    const glm::vec2 grab = parse_point(trace_->state("handle_move_x"));
    ASSERT_TRUE(input_->move_pointer(window_, int(grab.x), int(grab.y))) << input_->output();
    ASSERT_TRUE(shows("edit_hover", "move_x")) << "the pointer at " << grab.x << "," << grab.y << "\n" << context();
    ASSERT_TRUE(xdotool("mousedown 1"));
    ASSERT_TRUE(shows("edit_drag", "move_x")) << context();
    const std::string start = trace_->state("edit_position");
    for (int step = 1; step <= 4; ++step) {
      const std::string before = trace_->state("edit_position");
      ASSERT_TRUE(input_->move_pointer(window_, int(grab.x + pixels * float(step) / 4.0f), int(grab.y)));
      ASSERT_TRUE(wait_until([&] { return trace_->state("edit_position") != before; }, kTimeout)) << context();
    }
    ASSERT_TRUE(xdotool("mouseup 1"));
    ASSERT_TRUE(logged("edit drag end move_x")) << context();
    ASSERT_TRUE(shows("edit_drag", "none")) << context();
  }

  Scenario original_;
  fs::path dir_;
  std::unique_ptr<Xvfb> xvfb_;
  std::unique_ptr<XInput> input_;
  std::unique_ptr<UiTrace> trace_;
  std::unique_ptr<ChildProcess> deixis_;
  std::string window_;
};

TEST_F(EditorWindow, ClickDragUndoRedoSaveMovesOnlyThatObject) {
  ASSERT_NO_FATAL_FAILURE(start_editor());
  const ScenarioObject* object = original_.object(kObject);
  ASSERT_NE(object, nullptr);
  ASSERT_NO_FATAL_FAILURE(select_by_click(*object));

  const glm::vec3 start = parse_vec3(trace_->state("edit_position"));
  EXPECT_EQ(start, object->transform.position);
  ASSERT_NO_FATAL_FAILURE(drag_x_arrow(100.0f));
  const std::string moved_text = trace_->state("edit_position");
  const glm::vec3 moved = parse_vec3(moved_text);
  EXPECT_GT(moved.x, start.x + 0.1f) << "100 pixels to the right move it along +X";
  EXPECT_FLOAT_EQ(moved.y, start.y);
  EXPECT_FLOAT_EQ(moved.z, start.z);
  EXPECT_EQ(trace_->state("edit_dirty"), "yes");

  ASSERT_TRUE(ctrl_press('z', "edit undo key done")) << context();
  EXPECT_EQ(parse_vec3(trace_->state("edit_position")), start) << context();
  EXPECT_EQ(trace_->state("edit_dirty"), "no");
  ASSERT_TRUE(ctrl_press('y', "edit redo key done")) << context();
  EXPECT_EQ(trace_->state("edit_position"), moved_text);
  ASSERT_TRUE(ctrl_press('s', "edit save key done")) << context();
  ASSERT_TRUE(shows("edit_dirty", "no")) << context();

  // Escape: nothing unsaved, so the editor closes at once and writes the last frame.
  ASSERT_TRUE(input_->key_down("Escape"));
  const std::optional<int> status = deixis_->wait_exit(kTimeout);
  input_->key_up("Escape");
  ASSERT_TRUE(status.has_value()) << "Escape did not end the run\n" << context();
  ASSERT_EQ(*status, 0) << context();

  auto saved = load_scenario(file().string());
  ASSERT_TRUE(saved) << saved.error().message;
  ScenarioObject* saved_object = nullptr;
  for (ScenarioObject& o : saved->objects)
    if (o.name == kObject) saved_object = &o;
  ASSERT_NE(saved_object, nullptr);
  EXPECT_NEAR(saved_object->transform.position.x, moved.x, 1e-4f);
  EXPECT_EQ(saved_object->transform.position.y, start.y);
  EXPECT_EQ(saved_object->transform.position.z, start.z);
  saved_object->transform.position = object->transform.position;
  EXPECT_EQ(*saved, original_) << "a field other than the crate's position changed";

  // The last frame shows the three arrows where the trace last put them.
  auto image = render::read_png(screenshot().string());
  ASSERT_TRUE(image) << image.error().message;
  for (int axis = 0; axis < 3; ++axis) {
    const char* name[] = {"handle_move_x", "handle_move_y", "handle_move_z"};
    const glm::vec2 grab = parse_point(trace_->state(name[axis]));
    EXPECT_GE(dominated_pixels(*image, grab, 3, axis), 4) << name[axis] << " at " << grab.x << "," << grab.y;
  }
}

// Escape with an unsaved move opens the prompt instead of closing; Quit without saving leaves
// the file's bytes as they were.
TEST_F(EditorWindow, EscapeWithUnsavedChangesAsksFirst) {
  ASSERT_NO_FATAL_FAILURE(start_editor());
  const std::string bytes_before = run_command("cat " + file().string()).output;
  const ScenarioObject* object = original_.object(kObject);
  ASSERT_NE(object, nullptr);
  ASSERT_NO_FATAL_FAILURE(select_by_click(*object));
  ASSERT_NO_FATAL_FAILURE(drag_x_arrow(60.0f));
  ASSERT_EQ(trace_->state("edit_dirty"), "yes");
  ASSERT_TRUE(input_->key_down("Escape"));
  const bool asked = shows("edit_prompt", "open");
  input_->key_up("Escape");
  ASSERT_TRUE(asked) << context();
  ASSERT_TRUE(deixis_->running()) << "closed with unsaved changes\n" << context();
  ASSERT_TRUE(wait_until([&] { return trace_->rect("edit_quit_button").has_value(); }, kTimeout)) << context();
  const auto quit = *trace_->rect("edit_quit_button");
  ASSERT_TRUE(input_->click(window_, quit.centre_x(), quit.centre_y())) << input_->output();
  const std::optional<int> status = deixis_->wait_exit(kTimeout);
  ASSERT_TRUE(status.has_value()) << "Quit without saving did not end the run\n" << context();
  EXPECT_EQ(*status, 0) << context();
  EXPECT_EQ(run_command("cat " + file().string()).output, bytes_before) << "the file was written";
}

// A file the strict loader refuses is not opened: exit 1, the file and the JSON path named (the
// window had attached: this once crashed at exit). Without a window --edit is refused.
TEST_F(EditorWindow, ALoaderErrorNamesTheJsonPathAndExits1) {
  const fs::path bad = dir_ / "bad.json";
  { std::ofstream(bad) << R"({"name": "x", "cameras": [], "objects": [{"name": 3}]})"; }
  const CommandResult refused = run_command("DISPLAY=" + xvfb_->display() + " " + DEIXIS_BIN_DIR + "/deixis run --edit --scenario " +
                                            bad.string() + " --frames 2");
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find(bad.string() + ": /character: missing"), std::string::npos) << refused.output;
  const CommandResult offscreen = run_command(std::string(DEIXIS_BIN_DIR) + "/deixis run --edit --offscreen --frames 1 --frames-dir - --scenario " +
                                              file().string());
  EXPECT_EQ(offscreen.exit_code, 1) << offscreen.output;
  EXPECT_NE(offscreen.output.find("--edit needs a window"), std::string::npos) << offscreen.output;
}

}  // namespace
}  // namespace dx::test

// The editor in a real window under Xvfb, driven by real X input events (xdotool, XTEST), as
// issue 12 asks: click an object, drag its X arrow, undo, redo, save with Ctrl+S; the saved file
// has the moved position and nothing else changed, and the last frame shows the handles; drag a
// tilted object's X ring; the unsaved-changes prompt's three answers; the coverage feedback for
// a selected object out of reach; the trainer's arm limits reset to the humanoid table.
// Where to click comes from the test's own projection of the scenario's camera (the editor's
// ViewProjection) and from the editor's debug trace (DEIXIS_UI_TRACE: handle positions, the
// selection, the drag); outcomes from the file the editor saved and the --screenshot it wrote.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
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
constexpr const char* kScreen = "1600x1200x24";  // the Xvfb screen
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

// The object named `name` in `scenario`, to change it (nullptr when there is none).
ScenarioObject* object_named(Scenario& scenario, const std::string& name) {
  for (ScenarioObject& o : scenario.objects)
    if (o.name == name) return &o;
  return nullptr;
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
    ASSERT_NO_FATAL_FAILURE(write_room(*room));
    ASSERT_NO_FATAL_FAILURE(start_xvfb());
    trace_ = std::make_unique<UiTrace>(dir_ / "ui_trace.txt");
  }

  // Saves `room` as the file the editor opens, and keeps what the loader reads back of it.
  void write_room(const Scenario& room) {
    const auto saved = save_scenario(file().string(), room);
    ASSERT_TRUE(saved) << saved.message();
    auto copy = load_scenario(file().string());
    ASSERT_TRUE(copy) << copy.error().message;
    original_ = *copy;
  }

  void start_xvfb() {
    std::string error;
    xvfb_.reset();
    xvfb_ = Xvfb::start(kScreen, error);
    ASSERT_TRUE(xvfb_) << error;
    input_ = std::make_unique<XInput>(xvfb_->display());
  }

  fs::path file() const { return dir_ / "room.json"; }
  fs::path screenshot() const { return dir_ / "last_frame.png"; }
  fs::path report() const { return dir_ / "report.json"; }  // run --report: what the trainer pointed at last
  std::string context() const { return "trace:\n" + trace_->text() + "deixis:\n" + (deixis_ ? deixis_->log_text() : ""); }

  // Starts the editor and waits for its window (a fresh server when the first run found none:
  // start_windowed_run); `selection`: what the editor selects first (--select names it).
  void start_editor(const std::string& selection = "none") {
    WindowedRun session{std::move(xvfb_), std::move(input_), nullptr, ""};
    const std::string failed = start_windowed_run(session, kScreen, [&](const std::string& display) { return launch(display); },
                                                  kTimeout);
    xvfb_ = std::move(session.xvfb);
    input_ = std::move(session.input);
    deixis_ = std::move(session.run);
    window_ = session.window;
    ASSERT_TRUE(failed.empty()) << failed;
    ASSERT_TRUE(shows("edit_selection", selection)) << "the editor never drew with " << selection << " selected\n" << context();
  }

  std::unique_ptr<ChildProcess> launch(const std::string& display) const {
    const std::string command = "exec env -u DEIXIS_PLUGIN_PATH " + std::string(DEIXIS_BIN_DIR) + "/deixis run --edit --scenario " +
                                file().string() + " --size " + std::to_string(kWidth) + "x" + std::to_string(kHeight) +
                                " --no-vsync --no-msaa --screenshot " + screenshot().string() + " --report " + report().string() +
                                extra_args_;
    return launch_traced(command, dir_, display);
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

  // The window's view before any orbit: the scenario's default camera.
  editor::ViewProjection default_view() const {
    const ScenarioCamera* camera = original_.camera("default");
    EXPECT_NE(camera, nullptr);
    render::Camera view_camera;
    if (camera) {
      view_camera.position = camera->position;
      view_camera.target = camera->target;
      view_camera.fov_y_deg = camera->fov_deg;
    }
    return editor::ViewProjection::of(view_camera, {float(kWidth), float(kHeight)});
  }

  // Clicks the object's centre where the scenario's default camera shows it (the test's own
  // projection) and waits until the editor selected it.
  void select_by_click(const ScenarioObject& object) {
    const std::optional<glm::vec2> at = default_view().to_screen(object.transform.position);
    ASSERT_TRUE(at);
    ASSERT_TRUE(input_->click(window_, int(at->x), int(at->y))) << input_->output();
    ASSERT_TRUE(shows("edit_selection", object.name)) << "clicked at " << at->x << "," << at->y << "\n" << context();
  }

  // Presses on handle `handle` at `path[0]`, moves through the rest of `path` (each step seen by
  // a frame as a change of the traced state `changes`, whose values go to `seen`), releases.
  void drag_handle(const std::string& handle, const std::vector<glm::vec2>& path, const std::string& changes,
                   std::vector<std::string>* seen = nullptr) {
    const glm::vec2 grab = path.front();
    ASSERT_TRUE(input_->move_pointer(window_, int(std::lround(grab.x)), int(std::lround(grab.y)))) << input_->output();
    ASSERT_TRUE(shows("edit_hover", handle)) << "the pointer at " << grab.x << "," << grab.y << "\n" << context();
    ASSERT_TRUE(xdotool("mousedown 1"));
    ASSERT_TRUE(shows("edit_drag", handle)) << context();
    for (size_t step = 1; step < path.size(); ++step) {
      const std::string before = trace_->state(changes);
      ASSERT_TRUE(input_->move_pointer(window_, int(std::lround(path[step].x)), int(std::lround(path[step].y))));
      ASSERT_TRUE(wait_until([&] { return trace_->state(changes) != before; }, kTimeout)) << context();
      if (seen) seen->push_back(trace_->state(changes));
    }
    ASSERT_TRUE(xdotool("mouseup 1"));
    ASSERT_TRUE(logged("edit drag end " + handle)) << context();
    ASSERT_TRUE(shows("edit_drag", "none")) << context();
  }

  // Presses on the X arrow, moves right in 4 steps, releases.
  void drag_x_arrow(float pixels) {
    ASSERT_TRUE(wait_until([&] { return !trace_->state("handle_move_x").empty(); }, kTimeout)) << context();
    const glm::vec2 grab = parse_point(trace_->state("handle_move_x"));
    std::vector<glm::vec2> path;
    for (int step = 0; step <= 4; ++step) path.push_back(grab + glm::vec2(pixels * float(step) / 4.0f, 0.0f));
    drag_handle("move_x", path, "edit_position");
  }

  // Selects kObject, moves it 60 pixels along X, presses Escape: the prompt opens and the run
  // goes on. `moved`: the position the trace shows after the move.
  void open_prompt_after_a_move(std::string& moved) {
    ASSERT_NO_FATAL_FAILURE(start_editor());
    const ScenarioObject* object = original_.object(kObject);
    ASSERT_NE(object, nullptr);
    ASSERT_NO_FATAL_FAILURE(select_by_click(*object));
    ASSERT_NO_FATAL_FAILURE(drag_x_arrow(60.0f));
    ASSERT_EQ(trace_->state("edit_dirty"), "yes");
    moved = trace_->state("edit_position");
    ASSERT_TRUE(input_->key_down("Escape"));
    const bool asked = shows("edit_prompt", "open");
    input_->key_up("Escape");
    ASSERT_TRUE(asked) << context();
    ASSERT_TRUE(deixis_->running()) << "closed with unsaved changes\n" << context();
  }

  // Clicks the traced button `name` (the prompt's) once it is drawn.
  void click_button(const std::string& name) {
    ASSERT_TRUE(wait_until([&] { return trace_->rect(name).has_value(); }, kTimeout)) << context();
    const auto button = *trace_->rect(name);
    ASSERT_TRUE(input_->click(window_, button.centre_x(), button.centre_y())) << input_->output();
  }

  std::optional<int> exit_status() { return deixis_->wait_exit(kTimeout); }

  Scenario original_;
  fs::path dir_;
  std::unique_ptr<Xvfb> xvfb_;
  std::unique_ptr<XInput> input_;
  std::unique_ptr<UiTrace> trace_;
  std::unique_ptr<ChildProcess> deixis_;
  std::string window_;
  std::string extra_args_;  // appended to the run command line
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
  ScenarioObject* saved_object = object_named(*saved, kObject);
  ASSERT_NE(saved_object, nullptr);
  EXPECT_NEAR(saved_object->transform.position.x, moved.x, 1e-4f);
  EXPECT_EQ(saved_object->transform.position.y, start.y);
  EXPECT_EQ(saved_object->transform.position.z, start.z);
  const glm::vec3 moved_anchor = saved_object->anchor_world();
  saved_object->transform.position = object->transform.position;
  EXPECT_EQ(*saved, original_) << "a field other than the crate's position changed";

  // Selected in the editor, the extinguisher was pointed at, again after the move: the last
  // solve aimed at its moved anchor (the Pointing panel shows the same status and reason).
  std::ifstream report_file(report());
  const nlohmann::json run_report = nlohmann::json::parse(report_file, nullptr, false);
  ASSERT_TRUE(run_report.is_object()) << "no report at " << report();
  const nlohmann::json& pointing = run_report;  // the pointing result is the report's top level
  EXPECT_EQ(pointing.value("target", ""), kObject) << pointing.dump();
  const std::vector<float> aimed = pointing.value("target_world", std::vector<float>{});
  ASSERT_EQ(aimed.size(), 3u) << pointing.dump();
  EXPECT_LT(glm::length(glm::vec3(aimed[0], aimed[1], aimed[2]) - moved_anchor), 1e-3f) << pointing.dump();
  EXPECT_NE(pointing.value("status", ""), "none") << pointing.dump();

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
  const std::string bytes_before = run_command("cat " + file().string()).output;
  std::string moved;
  ASSERT_NO_FATAL_FAILURE(open_prompt_after_a_move(moved));
  ASSERT_NO_FATAL_FAILURE(click_button("edit_quit_button"));
  const std::optional<int> status = exit_status();
  ASSERT_TRUE(status.has_value()) << "Quit without saving did not end the run\n" << context();
  EXPECT_EQ(*status, 0) << context();
  EXPECT_EQ(run_command("cat " + file().string()).output, bytes_before) << "the file was written";
}

// Cancel closes the prompt and keeps the run and the edit: the move is still there to undo, and
// then Escape closes at once (nothing unsaved).
TEST_F(EditorWindow, CancelInThePromptKeepsEditing) {
  const std::string bytes_before = run_command("cat " + file().string()).output;
  std::string moved;
  ASSERT_NO_FATAL_FAILURE(open_prompt_after_a_move(moved));
  ASSERT_NO_FATAL_FAILURE(click_button("edit_cancel_button"));
  ASSERT_TRUE(shows("edit_prompt", "closed")) << context();
  EXPECT_TRUE(deixis_->running()) << "Cancel ended the run\n" << context();
  EXPECT_EQ(trace_->state("edit_dirty"), "yes");
  EXPECT_EQ(trace_->state("edit_position"), moved);
  ASSERT_TRUE(ctrl_press('z', "edit undo key done")) << "the editor no longer takes keys\n" << context();
  EXPECT_EQ(parse_vec3(trace_->state("edit_position")), original_.object(kObject)->transform.position);
  ASSERT_TRUE(shows("edit_dirty", "no")) << context();
  EXPECT_EQ(end_with_escape(*input_, *deixis_, kTimeout), "");
  EXPECT_EQ(run_command("cat " + file().string()).output, bytes_before) << "the file was written";
}

// Save and quit writes the file and exits 0; `deixis scenario list --json` reads the moved
// position from it.
TEST_F(EditorWindow, SaveAndQuitInThePromptWritesTheFile) {
  std::string moved_text;
  ASSERT_NO_FATAL_FAILURE(open_prompt_after_a_move(moved_text));
  ASSERT_NO_FATAL_FAILURE(click_button("edit_save_quit_button"));
  const std::optional<int> status = exit_status();
  ASSERT_TRUE(status.has_value()) << "Save and quit did not end the run\n" << context();
  EXPECT_EQ(*status, 0) << context();
  const CommandResult listed = run_command(std::string(DEIXIS_BIN_DIR) + "/deixis scenario list --json " + file().string());
  ASSERT_EQ(listed.exit_code, 0) << listed.output;
  const nlohmann::json list = nlohmann::json::parse(listed.output, nullptr, false);
  ASSERT_TRUE(list.is_object()) << listed.output;
  const glm::vec3 moved = parse_vec3(moved_text), start = original_.object(kObject)->transform.position;
  EXPECT_GT(moved.x, start.x + 0.05f);
  bool found = false;
  for (const nlohmann::json& o : list.at("objects")) {
    if (o.at("name") != kObject) continue;
    found = true;
    const std::vector<float> p = o.at("position").get<std::vector<float>>();
    ASSERT_EQ(p.size(), 3u);
    EXPECT_NEAR(p[0], moved.x, 1e-4f) << listed.output;
    EXPECT_FLOAT_EQ(p[1], start.y);
    EXPECT_FLOAT_EQ(p[2], start.z);
  }
  EXPECT_TRUE(found) << listed.output;
}

// A tilted object (every Euler angle non-zero): dragging its X ring 30 degrees along the drawn
// ring changes rotation_deg.x by that and nothing else in the saved file.
TEST_F(EditorWindow, DraggingATiltedRingTurnsOnlyItsAngle) {
  Scenario room = original_;
  ScenarioObject* tilted = object_named(room, kObject);
  ASSERT_NE(tilted, nullptr);
  tilted->transform.rotation_deg = {10.0f, 60.0f, 20.0f};
  ASSERT_NO_FATAL_FAILURE(write_room(room));
  ASSERT_NO_FATAL_FAILURE(start_editor());
  const ScenarioObject& object = *original_.object(kObject);
  ASSERT_NO_FATAL_FAILURE(select_by_click(object));
  ASSERT_TRUE(wait_until([&] { return !trace_->state("handle_rotate_x").empty(); }, kTimeout)) << context();

  // The ring as the editor draws it in the default view. The drag starts where the trace says to
  // grab it (on segment i), steps to vertex i + 1, then on through 4 more of the 48 segments.
  const editor::ViewProjection view = default_view();
  const editor::GizmoFrame frame = editor::gizmo_frame(object.transform, view, true, object.anchor_world());
  std::vector<glm::vec2> ring;
  for (const editor::HandleShape& shape : editor::handle_shapes(frame))
    if (shape.handle == editor::Handle::RotateX)
      for (const glm::vec3& p : shape.points) ring.push_back(view.to_screen(p).value_or(glm::vec2(-1e6f)));
  ASSERT_EQ(ring.size(), 49u);
  const glm::vec2 grab = parse_point(trace_->state("handle_rotate_x"));
  const auto off_segment = [&](size_t i) {
    const glm::vec2 a = ring[i], b = ring[i + 1];
    const float t = glm::clamp(glm::dot(grab - a, b - a) / glm::dot(b - a, b - a), 0.0f, 1.0f);
    return glm::length(grab - (a + t * (b - a)));
  };
  size_t segment = 0;
  for (size_t i = 1; i < 48; ++i)
    if (off_segment(i) < off_segment(segment)) segment = i;
  ASSERT_LT(off_segment(segment), 1.5f) << "the traced grab point is off the drawn ring";
  std::vector<glm::vec2> path{grab};
  for (size_t step = 1; step <= 5; ++step) path.push_back(ring[(segment + step) % 48]);
  std::vector<std::string> seen;
  ASSERT_NO_FATAL_FAILURE(drag_handle("rotate_x", path, "edit_rotation", &seen));
  const glm::vec3 first = parse_vec3(seen.front());  // at vertex i + 1
  EXPECT_FLOAT_EQ(first.y, 60.0f);
  EXPECT_FLOAT_EQ(first.z, 20.0f);
  const glm::vec3 turned = parse_vec3(trace_->state("edit_rotation"));
  EXPECT_NEAR(turned.x - first.x, 30.0f, 1.0f) << "4 segments of 7.5 degrees, right-handed about the ring's axis";
  EXPECT_FLOAT_EQ(turned.y, 60.0f);
  EXPECT_FLOAT_EQ(turned.z, 20.0f);
  ASSERT_TRUE(ctrl_press('s', "edit save key done")) << context();
  EXPECT_EQ(end_with_escape(*input_, *deixis_, kTimeout), "");
  auto saved = load_scenario(file().string());
  ASSERT_TRUE(saved) << saved.error().message;
  ScenarioObject* saved_object = object_named(*saved, kObject);
  ASSERT_NE(saved_object, nullptr);
  EXPECT_NEAR(saved_object->transform.rotation_deg.x, turned.x, 1e-3f);
  saved_object->transform.rotation_deg.x = object.transform.rotation_deg.x;
  EXPECT_EQ(*saved, original_) << "a field other than the tilted object's x angle changed";
}

// Place shape, then a click on the floor: a box stands on the clicked point, selected; Ctrl+Z
// takes it away again (nothing unsaved).
TEST_F(EditorWindow, ClickOnTheFloorPlacesAShapeThere) {
  ASSERT_NO_FATAL_FAILURE(start_editor());
  const glm::vec3 spot{1.2f, 0.0f, 1.6f};  // the floor's top, right of the trainer, clear of the panels
  const std::optional<glm::vec2> at = default_view().to_screen(spot);
  ASSERT_TRUE(at);
  ASSERT_NO_FATAL_FAILURE(click_button("edit_place_shape_button"));
  ASSERT_TRUE(shows("edit_place", "shape")) << context();
  ASSERT_TRUE(input_->click(window_, int(std::lround(at->x)), int(std::lround(at->y)))) << input_->output();
  ASSERT_TRUE(shows("edit_selection", "box")) << "clicked at " << at->x << "," << at->y << "\n" << context();
  EXPECT_EQ(trace_->state("edit_place"), "none");
  const glm::vec3 placed = parse_vec3(trace_->state("edit_position"));
  EXPECT_LT(glm::length(placed - (spot + glm::vec3(0.0f, 0.15f, 0.0f))), 0.01f)
      << "a 0.3 m box standing on the clicked point (a pixel is about 4 mm there)";
  EXPECT_EQ(trace_->state("edit_dirty"), "yes");
  ASSERT_TRUE(ctrl_press('z', "edit undo key done")) << context();
  ASSERT_TRUE(shows("edit_selection", "none")) << context();
  EXPECT_EQ(trace_->state("edit_dirty"), "no");
  EXPECT_EQ(end_with_escape(*input_, *deixis_, kTimeout), "");
}

// A glTF prop: its path typed into the Add section, Place prop, a click on the floor: the prop
// stands with its origin on the clicked point, stored relative to the scenario; saved, the file
// names it so and the loader reads it back.
TEST_F(EditorWindow, ATypedPropPathIsPlacedWhereTheFloorIsClicked) {
  fs::copy_file(fs::path(DEIXIS_SOURCE_DIR) / "content/characters/trainer.glb", dir_ / "statue.glb");
  ASSERT_NO_FATAL_FAILURE(start_editor());
  const glm::vec3 spot{1.2f, 0.0f, 1.6f};
  const std::optional<glm::vec2> at = default_view().to_screen(spot);
  ASSERT_TRUE(at);
  ASSERT_NO_FATAL_FAILURE(click_button("edit_prop_field"));
  ASSERT_TRUE(xdotool("type --delay 5 " + (dir_ / "statue.glb").string())) << "xdotool type failed";
  ASSERT_NO_FATAL_FAILURE(click_button("edit_place_prop_button"));
  ASSERT_TRUE(shows("edit_place", "prop")) << "the typed path was refused\n" << context();
  ASSERT_TRUE(input_->click(window_, int(std::lround(at->x)), int(std::lround(at->y)))) << input_->output();
  ASSERT_TRUE(shows("edit_selection", "statue")) << context();
  EXPECT_LT(glm::length(parse_vec3(trace_->state("edit_position")) - spot), 0.01f);
  ASSERT_TRUE(ctrl_press('s', "edit save key done")) << context();
  EXPECT_EQ(end_with_escape(*input_, *deixis_, kTimeout), "");
  auto saved = load_scenario(file().string());
  ASSERT_TRUE(saved) << saved.error().message;
  const ScenarioObject* statue = saved->object("statue");
  ASSERT_NE(statue, nullptr);
  EXPECT_EQ(statue->shape, ScenarioShape::kMesh);
  EXPECT_EQ(statue->mesh, "statue.glb") << "stored relative to the scenario's folder";
  EXPECT_EQ(saved->objects.size(), original_.objects.size() + 1);
}

// The panel's numeric fields: Ctrl+click on Position's X, type 0.5 and Enter: the object is at
// x = 0.5 and nothing else moved; the typing is one undo step.
TEST_F(EditorWindow, TypingANumberIntoPositionMovesTheObjectThere) {
  ASSERT_NO_FATAL_FAILURE(start_editor());
  const ScenarioObject* object = original_.object(kObject);
  ASSERT_NE(object, nullptr);
  ASSERT_NO_FATAL_FAILURE(select_by_click(*object));
  ASSERT_TRUE(wait_until([&] { return trace_->rect("edit_position_field").has_value(); }, kTimeout)) << context();
  const auto field = *trace_->rect("edit_position_field");
  ASSERT_TRUE(input_->key_down("ctrl"));  // Ctrl+click: the X component turns into a text field
  const bool clicked = input_->click(window_, field.x0 + 12, field.centre_y());
  ASSERT_TRUE(input_->key_up("ctrl"));
  ASSERT_TRUE(clicked) << input_->output();
  ASSERT_TRUE(shows("edit_typing", "yes")) << context();
  ASSERT_TRUE(xdotool("type --delay 20 0.5")) << "xdotool type failed";
  ASSERT_TRUE(wait_until([&] { return parse_vec3(trace_->state("edit_position")).x == 0.5f; }, kTimeout)) << context();
  ASSERT_TRUE(input_->key_down("Return"));  // held until seen: ImGui samples keys once a frame
  const bool entered = shows("edit_typing", "no");
  ASSERT_TRUE(input_->key_up("Return"));
  ASSERT_TRUE(entered) << "Enter did not end the typing\n" << context();
  const glm::vec3 start = object->transform.position;
  const glm::vec3 typed = parse_vec3(trace_->state("edit_position"));
  EXPECT_EQ(typed.y, start.y);
  EXPECT_EQ(typed.z, start.z);
  ASSERT_TRUE(ctrl_press('z', "edit undo key done")) << context();
  EXPECT_EQ(parse_vec3(trace_->state("edit_position")), start) << "one undo step for the whole typing\n" << context();
  ASSERT_TRUE(shows("edit_dirty", "no")) << context();
  // The panel keeps the keyboard (Escape is ImGui's there): a click on the view between the
  // Editor and Pointing panels (the sky over the walls: it selects nothing) gives it back.
  ASSERT_TRUE(input_->click(window_, 890, 200)) << input_->output();
  ASSERT_TRUE(logged("edit select none")) << context();
  EXPECT_EQ(end_with_escape(*input_, *deixis_, kTimeout), "");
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

// Selecting an object the gestures cannot reach, even turning (a lamp straight above the
// trainer), says so while editing: the pointing status and the coverage feedback naming where
// demonstrations are missing, which the Pointing panel draws from the same state as --report.
TEST_F(EditorWindow, SelectingAnObjectOutOfCoverageSaysWhereToDemonstrate) {
  Scenario room = original_;
  ScenarioObject lamp = *room.object(kObject);
  lamp.name = "hanging_lamp";
  lamp.transform.position = room.character.transform.position + glm::vec3(0.0f, 3.5f, 0.3f);
  room.objects.push_back(lamp);
  ASSERT_NO_FATAL_FAILURE(write_room(room));
  extra_args_ = " --select hanging_lamp";
  ASSERT_NO_FATAL_FAILURE(start_editor("hanging_lamp"));
  EXPECT_EQ(end_with_escape(*input_, *deixis_, kTimeout), "");
  std::ifstream report_file(report());
  const nlohmann::json pointing = nlohmann::json::parse(report_file, nullptr, false);
  ASSERT_TRUE(pointing.is_object()) << "no report at " << report();
  EXPECT_EQ(pointing.value("target", ""), "hanging_lamp") << pointing.dump();
  EXPECT_EQ(pointing.value("status", ""), "insufficient_examples") << pointing.dump();
  EXPECT_NE(pointing.value("reason", "").find("demonstrate more gestures towards"), std::string::npos) << pointing.dump();
}

// The trainer's arm limits in the Editor panel: a room whose trainer has a stiff elbow cannot
// reach valve_wheel; opening "Arm limits" and clicking "Humanoid table" removes the override, the
// trainer points again with the table (the run's report), and Ctrl+S saves the file without it.
TEST_F(EditorWindow, TheHumanoidTableButtonResetsTheTrainersArmLimits) {
  Scenario room = original_;
  room.character.ik_limits = CharacterArmLimits{};
  room.character.ik_limits->elbow_flexion_max_deg = 5.0f;
  room.character.ik_limits->given = arm_limit_field_bit(6);  // elbow_flexion_max_deg
  ASSERT_STREQ(arm_limit_fields()[6].name, "elbow_flexion_max_deg");
  ASSERT_NO_FATAL_FAILURE(write_room(room));
  extra_args_ = " --select valve_wheel";
  ASSERT_NO_FATAL_FAILURE(start_editor("valve_wheel"));
  ASSERT_TRUE(shows("edit_ik_limits", R"({"elbow_flexion_max_deg":5.0})")) << context();
  ASSERT_NO_FATAL_FAILURE(click_button("edit_arm_limits_header"));
  ASSERT_NO_FATAL_FAILURE(click_button("edit_arm_limits_reset_button"));
  ASSERT_TRUE(shows("edit_ik_limits", "none")) << context();
  ASSERT_TRUE(ctrl_press('s', "edit save key done")) << context();
  EXPECT_EQ(end_with_escape(*input_, *deixis_, kTimeout), "");
  auto saved = load_scenario(file().string());
  ASSERT_TRUE(saved) << saved.error().message;
  EXPECT_FALSE(saved->character.ik_limits.has_value());
  saved->character.ik_limits = room.character.ik_limits;
  EXPECT_EQ(*saved, original_) << "only the arm limits changed";
  std::ifstream report_file(report());
  const nlohmann::json pointing = nlohmann::json::parse(report_file, nullptr, false);
  ASSERT_TRUE(pointing.is_object()) << "no report at " << report();
  EXPECT_EQ(pointing.value("target", ""), "valve_wheel") << pointing.dump();
  EXPECT_EQ(pointing.value("status", ""), "ok") << "pointed again with the table: " << pointing.dump();
  EXPECT_TRUE(pointing["character"]["ik_limits"].is_null()) << pointing.dump();
}

}  // namespace
}  // namespace dx::test

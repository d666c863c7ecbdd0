#pragma once
// Real X input for window tests: a private Xvfb server, a background process on it, xdotool
// (XTEST) to press keys and click, and the panels' debug trace (DEIXIS_UI_TRACE, see
// engine/runtime/ui_trace.hpp) read back while the process runs. Nothing here sleeps as a
// means of synchronisation: every wait polls for an outcome up to a generous deadline.
#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dx::test {

using Seconds = std::chrono::duration<double>;

// Polls `done` every 20 ms until it holds (true) or `timeout` passes (false).
bool wait_until(const std::function<bool()>& done, Seconds timeout);

// A child process (`sh -c COMMAND`, stdout and stderr into `log`), killed by its pid if it is
// still running when destroyed.
class ChildProcess {
 public:
  ChildProcess(const std::string& command, const std::filesystem::path& log,
               const std::vector<std::string>& environment = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool running();
  // Waits for the exit; its status, or nullopt after `timeout` (then it is still running).
  std::optional<int> wait_exit(Seconds timeout);
  std::string log_text() const;

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::filesystem::path log_;
};

// Xvfb on a display number it picks itself (-displayfd), stopped when destroyed.
class Xvfb {
 public:
  // Null, with `error` saying why, when the server does not come up within 30 s.
  static std::unique_ptr<Xvfb> start(const std::string& screen, std::string& error);
  ~Xvfb();
  const std::string& display() const { return display_; }  // ":N"

 private:
  Xvfb() = default;
  pid_t pid_ = -1;
  std::string display_;
};

// xdotool on a display. Each call returns whether xdotool exited with 0; `output` keeps the last
// command's output for failure messages.
class XInput {
 public:
  explicit XInput(std::string display) : display_(std::move(display)) {}
  // The first window whose name contains `name`, waiting up to `timeout` for it to be mapped.
  std::optional<std::string> find_window(const std::string& name, Seconds timeout);
  bool move_pointer(const std::string& window, int x, int y);  // window coordinates
  bool click(const std::string& window, int x, int y);         // button 1 at (x, y)
  bool key_down(const std::string& key);                       // X keysym names: r, c, Escape
  bool key_up(const std::string& key);
  bool focus(const std::string& window);
  const std::string& output() const { return output_; }

 private:
  bool xdotool(const std::string& args);
  std::string display_;
  std::string output_;
};

// The lines of a DEIXIS_UI_TRACE file, re-read on each query.
class UiTrace {
 public:
  explicit UiTrace(std::filesystem::path path) : path_(std::move(path)) {}
  struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int centre_x() const { return (x0 + x1) / 2; }
    int centre_y() const { return (y0 + y1) / 2; }
  };
  std::vector<std::string> lines() const;
  bool has_line(const std::string& line) const;
  // How many times `line` occurs (an event can happen more than once).
  size_t count(const std::string& line) const;
  // The last value logged for state `name` ("state NAME VALUE"), empty if none.
  std::string state(const std::string& name) const;
  // The last rectangle logged for widget `name`.
  std::optional<Rect> rect(const std::string& name) const;
  std::string text() const;

 private:
  std::filesystem::path path_;
};

// True when `program` is on the PATH.
bool have_program(const std::string& program);

// Holds `key` (an X keysym) down until the UI trace counts one more "event EVENT", releases it,
// and waits until the trace's state `key_state` (what ImGui sees of that key) is "up" again.
// ImGui 1.86 samples key state once a frame: a release and the next press between two frames
// would look like one long press and be missed. A release lost to that sampling is sent again
// (up to 3 times; the key is up either way).
bool press_key(XInput& input, const UiTrace& trace, const std::string& key, const std::string& key_state,
               const std::string& event, Seconds timeout);

// An X server, xdotool on it and a deixis run with its window, as the window tests hold them.
struct WindowedRun {
  std::unique_ptr<Xvfb> xvfb;
  std::unique_ptr<XInput> input;
  std::unique_ptr<ChildProcess> run;
  std::string window;  // "" until the window "Deixis" is found
};

// `command` run on `display`, its output in DIR/deixis.log and its UI trace in DIR/ui_trace.txt.
std::unique_ptr<ChildProcess> launch_traced(const std::string& command, const std::filesystem::path& dir,
                                            const std::string& display);

// Launches `launch(display)` on `session`'s server (started on `screen` when it has none) and
// waits up to `timeout` for its window. When deixis finds no X server on the display Xvfb
// reported (seen when other tests start servers at the same moment), it falls back to
// offscreen and ends: a fresh server is started and the run launched again, up to three times.
// "" when the window is up, else what happened (with the run's log).
std::string start_windowed_run(WindowedRun& session, const std::string& screen,
                               const std::function<std::unique_ptr<ChildProcess>(const std::string& display)>& launch,
                               Seconds timeout);

// Escape closes the window: "" when the run then exited 0 within `timeout`, else what happened
// (with the run's log).
std::string end_with_escape(XInput& input, ChildProcess& run, Seconds timeout);

}  // namespace dx::test

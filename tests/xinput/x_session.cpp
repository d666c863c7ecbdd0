#include "x_session.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "support/command.hpp"

namespace dx::test {
namespace {

using Clock = std::chrono::steady_clock;

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Stops `pid`: SIGTERM, up to 5 s for it to go, then SIGKILL; reaps it.
void stop_process(pid_t pid) {
  if (pid <= 0) return;
  ::kill(pid, SIGTERM);
  int status = 0;
  if (wait_until([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, Seconds(5))) return;
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
}

}  // namespace

bool wait_until(const std::function<bool()>& done, Seconds timeout) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  for (;;) {
    if (done()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool have_program(const std::string& program) {
  return run_command("command -v " + shell_quote(program) + " >/dev/null").exit_code == 0;
}

std::unique_ptr<ChildProcess> launch_traced(const std::string& command, const std::filesystem::path& dir,
                                            const std::string& display) {
  return std::make_unique<ChildProcess>(
      command, dir / "deixis.log",
      std::vector<std::string>{"DISPLAY=" + display, "DEIXIS_UI_TRACE=" + (dir / "ui_trace.txt").string()});
}

std::string start_windowed_run(WindowedRun& session, const std::string& screen,
                               const std::function<std::unique_ptr<ChildProcess>(const std::string& display)>& launch,
                               Seconds timeout) {
  std::string failures;
  session.window.clear();
  for (int attempt = 0; attempt < 3 && session.window.empty(); ++attempt) {
    if (!session.xvfb || attempt > 0) {
      session.run.reset();
      session.input.reset();
      session.xvfb.reset();
      std::string error;
      session.xvfb = Xvfb::start(screen, error);
      if (!session.xvfb) return failures + error;
      session.input = std::make_unique<XInput>(session.xvfb->display());
    }
    session.run = launch(session.xvfb->display());
    wait_until([&] {
      if (!session.run->running()) return true;
      session.window = session.input->find_window("Deixis", Seconds(0.2)).value_or("");
      return !session.window.empty();
    }, timeout);
    if (session.window.empty())
      failures += "attempt " + std::to_string(attempt + 1) + ": no Deixis window on " + session.xvfb->display() + ":\n" +
                  session.run->log_text();
  }
  return session.window.empty() ? failures : "";
}

std::string end_with_escape(XInput& input, ChildProcess& run, Seconds timeout) {
  if (!input.key_down("Escape")) return "xdotool: " + input.output();
  const std::optional<int> status = run.wait_exit(timeout);
  input.key_up("Escape");
  if (!status) return "Escape did not end the run\n" + run.log_text();
  if (*status != 0) return "the run exited " + std::to_string(*status) + "\n" + run.log_text();
  return "";
}

bool press_key(XInput& input, const UiTrace& trace, const std::string& key, const std::string& key_state,
               const std::string& event, Seconds timeout) {
  const size_t before = trace.count("event " + event);
  if (!input.key_down(key)) return false;
  const bool seen = wait_until([&] { return trace.count("event " + event) > before; }, timeout);
  bool released = false;
  for (int attempt = 0; attempt < 3 && !released; ++attempt) {
    input.key_up(key);
    released = wait_until([&] { return trace.state(key_state) == "up"; }, timeout / 3);
  }
  return seen && released;
}

ChildProcess::ChildProcess(const std::string& command, const std::filesystem::path& log,
                           const std::vector<std::string>& environment)
    : log_(log) {
  pid_ = ::fork();
  if (pid_ != 0) return;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
  }
  for (const std::string& entry : environment) ::putenv(const_cast<char*>(entry.c_str()));
  ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
  _exit(127);
}

ChildProcess::~ChildProcess() {
  if (running()) stop_process(pid_);
}

bool ChildProcess::running() {
  if (pid_ <= 0 || status_) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) != pid_) return true;
  status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return false;
}

std::optional<int> ChildProcess::wait_exit(Seconds timeout) {
  wait_until([&] { return !running(); }, timeout);
  return status_;
}

std::string ChildProcess::log_text() const {
  std::ifstream in(log_);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::unique_ptr<Xvfb> Xvfb::start(const std::string& screen, std::string& error) {
  int ready[2];
  if (::pipe(ready) != 0) {
    error = "pipe failed";
    return nullptr;
  }
  std::unique_ptr<Xvfb> server(new Xvfb);
  server->pid_ = ::fork();
  if (server->pid_ == 0) {
    ::close(ready[0]);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    const std::string fd = std::to_string(ready[1]);
    ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", screen.c_str(), "-nolisten", "tcp",
             static_cast<char*>(nullptr));
    _exit(127);
  }
  ::close(ready[1]);
  // Xvfb writes its display number to the descriptor once it accepts clients.
  std::string number;
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < deadline && (number.empty() || number.back() != '\n')) {
    pollfd p{ready[0], POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char c = 0;
    if (::read(ready[0], &c, 1) != 1) break;
    number += c;
  }
  ::close(ready[0]);
  if (number.empty() || number.back() != '\n') {
    error = "Xvfb did not report a display within 30 s";
    return nullptr;  // the destructor stops it
  }
  number.pop_back();
  server->display_ = ":" + number;
  return server;
}

Xvfb::~Xvfb() { stop_process(pid_); }

bool XInput::xdotool(const std::string& args) {
  const CommandResult r = run_command("DISPLAY=" + display_ + " xdotool " + args);
  output_ = "xdotool " + args + ": " + r.output;
  return r.exit_code == 0;
}

std::optional<std::string> XInput::find_window(const std::string& name, Seconds timeout) {
  std::string id;
  wait_until(
      [&] {
        const CommandResult r = run_command("DISPLAY=" + display_ + " xdotool search --onlyvisible --name " + shell_quote(name));
        std::istringstream(r.output) >> id;
        return r.exit_code == 0 && !id.empty();
      },
      timeout);
  if (id.empty()) return std::nullopt;
  return id;
}

bool XInput::move_pointer(const std::string& window, int x, int y) {
  return xdotool("mousemove --window " + window + " " + std::to_string(x) + " " + std::to_string(y));
}

bool XInput::click(const std::string& window, int x, int y) {
  return move_pointer(window, x, y) && xdotool("click 1");
}

bool XInput::key_down(const std::string& key) { return xdotool("keydown " + key); }
bool XInput::key_up(const std::string& key) { return xdotool("keyup " + key); }
bool XInput::focus(const std::string& window) { return xdotool("windowfocus --sync " + window); }

std::vector<std::string> UiTrace::lines() const {
  std::vector<std::string> out;
  std::ifstream in(path_);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

bool UiTrace::has_line(const std::string& line) const { return count(line) > 0; }

size_t UiTrace::count(const std::string& line) const {
  size_t n = 0;
  for (const std::string& l : lines()) n += l == line ? 1 : 0;
  return n;
}

std::string UiTrace::state(const std::string& name) const {
  const std::string prefix = "state " + name + " ";
  std::string value;
  for (const std::string& line : lines())
    if (line.rfind(prefix, 0) == 0) value = line.substr(prefix.size());
  return value;
}

std::optional<UiTrace::Rect> UiTrace::rect(const std::string& name) const {
  std::optional<Rect> found;
  for (const std::string& line : lines()) {
    std::istringstream in(line);
    std::string kind, widget;
    Rect r;
    if (in >> kind >> widget >> r.x0 >> r.y0 >> r.x1 >> r.y1 && kind == "rect" && widget == name) found = r;
  }
  return found;
}

std::string UiTrace::text() const {
  std::string out;
  for (const std::string& line : lines()) out += line + "\n";
  return out;
}

}  // namespace dx::test

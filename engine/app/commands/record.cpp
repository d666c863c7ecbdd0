// `deixis record --device "NAME config" [--device ...] --out SESSION.dxrec [--seconds S]`:
// streams the devices through the DeviceManager (watchdog and reopen included) and writes
// every sample, both timestamps, channel info and config into a recording (docs/recording.md).
// Without --seconds it records until interrupted (Ctrl-C, SIGTERM); commits at least every
// 0.5 s, so a killed process loses at most that much. Progress on stderr when it is a terminal.
// Exit codes: 0 ok, 1 failed (cannot write the file, no device ever streamed), 2 bad usage.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "deixis/app/command.hpp"
#include "deixis/device/device_manager.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "deixis/recording/device_recorder.hpp"

namespace dx::app {
namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

struct RecordOptions {
  std::vector<std::string> devices;
  std::string out;
  double seconds = 0;  // 0: until interrupted
  std::string clock = "real";
  double poll_hz = 200;
  double stall_s = 2.0;
};

uint64_t monotonic_now_ns() {
  return uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch()).count());
}

class RecordSession {
 public:
  RecordSession(const RecordOptions& options, PluginHost& host)
      : options_(options), virtual_clock_(options.clock == "virtual"),
        devices_(host, watchdog(options), [this](dx_log_level level, const std::string& line) { log(level, line); }) {}

  int run(const std::vector<DeviceSpec>& specs) {
    auto recorder = recording::DeviceRecorder::start(options_.out);
    if (!recorder) return fail(recorder.error().message);
    recorder_ = std::move(*recorder);
    start_ns_ = now();
    for (const DeviceSpec& spec : specs) devices_.open(spec, start_ns_);
    const uint64_t step_ns = uint64_t(1e9 / options_.poll_hz);
    const uint64_t end_ns = start_ns_ + uint64_t(options_.seconds * 1e9);
    std::vector<DeviceSample> batch;
    while (!g_interrupted && (options_.seconds <= 0 || now_ns_ < end_ns)) {
      batch.clear();
      devices_.poll(now_ns_, batch);
      if (Status s = recorder_->record(devices_, batch, now_ns_); !s) return fail(s.message());
      show_progress();
      advance(step_ns);
    }
    return finish();
  }

 private:
  static WatchdogOptions watchdog(const RecordOptions& options) {
    WatchdogOptions w;
    w.stall_after_s = options.stall_s;
    w.background_reopen = options.clock != "virtual";  // virtual: reopens follow the virtual clock
    return w;
  }
  uint64_t now() { return now_ns_ = virtual_clock_ ? 0 : monotonic_now_ns(); }
  // Virtual: the next poll happens step_ns later on the virtual clock, at once.
  void advance(uint64_t step_ns) {
    if (virtual_clock_) {
      now_ns_ += step_ns;
      return;
    }
    std::this_thread::sleep_for(std::chrono::nanoseconds(step_ns));
    now_ns_ = monotonic_now_ns();
  }
  void log(dx_log_level level, const std::string& line) const {
    if (level >= DX_LOG_WARN || spdlog::get_level() <= spdlog::level::info) std::fprintf(stderr, "%s\n", line.c_str());
  }
  void show_progress() {
    if (!progress_) return;
    const uint64_t wall = monotonic_now_ns();
    if (wall < next_progress_ns_) return;
    next_progress_ns_ = wall + 100000000ull;
    std::fprintf(stderr, "\r%7.1f s  %10llu samples  %s", double(now_ns_ - start_ns_) * 1e-9,
                 static_cast<unsigned long long>(recorder_->samples()), options_.out.c_str());
  }

  int finish() {
    if (progress_) std::fprintf(stderr, "\n");
    const uint64_t samples = recorder_->samples();
    if (Status s = recorder_->stop(); !s) return fail(s.message());
    const std::vector<DeviceSnapshot> snapshots = devices_.snapshot(now_ns_);
    int failures = 0;
    for (const DeviceSnapshot& s : snapshots) {
      if (s.ever_streamed) continue;
      ++failures;
      print_error(s.spec + ": never streamed: " + s.reason);
    }
    std::printf("recorded %llu samples of %zu device(s) in %.1f s to %s\n", static_cast<unsigned long long>(samples),
                snapshots.size(), double(now_ns_ - start_ns_) * 1e-9, options_.out.c_str());
    return failures == 0 ? kExitOk : kExitFailed;
  }
  static int fail(const std::string& message) {
    print_error(message);
    return kExitFailed;
  }

  const RecordOptions& options_;
  bool virtual_clock_;
  DeviceManager devices_;
  std::unique_ptr<recording::DeviceRecorder> recorder_;
  uint64_t start_ns_ = 0, now_ns_ = 0, next_progress_ns_ = 0;
  bool progress_ = isatty(STDERR_FILENO) != 0;
};

int run_record(const RecordOptions& options, const AppContext& context) {
  std::vector<DeviceSpec> specs;
  for (const std::string& text : options.devices) {
    auto spec = DeviceSpec::parse(text);
    if (!spec) {
      print_error("--device '" + text + "': " + spec.error().message);
      return kExitUsage;
    }
    specs.push_back(*spec);
  }
  if (options.clock != "real" && options.clock != "virtual") {
    print_error("--clock '" + options.clock + "': expected real or virtual");
    return kExitUsage;
  }
  // Plugins log through spdlog, which writes to stdout by default: keep stdout for the summary.
  const auto level = spdlog::get_level();
  spdlog::set_default_logger(spdlog::stderr_color_mt("record"));
  spdlog::set_level(level);
  PluginHost host(PluginHostOptions::from(context.executable_dir, context.options.plugin_paths));
  (void)host.load_all();  // a missing plugin is reported by its slot
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  RecordSession session(options, host);
  return session.run(specs);
}

void setup_record(CLI::App& root, AppContext& context) {
  auto options = std::make_shared<RecordOptions>();
  CLI::App* command = root.add_subcommand("record", "Record every sample of one or more devices into a .dxrec file");
  command->add_option("--device", options->devices, "\"PLUGIN key=value ...\": a device to record (repeatable)")->required();
  command->add_option("--out", options->out, "The recording to write (SESSION.dxrec; never overwritten)")->required();
  command->add_option("--seconds", options->seconds, "How long to record (0: until Ctrl-C)")
      ->capture_default_str()->check(CLI::Range(0.0, 1e7));
  command->add_option("--clock", options->clock,
                      "real, or virtual: poll as fast as possible on a virtual clock (for clock=virtual devices)")
      ->capture_default_str();
  command->add_option("--poll-hz", options->poll_hz, "Polls per second (of virtual time with --clock virtual)")
      ->capture_default_str()->check(CLI::Range(1.0, 10000.0));
  command->add_option("--stall-timeout", options->stall_s, "Seconds without a valid sample before a device is stalled")
      ->capture_default_str()->check(CLI::Range(0.01, 3600.0));
  command->callback([options, &context] { context.exit_code = run_record(*options, context); });
}

}  // namespace
}  // namespace dx::app

DEIXIS_COMMAND(record, dx::app::setup_record);

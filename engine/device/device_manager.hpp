#pragma once
// Device slots over the plugin host: open devices from "NAME key=value ..." specs, read them
// without blocking, and keep them alive (VRPN-style watchdog, reopen with back-off, hot reload
// of the plugin file). The ECS Input phase calls poll() once per frame.
//
//   dx::DeviceManager devices(host, dx::WatchdogOptions{}, log_line);
//   int id = devices.open(*dx::DeviceSpec::parse("sim_device rate=1000"), now_ns);
//   std::vector<dx::DeviceSample> samples;
//   devices.poll(now_ns, samples);          // every valid sample since the last poll
//   for (const dx::DeviceSnapshot& d : devices.snapshot(now_ns)) ...
//
// Time: every call takes now_ns (the app's CLOCK_MONOTONIC, or a virtual clock in tests and
// deterministic runs); the manager never reads a clock and never sleeps, so the watchdog is
// exact and testable. Slot states and timing: docs/devices.md. Not thread-safe: one thread
// calls it. Reopens run on a worker thread per slot (WatchdogOptions::background_reopen), so a
// plugin's slow open never blocks poll(); the threading contract: docs/plugins.md, "Threads".
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <deixis/plugin.h>

#include "deixis/core/error.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx {

// "NAME key=value ...": the first word names the device plugin, the rest is its config.
struct DeviceSpec {
  std::string plugin;
  std::string config;
  static Result<DeviceSpec> parse(std::string_view text);
  std::string text() const;  // "plugin config", as parsed
};

struct WatchdogOptions {
  double stall_after_s = 2.0;       // no valid sample for this long: stalled
  double backoff_initial_s = 0.25;  // first reopen attempt after a stall or a failed open
  double backoff_max_s = 4.0;       // the delay doubles up to this
  double presence_poll_s = 0.25;    // how often plugin present() is asked while reopening
  size_t max_samples_per_poll = 65536;  // per slot; beyond it the oldest are dropped (counted)
  // true: a reopen runs the plugin's open on a worker thread of the slot (the slot stays
  // `reopening`, DeviceSnapshot::opening, until a later poll collects it), so an open that
  // handshakes for seconds delays no other device and no frame. false: inside poll(), on the
  // caller's thread, as the first open always is: for virtual-clock runs, whose results must
  // not depend on when a thread finishes (deixis run --virtual-time, the virtual-clock tests).
  bool background_reopen = true;
};

enum class SlotStatus { Connecting, Streaming, Stalled, Reopening, Failed, Closed };
const char* to_string(SlotStatus status);  // "connecting", "streaming", ...

struct DeviceSample {
  int device_id = 0;
  dx_sample sample{};
};

struct DeviceSnapshot {
  int id = 0;
  std::string name;               // the plugin name
  std::string spec;               // DeviceSpec::text()
  SlotStatus status = SlotStatus::Closed;
  std::string reason;             // why it is in that state (the plugin's or the watchdog's words)
  std::string last_error;         // the last rejected batch or failed read, "" when none
  std::vector<dx_channel_info> channels;
  uint32_t channel_generation = 0;  // grows when the channel list changes
  uint64_t samples = 0;           // valid samples delivered
  uint64_t dropped = 0;           // samples discarded at max_samples_per_poll
  uint64_t errors = 0;            // rejected batches, failed reads, failed opens
  uint64_t reopens = 0;           // successful reopens after a stall, loss or failed open
  // The driver's own counters (its "stats" command, refreshed about once a second; summed
  // over reopens): malformed input it skipped (bad checksums, garbage, truncated packets) and
  // samples it dropped because the host read too slowly. 0 for drivers without "stats".
  uint64_t driver_errors = 0;
  uint64_t driver_dropped = 0;
  // The scheduling of the driver's reader thread (its "priority" command, e.g. "SCHED_FIFO 10");
  // "" for drivers that do not say.
  std::string driver_priority;
  double rate_hz = 0;             // frames (distinct sequences) per second over the last ~1 s
  double last_sample_age_s = -1;  // -1 before the first valid sample
  bool ever_streamed = false;
  bool opening = false;           // a background open is in flight (status reopening)
};

// A log line: the device name, the transition and the reason.
using DeviceLogFn = std::function<void(dx_log_level level, const std::string& line)>;
// Called from poll() when a slot's channel list changed (a Nunchuk plugged in).
using ChannelsChangedFn = std::function<void(int device_id, const std::vector<dx_channel_info>& channels)>;

class DeviceManager {
 public:
  // `log` empty: lines go to spdlog.
  explicit DeviceManager(PluginHost& host, WatchdogOptions options = {}, DeviceLogFn log = {});
  // Closes every device; first waits for the background opens in flight to return (the ABI
  // cannot cancel an open; the kit's drivers bound their handshakes) and closes what they opened.
  ~DeviceManager();
  DeviceManager(const DeviceManager&) = delete;
  DeviceManager& operator=(const DeviceManager&) = delete;

  // Always creates a slot and returns its id (> 0). A missing or failed plugin gives a Failed
  // slot whose reason names the plugin and the searched paths; a config the plugin refuses
  // gives Failed; any other open failure is retried with back-off (Reopening).
  int open(const DeviceSpec& spec, uint64_t now_ns);
  // Closes the device; the slot stays, with status Closed, until replaced. Error: unknown id.
  // Never waits for a background open: the device it brings is closed by a later poll.
  Status close(int id);
  // Swaps the slot's device for another spec under the same id (returned; -1: unknown id).
  int replace(int id, const DeviceSpec& spec, uint64_t now_ns);
  // Non-blocking: drains every open slot, runs the watchdog and the reopen schedule (starting
  // background opens and collecting the finished ones), and appends the valid samples to
  // `out`, sorted by host timestamp.
  void poll(uint64_t now_ns, std::vector<DeviceSample>& out);
  std::vector<DeviceSnapshot> snapshot(uint64_t now_ns) const;
  // Asks every open device for its "stats" now (poll() does it about once a second).
  void refresh_driver_stats(uint64_t now_ns);
  // A host -> device command on an open slot (see Device::command).
  CommandReply command(int id, std::string_view name, std::string_view args = {});
  // Reloads the plugin file (a rebuilt .so). Refused, naming the open devices, while any slot
  // of that plugin has a device open, and while any background open is in flight (it reads
  // the host's plugin table); slots of it that are Failed may then be reopened.
  Status reload_plugin(std::string_view plugin);
  void on_channels_changed(ChannelsChangedFn callback) { channels_changed_ = std::move(callback); }
  const WatchdogOptions& options() const { return options_; }
  // Grows whenever a slot opens, closes, changes status or changes its channels (not with
  // every sample): consumers re-read snapshot() only when it moved.
  uint64_t generation() const { return generation_; }

 private:
  struct Slot;
  struct OpenWorker;
  Slot* find(int id);
  void start(Slot& slot, uint64_t now_ns);
  void try_open(Slot& slot, uint64_t now_ns);
  bool open_in_background(Slot& slot, uint64_t now_ns);
  void collect(Slot& slot, uint64_t now_ns);
  void collect_retired();
  void retire_worker(Slot& slot);
  void finish_open(Slot& slot, Result<Device> device, bool config_error, uint64_t attempt_ns, uint64_t now_ns);
  std::string opens_in_flight();
  void schedule_retry(Slot& slot, uint64_t now_ns);
  void drain(Slot& slot, uint64_t now_ns, std::vector<DeviceSample>& out);
  void watchdog(Slot& slot, uint64_t now_ns);
  void retry(Slot& slot, uint64_t now_ns);
  void lose(Slot& slot, uint64_t now_ns, const std::string& reason);
  void transition(Slot& slot, SlotStatus status, std::string reason, dx_log_level level = DX_LOG_INFO);
  void note_arrivals(Slot& slot, uint64_t now_ns, uint64_t frames);
  void read_driver_stats(Slot& slot, uint64_t now_ns);
  void close_device(Slot& slot, uint64_t now_ns);
  std::string missing_plugin_reason(const std::string& plugin) const;

  PluginHost& host_;
  WatchdogOptions options_;
  DeviceLogFn log_;
  ChannelsChangedFn channels_changed_;
  std::vector<std::unique_ptr<Slot>> slots_;
  // Background opens of slots closed or replaced meanwhile: joined, and their device closed,
  // by the poll after they return (or by the destructor).
  std::vector<std::unique_ptr<OpenWorker>> retired_;
  int next_id_ = 1;
  uint64_t generation_ = 0;
};

}  // namespace dx

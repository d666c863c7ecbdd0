// DeviceManager: slots, the watchdog and the reopen schedule. States and timing: docs/devices.md.
#include "deixis/device/device_manager.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <system_error>
#include <thread>

#include <spdlog/spdlog.h>

namespace dx {
namespace {

constexpr uint32_t kReadCapacity = 1024;  // samples per read call; drain loops until short
constexpr uint64_t kRateWindowNs = 1000000000ull;
constexpr uint64_t kStatsIntervalNs = 1000000000ull;  // how often poll() asks drivers for "stats"

uint64_t to_ns(double seconds) { return static_cast<uint64_t>(std::llround(std::max(0.0, seconds) * 1e9)); }
double to_s(uint64_t ns) { return static_cast<double>(ns) * 1e-9; }

std::string trim(std::string_view text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return "";
  const size_t last = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(first, last - first + 1));
}

void log_to_spdlog(dx_log_level level, const std::string& line) {
  switch (level) {
    case DX_LOG_DEBUG: spdlog::debug("{}", line); break;
    case DX_LOG_INFO: spdlog::info("{}", line); break;
    case DX_LOG_WARN: spdlog::warn("{}", line); break;
    default: spdlog::error("{}", line); break;
  }
}

}  // namespace

Result<DeviceSpec> DeviceSpec::parse(std::string_view text) {
  const std::string all = trim(text);
  if (all.empty()) return make_error("device spec is empty (expected \"NAME key=value ...\")");
  const size_t space = all.find_first_of(" \t");
  DeviceSpec spec;
  spec.plugin = all.substr(0, space);
  if (spec.plugin.find('=') != std::string::npos) {
    return make_error("device spec \"{}\": the first word must name the device plugin, not a key=value", all);
  }
  if (space != std::string::npos) spec.config = trim(std::string_view(all).substr(space));
  return spec;
}

std::string DeviceSpec::text() const { return config.empty() ? plugin : plugin + " " + config; }

const char* to_string(SlotStatus status) {
  switch (status) {
    case SlotStatus::Connecting: return "connecting";
    case SlotStatus::Streaming: return "streaming";
    case SlotStatus::Stalled: return "stalled";
    case SlotStatus::Reopening: return "reopening";
    case SlotStatus::Failed: return "failed";
    case SlotStatus::Closed: return "closed";
  }
  return "unknown";
}

// One background open (WatchdogOptions::background_reopen). The worker thread calls the plugin's
// open through the host, writes `result` and `config_error`, then sets `done` (release); the
// poll thread reads them only once it saw `done` (acquire), after joining.
struct DeviceManager::OpenWorker {
  uint64_t started_ns = 0;  // the poll time the attempt began: the back-off counts from it
  std::optional<Result<Device>> result;
  bool config_error = false;
  std::atomic<bool> done{false};
  std::jthread thread;  // last member: destroyed (joined) first, before what it writes
  void run(PluginHost& host, const std::string& plugin, const std::string& config);
};

struct DeviceManager::Slot {
  int id = 0;
  DeviceSpec spec;
  SlotStatus status = SlotStatus::Closed;
  std::string reason, last_error;
  Device device;
  std::unique_ptr<OpenWorker> worker;     // the reopen in flight, if any (status Reopening)
  std::vector<dx_channel_info> channels;  // the last list known, kept while closed
  uint32_t channel_generation = 0;
  uint64_t samples = 0, dropped = 0, errors = 0, reopens = 0;
  // The driver's "stats": of devices closed before, and of the open one (its counters restart
  // with every open).
  uint64_t driver_errors_before = 0, driver_dropped_before = 0, driver_errors = 0, driver_dropped = 0;
  bool driver_has_stats = true;    // false once the driver answered DX_NOT_SUPPORTED
  std::string driver_priority;     // the last "priority" reply
  uint64_t next_stats_ns = 0;
  bool ever_streamed = false;
  bool reopening = false;          // the next successful open counts as a reopen
  uint64_t opened_ns = 0;          // the watchdog counts from here until the first valid sample
  uint64_t last_valid_ns = 0;
  bool has_valid = false;
  double backoff_s = 0;            // the current reopen delay
  uint64_t next_attempt_ns = 0;
  uint64_t next_presence_ns = 0;
  int last_present = -1;           // the last present() answer: 1, 0, or -1 unknown
  std::deque<std::pair<uint64_t, uint64_t>> arrivals;  // (poll time, frames) over ~1 s
  uint64_t last_sequence = 0;
  bool has_sequence = false;
  std::vector<dx_sample> buffer = std::vector<dx_sample>(kReadCapacity);
};

DeviceManager::DeviceManager(PluginHost& host, WatchdogOptions options, DeviceLogFn log)
    : host_(host), options_(options), log_(log ? std::move(log) : DeviceLogFn(log_to_spdlog)) {}

// retired_, then each Slot: an OpenWorker's jthread joins its open, then what it opened
// closes; each Slot's Device closes itself.
DeviceManager::~DeviceManager() = default;

DeviceManager::Slot* DeviceManager::find(int id) {
  for (auto& slot : slots_) {
    if (slot->id == id) return slot.get();
  }
  return nullptr;
}

void DeviceManager::transition(Slot& slot, SlotStatus status, std::string reason, dx_log_level level) {
  const SlotStatus before = slot.status;
  slot.status = status;
  slot.reason = std::move(reason);
  ++generation_;
  if (before == status) {
    log_(DX_LOG_DEBUG, fmt::format("device '{}' (id {}): still {}: {}", slot.spec.plugin, slot.id, to_string(status),
                                   slot.reason));
    return;
  }
  log_(level, fmt::format("device '{}' (id {}): {} -> {}{}{}", slot.spec.plugin, slot.id, to_string(before),
                          to_string(status), slot.reason.empty() ? "" : ": ", slot.reason));
}

std::string DeviceManager::missing_plugin_reason(const std::string& plugin) const {
  if (const PluginRecord* record = host_.find_plugin(plugin)) {
    if (record->status != PluginStatus::Ok) {
      return fmt::format("device plugin '{}' failed to load from {}: {}", plugin, record->path, record->reason);
    }
    if (record->kind != "device") return fmt::format("plugin '{}' is not a device plugin", plugin);
    return "";
  }
  std::string searched;
  for (const auto& path : host_.search_paths()) searched += (searched.empty() ? "" : ", ") + path;
  return fmt::format("device plugin '{}' not found (searched: {})", plugin, searched.empty() ? "nothing" : searched);
}

int DeviceManager::open(const DeviceSpec& spec, uint64_t now_ns) {
  auto slot = std::make_unique<Slot>();
  slot->id = next_id_++;
  slot->spec = spec;
  Slot& ref = *slot;
  slots_.push_back(std::move(slot));
  start(ref, now_ns);
  return ref.id;
}

void DeviceManager::start(Slot& slot, uint64_t now_ns) {
  if (std::string missing = missing_plugin_reason(slot.spec.plugin); !missing.empty()) {
    ++slot.errors;
    slot.last_error = missing;
    transition(slot, SlotStatus::Failed, std::move(missing), DX_LOG_ERROR);
    return;
  }
  slot.backoff_s = 0;
  try_open(slot, now_ns);
}

// The first open of a slot runs here, on the caller's thread; a reopen on a worker thread
// unless background_reopen is off.
void DeviceManager::try_open(Slot& slot, uint64_t now_ns) {
  if (slot.reopening && options_.background_reopen && open_in_background(slot, now_ns)) return;
  bool config_error = false;
  Result<Device> device = host_.open_device(slot.spec.plugin, slot.spec.config, &config_error);
  finish_open(slot, std::move(device), config_error, now_ns, now_ns);
}

// The worker thread's whole job: PluginHost::open_device (the plugin's open and the new
// device's channel list). The slot, the log and the watchdog are the poll thread's, in collect().
void DeviceManager::OpenWorker::run(PluginHost& host, const std::string& plugin, const std::string& config) {
  try {
    result.emplace(host.open_device(plugin, config, &config_error));
  } catch (const std::exception& error) {  // open_device guards the plugin; this is out of memory
    result.emplace(make_error("device plugin '{}' (config \"{}\"): {}", plugin, config, error.what()));
  }
  done.store(true, std::memory_order_release);
}

// false when no thread could be started (the caller then opens in poll, as before).
bool DeviceManager::open_in_background(Slot& slot, uint64_t now_ns) {
  auto worker = std::make_unique<OpenWorker>();
  worker->started_ns = now_ns;
  try {
    worker->thread = std::jthread(&OpenWorker::run, worker.get(), std::ref(host_), slot.spec.plugin, slot.spec.config);
  } catch (const std::system_error& error) {
    log_(DX_LOG_WARN, fmt::format("device '{}' (id {}): cannot start a thread to reopen it ({}); opening in poll",
                                  slot.spec.plugin, slot.id, error.what()));
    return false;
  }
  slot.worker = std::move(worker);
  transition(slot, SlotStatus::Reopening,
             slot.last_error.empty() ? "opening in the background" : "opening in the background; last error: " + slot.last_error);
  return true;
}

// A background open that returned: join it and take its device (or its failure).
void DeviceManager::collect(Slot& slot, uint64_t now_ns) {
  if (!slot.worker->done.load(std::memory_order_acquire)) return;
  std::unique_ptr<OpenWorker> worker = std::move(slot.worker);
  worker->thread.join();
  finish_open(slot, std::move(*worker->result), worker->config_error, worker->started_ns, now_ns);
}

// The background opens of closed or replaced slots that returned: joined, and what they opened
// closed (destroying an OpenWorker does both).
void DeviceManager::collect_retired() {
  std::erase_if(retired_, [](const std::unique_ptr<OpenWorker>& w) { return w->done.load(std::memory_order_acquire); });
}

void DeviceManager::retire_worker(Slot& slot) {
  if (slot.worker) retired_.push_back(std::move(slot.worker));
}

// An attempt's outcome. A failure waits from `attempt_ns`, when the attempt began (as when the
// open ran inside that poll); the watchdog counts from `now_ns`, when the host got the device.
void DeviceManager::finish_open(Slot& slot, Result<Device> device, bool config_error, uint64_t attempt_ns,
                                uint64_t now_ns) {
  if (!device) {
    ++slot.errors;
    slot.last_error = device.error().message;
    if (config_error) {
      transition(slot, SlotStatus::Failed, device.error().message, DX_LOG_ERROR);
    } else {
      schedule_retry(slot, attempt_ns);
    }
    return;
  }
  slot.device = std::move(*device);
  if (slot.device.channels().size() != slot.channels.size() || slot.channels.empty()) {
    ++slot.channel_generation;
    ++generation_;
  }
  slot.channels = slot.device.channels();
  slot.opened_ns = now_ns;
  slot.has_valid = false;
  slot.has_sequence = false;
  if (slot.reopening) ++slot.reopens;
  slot.reopening = false;
  std::string reason;
  slot.device.status(&reason);
  transition(slot, SlotStatus::Connecting, reason.empty() ? "opened" : "opened; " + reason);
}

// A failed open: wait backoff_initial_s first, then twice as long each time, up to the max.
void DeviceManager::schedule_retry(Slot& slot, uint64_t now_ns) {
  slot.backoff_s = slot.backoff_s <= 0 ? options_.backoff_initial_s : std::min(slot.backoff_s * 2, options_.backoff_max_s);
  slot.next_attempt_ns = now_ns + to_ns(slot.backoff_s);
  slot.reopening = true;
  transition(slot, SlotStatus::Reopening,
             fmt::format("{}; next attempt in {:.2f} s", slot.last_error, slot.backoff_s), DX_LOG_WARN);
}

// Reopening: ask the plugin's cheap present() every presence_poll_s; open at once when the
// hardware comes back, else on the back-off schedule (always, when present() cannot tell).
void DeviceManager::retry(Slot& slot, uint64_t now_ns) {
  if (now_ns >= slot.next_presence_ns) {
    slot.next_presence_ns = now_ns + to_ns(options_.presence_poll_s);
    const int present = host_.device_present(slot.spec.plugin, slot.spec.config);
    const bool came_back = present == 1 && slot.last_present == 0;
    slot.last_present = present;
    if (present == 0) {
      if (slot.reason.find("hardware not present") == std::string::npos) {
        transition(slot, SlotStatus::Reopening, "waiting: hardware not present (" + slot.last_error + ")");
      }
      return;
    }
    if (came_back) {
      log_(DX_LOG_INFO, fmt::format("device '{}' (id {}): hardware present again, reopening now", slot.spec.plugin, slot.id));
      try_open(slot, now_ns);
      return;
    }
  } else if (slot.last_present == 0) {
    return;
  }
  if (now_ns >= slot.next_attempt_ns) try_open(slot, now_ns);
}

// The device said it is gone (or threw): close it and reopen on the back-off schedule.
void DeviceManager::lose(Slot& slot, uint64_t now_ns, const std::string& reason) {
  close_device(slot, now_ns);
  ++slot.errors;
  slot.last_error = reason;
  slot.backoff_s = 0;
  slot.last_present = -1;
  slot.next_presence_ns = 0;
  schedule_retry(slot, now_ns);
}

void DeviceManager::note_arrivals(Slot& slot, uint64_t now_ns, uint64_t frames) {
  slot.arrivals.emplace_back(now_ns, frames);
  while (slot.arrivals.size() > 2 && slot.arrivals.front().first + kRateWindowNs < now_ns) slot.arrivals.pop_front();
}

void DeviceManager::drain(Slot& slot, uint64_t now_ns, std::vector<DeviceSample>& out) {
  const size_t first = out.size();
  uint64_t frames = 0;
  const size_t read_limit = options_.max_samples_per_poll + kReadCapacity;  // a plugin that never runs dry
  for (size_t total = 0; total < read_limit;) {
    ReadReport report = slot.device.read_batch(slot.buffer, 0);
    if (report.channels_changed) {
      slot.channels = slot.device.channels();
      ++slot.channel_generation;
      ++generation_;
      log_(DX_LOG_INFO, fmt::format("device '{}' (id {}): channels changed, now {}", slot.spec.plugin, slot.id,
                                    slot.channels.size()));
      if (channels_changed_) channels_changed_(slot.id, slot.channels);
    }
    if (report.outcome == ReadReport::Failed) {
      lose(slot, now_ns, "device lost: " + report.reason);
      break;
    }
    if (report.outcome == ReadReport::Rejected) {
      ++slot.errors;
      slot.last_error = "read returned garbage: " + report.reason;
      log_(DX_LOG_WARN, fmt::format("device '{}' (id {}): batch rejected: {}", slot.spec.plugin, slot.id, report.reason));
      if (slot.status != SlotStatus::Streaming) slot.reason = slot.last_error;
      break;
    }
    for (uint32_t i = 0; i < report.count; ++i) {
      const dx_sample& sample = slot.buffer[i];
      if (!slot.has_sequence || sample.sequence != slot.last_sequence) ++frames;
      slot.has_sequence = true;
      slot.last_sequence = sample.sequence;
      out.push_back(DeviceSample{slot.id, sample});
    }
    total += report.count;
    if (report.count < kReadCapacity) break;
  }
  const size_t got = out.size() - first;
  if (got > options_.max_samples_per_poll) {
    const size_t excess = got - options_.max_samples_per_poll;
    out.erase(out.begin() + static_cast<std::ptrdiff_t>(first), out.begin() + static_cast<std::ptrdiff_t>(first + excess));
    slot.dropped += excess;
  }
  if (out.size() == first) return;
  slot.samples += out.size() - first;
  slot.last_valid_ns = now_ns;
  slot.has_valid = true;
  note_arrivals(slot, now_ns, frames);
  if (slot.status != SlotStatus::Streaming) {
    std::string reason;
    slot.device.status(&reason);
    slot.ever_streamed = true;
    slot.backoff_s = 0;
    transition(slot, SlotStatus::Streaming, reason);
  }
}

// VRPN-style: nothing valid for stall_after_s marks the slot stalled; backoff_initial_s later
// the device is closed and reopened (unless samples came back meanwhile).
void DeviceManager::watchdog(Slot& slot, uint64_t now_ns) {
  if (!slot.device.is_open()) return;
  const uint64_t since = slot.has_valid ? slot.last_valid_ns : slot.opened_ns;
  const uint64_t silent_ns = now_ns > since ? now_ns - since : 0;
  if (slot.status == SlotStatus::Stalled) {
    if (now_ns < slot.next_attempt_ns) return;
    slot.device.close();
    slot.reopening = true;
    slot.last_present = -1;
    slot.next_presence_ns = 0;
    transition(slot, SlotStatus::Reopening, fmt::format("closed after {:.2f} s without a valid sample", to_s(silent_ns)));
    retry(slot, now_ns);
    return;
  }
  if (silent_ns < to_ns(options_.stall_after_s)) return;
  ++slot.errors;
  slot.last_error = fmt::format("no valid sample for {:.2f} s", to_s(silent_ns));
  slot.backoff_s = options_.backoff_initial_s;
  slot.next_attempt_ns = now_ns + to_ns(slot.backoff_s);
  transition(slot, SlotStatus::Stalled, slot.last_error, DX_LOG_WARN);
}

void DeviceManager::poll(uint64_t now_ns, std::vector<DeviceSample>& out) {
  const size_t first = out.size();
  collect_retired();
  for (auto& owned : slots_) {
    Slot& slot = *owned;
    switch (slot.status) {
      case SlotStatus::Connecting:
      case SlotStatus::Streaming:
      case SlotStatus::Stalled:
        drain(slot, now_ns, out);
        watchdog(slot, now_ns);
        if (now_ns >= slot.next_stats_ns) read_driver_stats(slot, now_ns);
        break;
      case SlotStatus::Reopening:
        if (slot.worker) {
          collect(slot, now_ns);  // like an open inside this poll: the first read is the next poll's
        } else {
          retry(slot, now_ns);
        }
        break;
      case SlotStatus::Failed:
      case SlotStatus::Closed: break;
    }
  }
  auto by_time = [](const DeviceSample& a, const DeviceSample& b) { return a.sample.timestamp_ns < b.sample.timestamp_ns; };
  const auto begin = out.begin() + static_cast<std::ptrdiff_t>(first);
  if (!std::is_sorted(begin, out.end(), by_time)) std::stable_sort(begin, out.end(), by_time);
}

std::vector<DeviceSnapshot> DeviceManager::snapshot(uint64_t now_ns) const {
  std::vector<DeviceSnapshot> list;
  for (const auto& owned : slots_) {
    const Slot& slot = *owned;
    DeviceSnapshot s;
    s.id = slot.id;
    s.name = slot.spec.plugin;
    s.spec = slot.spec.text();
    s.status = slot.status;
    s.reason = slot.reason;
    s.last_error = slot.last_error;
    s.channels = slot.channels;
    s.channel_generation = slot.channel_generation;
    s.samples = slot.samples;
    s.dropped = slot.dropped;
    s.errors = slot.errors;
    s.reopens = slot.reopens;
    s.driver_errors = slot.driver_errors_before + slot.driver_errors;
    s.driver_dropped = slot.driver_dropped_before + slot.driver_dropped;
    s.driver_priority = slot.driver_priority;
    s.ever_streamed = slot.ever_streamed;
    s.opening = slot.worker != nullptr;
    if (slot.has_valid) s.last_sample_age_s = to_s(now_ns > slot.last_valid_ns ? now_ns - slot.last_valid_ns : 0);
    // Frames over the span between the oldest and newest arrival (the oldest's own frames
    // arrived before the span began); 0 once arrivals are over a second old.
    if (slot.arrivals.size() >= 2 && slot.arrivals.back().first + kRateWindowNs >= now_ns) {
      uint64_t frames = 0;
      for (size_t i = 1; i < slot.arrivals.size(); ++i) frames += slot.arrivals[i].second;
      const uint64_t span = slot.arrivals.back().first - slot.arrivals.front().first;
      if (span > 0) s.rate_hz = static_cast<double>(frames) / to_s(span);
    }
    list.push_back(std::move(s));
  }
  return list;
}

Status DeviceManager::close(int id) {
  Slot* slot = find(id);
  if (slot == nullptr) return make_error("device id {}: no such device", id);
  retire_worker(*slot);
  close_device(*slot, 0);
  transition(*slot, SlotStatus::Closed, "closed by the host");
  return Status::Ok();
}

int DeviceManager::replace(int id, const DeviceSpec& spec, uint64_t now_ns) {
  Slot* slot = find(id);
  if (slot == nullptr) return -1;
  retire_worker(*slot);
  slot->device.close();
  log_(DX_LOG_INFO, fmt::format("device '{}' (id {}): replaced by \"{}\"", slot->spec.plugin, id, spec.text()));
  const SlotStatus before = slot->status;
  const uint32_t generation = slot->channel_generation;
  *slot = Slot{};
  slot->id = id;
  slot->spec = spec;
  slot->status = before;
  slot->channel_generation = generation;  // consumers compare generations: keep it growing
  start(*slot, now_ns);
  return id;
}

// "errors=N dropped=M" from the kit's drivers; other words in the reply are ignored.
void DeviceManager::read_driver_stats(Slot& slot, uint64_t now_ns) {
  slot.next_stats_ns = now_ns + kStatsIntervalNs;
  if (!slot.driver_has_stats || !slot.device.is_open()) return;
  const CommandReply reply = slot.device.command("stats", "");
  if (reply.result == DX_NOT_SUPPORTED) {
    slot.driver_has_stats = false;
    return;
  }
  if (reply.result != DX_OK) return;
  unsigned long long errors = 0, dropped = 0;
  if (std::sscanf(reply.reply.c_str(), "errors=%llu dropped=%llu", &errors, &dropped) == 2) {
    slot.driver_errors = errors;
    slot.driver_dropped = dropped;
  }
  const CommandReply priority = slot.device.command("priority", "");
  if (priority.result == DX_OK) slot.driver_priority = priority.reply;
}

// Closes the slot's device, keeping its driver counters.
void DeviceManager::close_device(Slot& slot, uint64_t now_ns) {
  if (slot.device.is_open()) read_driver_stats(slot, now_ns);
  slot.driver_errors_before += slot.driver_errors;
  slot.driver_dropped_before += slot.driver_dropped;
  slot.driver_errors = slot.driver_dropped = 0;
  slot.device.close();
}

// "id 2, id 5" for the slots with a background open in flight, and the closed or replaced
// slots' opens not yet returned; "" when none.
std::string DeviceManager::opens_in_flight() {
  collect_retired();
  std::string list;
  for (const auto& slot : slots_) {
    if (slot->worker) list += fmt::format("{}id {}", list.empty() ? "" : ", ", slot->id);
  }
  if (!retired_.empty())
    list += fmt::format("{}{}", list.empty() ? "" : ", ",
                        retired_.size() == 1 ? std::string("1 open of a closed slot")
                                             : fmt::format("{} opens of closed slots", retired_.size()));
  return list;
}

void DeviceManager::refresh_driver_stats(uint64_t now_ns) {
  for (auto& slot : slots_) read_driver_stats(*slot, now_ns);
}

CommandReply DeviceManager::command(int id, std::string_view name, std::string_view args) {
  Slot* slot = find(id);
  if (slot == nullptr) return {DX_NOT_FOUND, fmt::format("device id {}: no such device", id)};
  if (!slot->device.is_open()) {
    return {DX_ERROR, fmt::format("device '{}' (id {}) is {}, not open", slot->spec.plugin, id, to_string(slot->status))};
  }
  return slot->device.command(name, args);
}

Status DeviceManager::reload_plugin(std::string_view plugin) {
  std::string open;
  for (const auto& slot : slots_) {
    if (slot->spec.plugin == plugin && slot->device.is_open()) {
      open += fmt::format("{}id {}", open.empty() ? "" : ", ", slot->id);
    }
  }
  if (!open.empty()) {
    return make_error("cannot reload plugin '{}': its device{} ({}) {} open; close {} first", plugin,
                      open.find(',') == std::string::npos ? "" : "s", open,
                      open.find(',') == std::string::npos ? "is" : "are",
                      open.find(',') == std::string::npos ? "it" : "them");
  }
  // A background open reads the host's plugin table, which a reload changes: not meanwhile.
  if (const std::string opening = opens_in_flight(); !opening.empty()) {
    return make_error("cannot reload plugin '{}' while a device is being opened in the background ({}); try again "
                      "when it is done",
                      plugin, opening);
  }
  if (Status status = host_.reload(plugin); !status) return status;
  log_(DX_LOG_INFO, fmt::format("plugin '{}' reloaded", plugin));
  for (auto& slot : slots_) {
    // Slots that failed on the old code get one more chance on the next poll.
    if (slot->spec.plugin == plugin && slot->status == SlotStatus::Failed) {
      slot->backoff_s = 0;
      slot->next_attempt_ns = 0;
      slot->reopening = true;
      transition(*slot, SlotStatus::Reopening, "plugin reloaded");
    }
  }
  return Status::Ok();
}

}  // namespace dx

// The fault soak's run loop and its report (fault_soak.hpp).
#include "fault_soak.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "deixis/device/device_manager.hpp"
#include "support/isolated_host.hpp"

namespace dx::test {
namespace {

constexpr uint64_t kSettledNs = 2000000000ull;  // an outage over for this long must have recovered

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * double(v.size() - 1) + 0.5))];
}

// Per unit: the outages whose hardware is back but whose unit has not delivered since, and the
// gaps between good samples while the hardware was up all along (the byte faults' cost).
struct RecoveryClock {
  std::vector<std::deque<uint64_t>> pending;  // back_ns, oldest first
  std::vector<uint64_t> last_good_ns, line_changed_ns;
  explicit RecoveryClock(size_t units, uint64_t start_ns)
      : pending(units), last_good_ns(units, start_ns), line_changed_ns(units, 0) {}
  // A good sample of `unit`, received by the driver at sample_ns, returned by a poll at now_ns.
  void sample(size_t unit, uint64_t sample_ns, uint64_t now_ns, UnitFigures& figures) {
    note_gap(unit, now_ns, figures);
    last_good_ns[unit] = now_ns;
    auto& queue = pending[unit];
    while (!queue.empty() && sample_ns >= queue.front()) {
      figures.recovery_s.push_back(double(now_ns - queue.front()) * 1e-9);
      queue.pop_front();
    }
  }
  // The unit's hardware goes away again: an outage not recovered from yet either had less than
  // a second (interrupted: no verdict) or has already taken longer than the target (its time
  // so far is recorded, a lower bound).
  void interrupt(size_t unit, uint64_t now_ns, UnitFigures& figures) {
    for (uint64_t back : pending[unit]) {
      const double waited = double(now_ns - back) * 1e-9;
      if (waited < 1.0) {
        ++figures.interrupted;
      } else {
        figures.recovery_s.push_back(waited);
      }
    }
    pending[unit].clear();
  }
  void note_gap(size_t unit, uint64_t now_ns, UnitFigures& figures) const {
    if (line_changed_ns[unit] >= last_good_ns[unit]) return;  // an outage began or ended meanwhile
    figures.max_gap_s = std::max(figures.max_gap_s, double(now_ns - last_good_ns[unit]) * 1e-9);
  }
  void finish(uint64_t now_ns, std::vector<UnitFigures>& units) const {
    for (size_t u = 0; u < pending.size(); ++u) {
      note_gap(u, now_ns, units[u]);
      for (uint64_t back : pending[u]) units[u].unrecovered += back + kSettledNs < now_ns ? 1 : 0;
    }
  }
};

std::unique_ptr<FaultRig> make_rig(const FaultSoakOptions& o, std::vector<FaultInjector*> injectors) {
  if (o.driver == "threespace") return make_threespace_rig(o, std::move(injectors));
  if (o.driver == "glove5dt") return make_glove5dt_rig(o, std::move(injectors));
  if (o.driver == "slimevr") return make_slimevr_rig(o, std::move(injectors));
  return nullptr;
}

ProbeCounters probe_counters(const DeviceManager& devices, uint64_t now_ns, std::string& statuses) {
  ProbeCounters c;
  uint64_t most = 0;
  for (const DeviceSnapshot& s : devices.snapshot(now_ns)) {
    c.errors += s.errors + s.driver_errors;  // as `deixis devices probe` prints them
    c.driver_errors += s.driver_errors;
    c.reopens += s.reopens;
    c.dropped += s.dropped + s.driver_dropped;
    if (s.errors + s.driver_errors >= most && !s.last_error.empty()) {
      most = s.errors + s.driver_errors;
      c.last_error = s.last_error;
    }
    statuses += (statuses.empty() ? "" : ",") + std::string(to_string(s.status));
  }
  return c;
}

// Flips each unit's hardware to what its schedule says; an outage that ends is stamped with
// the moment the hardware really was back.
void drive_faults(FaultRig& rig, std::vector<std::unique_ptr<FaultInjector>>& faults,
                  std::vector<FaultInjector::Line>& lines, RecoveryClock& clock, std::vector<UnitFigures>& units,
                  double& longest_switch_s) {
  for (size_t u = 0; u < faults.size(); ++u) {
    const FaultInjector::Line want = faults[u]->line(monotonic_now_ns());
    if (want == lines[u]) continue;
    if (lines[u] == FaultInjector::Line::Up) {
      clock.note_gap(u, monotonic_now_ns(), units[u]);
      clock.interrupt(u, monotonic_now_ns(), units[u]);
    }
    clock.line_changed_ns[u] = monotonic_now_ns();
    const uint64_t switching = monotonic_now_ns();
    rig.set_line(u, want);
    longest_switch_s = std::max(longest_switch_s, double(monotonic_now_ns() - switching) * 1e-9);
    lines[u] = want;
    if (want != FaultInjector::Line::Up) continue;
    const uint64_t back = monotonic_now_ns();
    faults[u]->back_up(back);
    clock.pending[u].push_back(back);
  }
}

}  // namespace

uint64_t monotonic_now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return uint64_t(t.tv_sec) * 1000000000ull + uint64_t(t.tv_nsec);
}

std::string fault_link_path(const std::string& driver, size_t unit) {
  return "/tmp/deixis_fault_" + driver + "_" + std::to_string(::getpid()) + "_" + std::to_string(unit);
}

Result<FaultSoakReport> run_fault_soak(const FaultSoakOptions& o) {
  const std::string plugin = o.plugin_dir + "/" + o.driver + ".so";
  PluginHost host(isolated_host_options());
  if (const PluginRecord& record = host.load(plugin); record.status != PluginStatus::Ok) {
    return make_error("{}: {}", plugin, record.reason);
  }
  const uint64_t start = monotonic_now_ns();
  std::vector<std::unique_ptr<FaultInjector>> faults;
  std::vector<FaultInjector*> raw;
  for (int u = 0; u < o.units; ++u) {
    faults.push_back(std::make_unique<FaultInjector>(o.seed * 1000003ull + uint64_t(u), o.plan, start));
    if (o.every_kind_first) {
      for (size_t k = 0; k < kFaultKinds; ++k) faults.back()->inject_now(static_cast<Fault>((k + size_t(u)) % kFaultKinds));
    }
    raw.push_back(faults.back().get());
  }
  std::unique_ptr<FaultRig> rig = make_rig(o, raw);
  if (!rig) return make_error("unknown driver '{}' (threespace, glove5dt, slimevr)", o.driver);

  FaultSoakReport report;
  report.options = o;
  report.units.resize(static_cast<size_t>(o.units));
  {
    DeviceManager devices(host, WatchdogOptions{}, [](dx_log_level, const std::string&) {});
    std::map<int, size_t> spec_of;  // device id -> spec index
    const std::vector<std::string> specs = rig->specs();
    for (size_t i = 0; i < specs.size(); ++i) spec_of[devices.open(*DeviceSpec::parse(specs[i]), monotonic_now_ns())] = i;
    std::vector<FaultInjector::Line> lines(faults.size(), FaultInjector::Line::Up);
    RecoveryClock clock(faults.size(), start);
    std::vector<DeviceSample> samples;
    const uint64_t end = start + static_cast<uint64_t>(o.seconds * 1e9);
    const auto interval = std::chrono::microseconds(static_cast<int64_t>(o.poll_interval_s * 1e6));
    for (uint64_t now = start; now < end; now = monotonic_now_ns()) {
      drive_faults(*rig, faults, lines, clock, report.units, report.longest_switch_s);
      samples.clear();
      const uint64_t polling = monotonic_now_ns();
      devices.poll(now, samples);
      report.longest_poll_s = std::max(report.longest_poll_s, double(monotonic_now_ns() - polling) * 1e-9);
      for (const DeviceSample& s : samples) {
        const int unit = rig->unit_of(spec_of[s.device_id], s.sample);
        if (unit < 0 || unit >= o.units) continue;
        ++report.units[static_cast<size_t>(unit)].samples;
        clock.sample(static_cast<size_t>(unit), s.sample.timestamp_ns, now, report.units[static_cast<size_t>(unit)]);
      }
      std::this_thread::sleep_for(interval);
    }
    const uint64_t now = monotonic_now_ns();
    devices.refresh_driver_stats(now);
    report.probe = probe_counters(devices, now, report.final_status);
    clock.finish(now, report.units);
    report.wall_s = double(now - start) * 1e-9;
  }
  rig.reset();  // emulators stop after the devices closed
  for (size_t u = 0; u < faults.size(); ++u) {
    report.units[u].intact_sent = faults[u]->intact_packets();
    report.units[u].injected = faults[u]->injected();
  }
  return report;
}

uint64_t FaultSoakReport::samples() const {
  uint64_t n = 0;
  for (const UnitFigures& u : units) n += u.samples;
  return n;
}

std::vector<double> FaultSoakReport::recoveries() const {
  std::vector<double> all;
  for (const UnitFigures& u : units) all.insert(all.end(), u.recovery_s.begin(), u.recovery_s.end());
  return all;
}

uint64_t FaultSoakReport::outages() const {
  const auto kinds = injected();
  return kinds[size_t(Fault::Silence)] + kinds[size_t(Fault::Unplug)];
}

double FaultSoakReport::max_gap_s() const {
  double gap = 0;
  for (const UnitFigures& u : units) gap = std::max(gap, u.max_gap_s);
  return gap;
}

uint64_t FaultSoakReport::unrecovered() const {
  uint64_t n = 0;
  for (const UnitFigures& u : units) n += u.unrecovered;
  return n;
}

std::array<uint64_t, kFaultKinds> FaultSoakReport::injected() const {
  std::array<uint64_t, kFaultKinds> sum{};
  for (const UnitFigures& u : units) {
    for (size_t k = 0; k < kFaultKinds; ++k) sum[k] += u.injected[k];
  }
  return sum;
}

std::string FaultSoakReport::json() const {
  nlohmann::ordered_json j;
  j["driver"] = options.driver;
  j["seed"] = options.seed;
  j["units"] = options.units;
  j["rate_hz"] = options.rate_hz;
  j["seconds"] = wall_s;
  nlohmann::ordered_json kinds;
  const auto counts = injected();
  for (size_t k = 0; k < kFaultKinds; ++k) kinds[fault_name(static_cast<Fault>(k))] = counts[k];
  j["injected"] = kinds;
  for (const UnitFigures& u : units) {
    j["per_unit"].push_back({{"intact_sent", u.intact_sent}, {"samples", u.samples},
                             {"outages", u.injected[size_t(Fault::Silence)] + u.injected[size_t(Fault::Unplug)]},
                             {"unrecovered", u.unrecovered}, {"interrupted", u.interrupted},
                             {"max_gap_while_up_s", u.max_gap_s}});
  }
  j["samples"] = samples();
  j["max_gap_while_up_s"] = max_gap_s();
  const std::vector<double> r = recoveries();
  j["outages"] = outages();
  j["recovered"] = r.size();
  j["unrecovered"] = unrecovered();
  uint64_t interrupted = 0;
  for (const UnitFigures& u : units) interrupted += u.interrupted;
  j["interrupted"] = interrupted;
  j["recovery_s"] = {{"median", percentile(r, 0.5)}, {"p95", percentile(r, 0.95)},
                     {"max", r.empty() ? 0.0 : *std::max_element(r.begin(), r.end())},
                     {"over_1s", std::count_if(r.begin(), r.end(), [](double s) { return s >= 1.0; })}};
  j["probe"] = {{"errors", probe.errors}, {"driver_errors", probe.driver_errors}, {"reopens", probe.reopens},
                {"dropped", probe.dropped}, {"last_error", probe.last_error}};
  j["longest_switch_s"] = longest_switch_s;
  j["longest_poll_s"] = longest_poll_s;
  j["final_status"] = final_status;
  return j.dump();
}

}  // namespace dx::test

// Devices under faults (issue 13): the real driver plugin, loaded by a PluginHost and kept
// alive by the engine's DeviceManager (watchdog, reopen, presence polling: the path
// `deixis run` and `deixis devices probe` use), reads emulated hardware whose streams a
// FaultInjector per unit damages (tests/support/fault_injector.hpp). It measures what the
// host gets: samples per unit, the error counters the probe prints, and the recovery time of
// every outage (hardware back -> the first good sample of that unit in a poll).
//
// Used by the long-run tool (device_fault_soak.cpp) and the short ctest (device_fault_test.cpp).
#ifndef DEIXIS_TESTS_DEVICE_FAULT_SOAK_HPP
#define DEIXIS_TESTS_DEVICE_FAULT_SOAK_HPP

#include <deixis/plugin.h>

#include <array>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "deixis/core/error.hpp"
#include "support/fault_injector.hpp"

namespace dx::test {

struct FaultSoakOptions {
  std::string driver;  // threespace | glove5dt | slimevr
  double seconds = 600;
  int units = 5;
  double rate_hz = 120;
  uint64_t seed = 1;
  FaultPlan plan;
  bool every_kind_first = false;  // each unit starts with one fault of every kind, in turn
  double poll_interval_s = 0.004;  // how often the host polls (an app frame is 8..16 ms)
  std::string plugin_dir = DEIXIS_PLUGIN_DIR;
};

struct UnitFigures {
  uint64_t intact_sent = 0;  // packets that left the emulator undamaged
  uint64_t samples = 0;      // good samples the host received for this unit
  std::array<uint64_t, kFaultKinds> injected{};
  std::vector<double> recovery_s;  // per outage: back -> first good sample
  uint64_t unrecovered = 0;        // outages over for more than 2 s with no good sample since
  uint64_t interrupted = 0;        // the next outage began less than 1 s after this one ended, before a sample
  double max_gap_s = 0;            // longest time without a good sample while the hardware was up
};

// What the probe prints for each device slot, summed over the slots.
struct ProbeCounters {
  uint64_t errors = 0;  // the probe's "errors" (host errors + driver_errors)
  uint64_t driver_errors = 0;
  uint64_t reopens = 0;
  uint64_t dropped = 0;
  std::string last_error;  // of the slot with the most errors
};

struct FaultSoakReport {
  FaultSoakOptions options;
  double wall_s = 0;
  std::vector<UnitFigures> units;
  ProbeCounters probe;
  std::string final_status;  // each slot's status at the end, comma-separated
  // The longest the host loop spent switching a unit's hardware (an unplug or replug runs on
  // it): while it does, no device is polled, so every unit's gap and recovery grow with it.
  double longest_switch_s = 0;
  double longest_poll_s = 0;  // the longest DeviceManager::poll: a stall there is every unit's gap
  uint64_t samples() const;
  uint64_t outages() const;
  std::vector<double> recoveries() const;  // all units
  uint64_t unrecovered() const;
  double max_gap_s() const;
  std::array<uint64_t, kFaultKinds> injected() const;
  std::string json() const;
};

// The emulated hardware of one driver: its units, the device specs that open them, and the
// switch the controller flips for outages.
class FaultRig {
 public:
  virtual ~FaultRig() = default;
  virtual std::vector<std::string> specs() const = 0;
  // The unit a sample of the spec_index-th device counts for; -1: not a unit's frame (a
  // second channel of the same frame, a stall marker).
  virtual int unit_of(size_t spec_index, const dx_sample& sample) const = 0;
  // Puts unit `unit` into `line` (returns once it is so: a replugged port exists again).
  virtual void set_line(size_t unit, FaultInjector::Line line) = 0;
};

// set_line for a serial emulator with set_silent(), unplug() and replug(): `unplugged` holds
// the units whose port is gone, so Up replugs only those.
template <class Emulator>
void set_serial_line(Emulator& emulator, size_t unit, FaultInjector::Line line, std::set<size_t>& unplugged) {
  switch (line) {
    case FaultInjector::Line::Up:
      if (unplugged.erase(unit) != 0) emulator.replug();
      emulator.set_silent(false);
      break;
    case FaultInjector::Line::Silent: emulator.set_silent(true); break;
    case FaultInjector::Line::Unplugged:
      emulator.unplug();
      unplugged.insert(unit);
      break;
  }
}

// One rig per driver; each unit's packets go through injectors[unit].
std::unique_ptr<FaultRig> make_threespace_rig(const FaultSoakOptions& options, std::vector<FaultInjector*> injectors);
std::unique_ptr<FaultRig> make_glove5dt_rig(const FaultSoakOptions& options, std::vector<FaultInjector*> injectors);
std::unique_ptr<FaultRig> make_slimevr_rig(const FaultSoakOptions& options, std::vector<FaultInjector*> injectors);

// Runs the soak; an error when the plugin cannot be loaded or a driver is unknown.
Result<FaultSoakReport> run_fault_soak(const FaultSoakOptions& options);

uint64_t monotonic_now_ns();
// A path for pty links unique to this process and driver.
std::string fault_link_path(const std::string& driver, size_t unit);

}  // namespace dx::test

#endif  // DEIXIS_TESTS_DEVICE_FAULT_SOAK_HPP

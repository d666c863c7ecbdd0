// Faults for device emulators (issue 13, "devices under faults"): a seeded schedule, one per
// emulated unit, that damages the unit's stream the way cables, radios and flaky firmware do.
//
//   byte faults, on the next streamed packet(s):
//     garbage   random bytes (or, over UDP, a random datagram) before the packet
//     bit_flip  one to three bits of the packet flipped
//     truncate  the packet cut short (the rest never sent)
//     burst     several packets held back, then sent at once
//   outages, for a while (the "hardware" is gone, then back):
//     silence   the unit sends nothing (and answers nothing)
//     unplug    the port disappears and reappears (a pty closed, its link removed and made
//               again at the same path; a UDP tracker stopped and restarted on a new port)
//
// The emulator's stream thread passes every packet through shape(); a controller thread asks
// line() what the hardware should be now, switches the emulator accordingly and, once it is
// back, calls back_up() with the time it really was back: that is where recovery is measured
// from. Thread-safe (one mutex); the same seed gives the same schedule of kinds and lengths.
#ifndef DEIXIS_TEST_SUPPORT_FAULT_INJECTOR_HPP
#define DEIXIS_TEST_SUPPORT_FAULT_INJECTOR_HPP

#include <array>
#include <cstdint>
#include <mutex>
#include <optional>
#include <random>
#include <vector>

namespace dx::test {

enum class Fault { Garbage, BitFlip, Truncate, Burst, Silence, Unplug };
constexpr size_t kFaultKinds = 6;
inline const char* fault_name(Fault f) {
  constexpr const char* names[kFaultKinds] = {"garbage", "bit_flip", "truncate", "burst", "silence", "unplug"};
  return names[static_cast<size_t>(f)];
}

struct FaultPlan {
  double mean_interval_s = 2.0;  // mean time from one fault of a unit to its next (exponential)
  double min_outage_s = 0.3;     // silence and unplug last this long ...
  double max_outage_s = 3.0;     // ... to this (uniform): beyond the host's 2 s stall watchdog
  size_t max_garbage = 48;       // garbage bytes (1..max)
  size_t max_burst = 8;          // packets in a burst (3..max)
  // Relative weights of garbage, bit_flip, truncate, burst, silence, unplug.
  std::array<double, kFaultKinds> weights = {3, 3, 3, 2, 1, 1};
};

// An outage as it happened: gone at begin_ns, back at back_ns (CLOCK_MONOTONIC).
struct Outage {
  Fault kind = Fault::Silence;
  uint64_t begin_ns = 0;
  uint64_t back_ns = 0;
};

class FaultInjector {
 public:
  enum class Line { Up, Silent, Unplugged };
  using Chunks = std::vector<std::vector<uint8_t>>;  // what to write: bytes (serial) or datagrams (UDP)

  FaultInjector(uint64_t seed, FaultPlan plan, uint64_t start_ns) : rng_(seed), plan_(plan) {
    next_fault_ns_ = start_ns + gap_ns();
    next_forced_ns_ = start_ns + kForcedStartNs;
  }

  // One packet about to be sent at now_ns: appends what goes out instead (nothing while a
  // burst holds it back). Counts the packets that leave intact.
  void shape(std::vector<uint8_t> packet, uint64_t now_ns, Chunks& out) {
    std::lock_guard lock(mutex_);
    advance(now_ns);
    if (!garbage_.empty()) out.push_back(std::move(garbage_));
    garbage_.clear();
    bool intact = true;
    if (flips_ > 0 && !packet.empty()) {
      for (; flips_ > 0; --flips_) packet[below(packet.size())] ^= uint8_t(1u << below(8));
      intact = false;
    }
    if (truncate_ && packet.size() > 1) {
      packet.resize(1 + below(packet.size() - 1));
      truncate_ = false;
      intact = false;
    }
    if (intact) ++intact_packets_;
    held_.push_back(std::move(packet));
    if (hold_ > 0) {
      --hold_;
      return;
    }
    for (auto& p : held_) out.push_back(std::move(p));
    held_.clear();
  }

  // What the hardware should be at now_ns (starts the outages the schedule says are due).
  Line line(uint64_t now_ns) {
    std::lock_guard lock(mutex_);
    advance(now_ns);
    if (outage_ && now_ns < outage_end_ns_) return outage_->kind == Fault::Unplug ? Line::Unplugged : Line::Silent;
    return Line::Up;
  }
  // The controller brought the unit back at back_ns: the outage is over.
  void back_up(uint64_t back_ns) {
    std::lock_guard lock(mutex_);
    if (!outage_) return;
    outage_->back_ns = back_ns;
    outages_.push_back(*outage_);
    outage_.reset();
    next_fault_ns_ = back_ns + gap_ns();
    next_forced_ns_ = back_ns + kForcedSettleNs;
  }

  std::array<uint64_t, kFaultKinds> injected() const {
    std::lock_guard lock(mutex_);
    return injected_;
  }
  uint64_t intact_packets() const {
    std::lock_guard lock(mutex_);
    return intact_packets_;
  }
  std::vector<Outage> outages() const {
    std::lock_guard lock(mutex_);
    return outages_;
  }
  // Queues a fault (tests that must see every kind). Queued faults start one after the other,
  // the first kForcedStartNs after construction (the driver's handshake is done) and each
  // after an outage kForcedSettleNs after the hardware is back (its recovery is measured).
  void inject_now(Fault kind) {
    std::lock_guard lock(mutex_);
    forced_.push_back(kind);
  }

 private:
  size_t below(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }
  uint64_t gap_ns() {
    return static_cast<uint64_t>(std::exponential_distribution<double>(1.0 / plan_.mean_interval_s)(rng_) * 1e9);
  }

  // Starts every fault whose time has come (mutex held). No new fault during an outage.
  void advance(uint64_t now_ns) {
    while (!outage_) {
      const bool forced = !forced_.empty() && now_ns >= next_forced_ns_;
      if (!forced && !(plan_.mean_interval_s > 0 && now_ns >= next_fault_ns_)) return;
      Fault kind;
      if (forced) {
        kind = forced_.front();
        forced_.erase(forced_.begin());
      } else {
        std::discrete_distribution<size_t> pick(plan_.weights.begin(), plan_.weights.end());
        kind = static_cast<Fault>(pick(rng_));
        next_fault_ns_ = now_ns + gap_ns();
      }
      start(kind, now_ns);
    }
  }

  void start(Fault kind, uint64_t now_ns) {
    ++injected_[static_cast<size_t>(kind)];
    switch (kind) {
      case Fault::Garbage:
        garbage_.resize(1 + below(plan_.max_garbage));
        for (uint8_t& b : garbage_) b = static_cast<uint8_t>(below(256));
        break;
      case Fault::BitFlip: flips_ = static_cast<int>(1 + below(3)); break;
      case Fault::Truncate: truncate_ = true; break;
      case Fault::Burst: hold_ = 2 + below(plan_.max_burst - 2); break;
      case Fault::Silence:
      case Fault::Unplug: {
        const double length = std::uniform_real_distribution<double>(plan_.min_outage_s, plan_.max_outage_s)(rng_);
        held_.clear();  // a burst in progress dies with the hardware: nothing stale after it is back
        hold_ = 0;
        outage_ = Outage{kind, now_ns, 0};
        outage_end_ns_ = now_ns + static_cast<uint64_t>(length * 1e9);
        break;
      }
    }
  }

  mutable std::mutex mutex_;
  std::mt19937_64 rng_;
  FaultPlan plan_;
  static constexpr uint64_t kForcedStartNs = 500000000ull;
  static constexpr uint64_t kForcedSettleNs = 1000000000ull;
  uint64_t next_fault_ns_ = 0;
  uint64_t next_forced_ns_ = 0;
  std::vector<Fault> forced_;
  std::vector<uint8_t> garbage_;
  int flips_ = 0;
  bool truncate_ = false;
  size_t hold_ = 0;
  Chunks held_;
  std::optional<Outage> outage_;
  uint64_t outage_end_ns_ = 0;
  std::vector<Outage> outages_;
  std::array<uint64_t, kFaultKinds> injected_{};
  uint64_t intact_packets_ = 0;
};

}  // namespace dx::test

#endif  // DEIXIS_TEST_SUPPORT_FAULT_INJECTOR_HPP

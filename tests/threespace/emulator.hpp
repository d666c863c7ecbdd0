// The device side of Yost Labs 3-Space sensors (firmware 2.x binary protocol) on a
// pseudo-terminal, for driver tests and the soak: one wired unit, or several logical ids behind
// a wireless dongle. It answers commands, streams the tared orientation quaternion at each
// unit's interval with the response header the host set, and injects faults on request
// (garbage bytes, a wrong checksum, a truncated packet, silence, an unplugged port).
//
// Written from the protocol (docs/devices/threespace.md), independently of the plugin's codec,
// so an encoding mistake in the codec cannot hide behind the same mistake here.
#ifndef DEIXIS_TEST_THREESPACE_EMULATOR_HPP
#define DEIXIS_TEST_THREESPACE_EMULATOR_HPP

#include <fcntl.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "support/pty.hpp"

namespace dx::test {

class ThreeSpaceEmulator {
 public:
  struct Options {
    std::string link;                   // stable path of the port (replug keeps it)
    std::vector<uint8_t> ids;           // logical ids behind a dongle; empty: one wired unit
    std::string firmware = "25Apr2013A00";  // the 12-byte answer to 0xDF (a 2.x build date)
    bool answer_version = true;
    int version_delay_ms = 0;           // a slow unit: each answer to 0xDF leaves this much later
  };

  // One command as the emulator decoded it (start byte, logical id or -1, command, parameters).
  struct Received {
    uint8_t start = 0;
    int id = -1;
    uint8_t command = 0;
    std::vector<uint8_t> params;
    std::vector<uint8_t> raw;
  };

  explicit ThreeSpaceEmulator(Options options)
      : options_(std::move(options)), pty_(options_.link), units_(options_.ids.empty() ? 1 : options_.ids.size()) {
    for (size_t i = 0; i < units_.size(); ++i) units_[i].id = options_.ids.empty() ? 0 : options_.ids[i];
    make_non_blocking();
    thread_ = std::thread([this] { run(); });
  }
  ~ThreeSpaceEmulator() {
    stop_ = true;
    thread_.join();
  }
  ThreeSpaceEmulator(const ThreeSpaceEmulator&) = delete;
  ThreeSpaceEmulator& operator=(const ThreeSpaceEmulator&) = delete;

  const std::string& port() const { return pty_.port(); }

  std::vector<Received> received() const {
    std::lock_guard lock(mutex_);
    return received_;
  }
  // Every byte the host wrote, in order.
  std::vector<uint8_t> raw_input() const {
    std::lock_guard lock(mutex_);
    return raw_input_;
  }
  void clear_received() {
    std::lock_guard lock(mutex_);
    received_.clear();
    raw_input_.clear();
  }
  // Waits (polling, generously) until `ready` holds; false on timeout.
  static bool wait_until(const std::function<bool()>& ready, int timeout_ms) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (!ready()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }
  bool all_streaming() const {
    std::lock_guard lock(mutex_);
    for (const Unit& u : units_) {
      if (!streams(u)) return false;
    }
    return true;
  }
  // Valid quaternion packets sent by unit i (faulty ones not counted).
  uint64_t sent(size_t unit) const {
    std::lock_guard lock(mutex_);
    return units_[unit].sent;
  }
  uint64_t ticks() const { return ticks_; }
  uint32_t interval_us(size_t unit) const {
    std::lock_guard lock(mutex_);
    return units_[unit].interval_us;
  }
  uint64_t tares(size_t unit) const {
    std::lock_guard lock(mutex_);
    return units_[unit].tares;
  }

  // Faults, applied to the next streamed output.
  void inject_garbage(std::vector<uint8_t> bytes) {
    std::lock_guard lock(mutex_);
    garbage_ = std::move(bytes);
  }
  void corrupt_next_checksum() { corrupt_next_ = true; }
  void truncate_next(size_t keep) { truncate_keep_ = static_cast<int>(keep); }
  // Silent: nothing at all is written (no stream, no answers).
  void set_silent(bool silent) { silent_ = silent; }
  void unplug() {
    std::lock_guard lock(mutex_);
    pty_.unplug();
    for (Unit& u : units_) u.streaming = false;
    dongle_streaming_ = false;
  }
  void replug() {
    std::lock_guard lock(mutex_);
    pty_.replug();
    make_non_blocking();
    input_.clear();
  }
  // Every streamed packet goes through `filter` (e.g. a FaultInjector's shape), which appends
  // what is written instead: nothing, several chunks, damaged bytes. Set it before streaming.
  using PacketFilter = std::function<void(size_t unit, std::vector<uint8_t> packet, std::vector<std::vector<uint8_t>>& out)>;
  void set_packet_filter(PacketFilter filter) {
    std::lock_guard lock(mutex_);
    filter_ = std::move(filter);
  }
  void set_firmware(std::string firmware) {
    std::lock_guard lock(mutex_);
    options_.firmware = std::move(firmware);
  }

  static uint64_t monotonic_us() {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return uint64_t(now.tv_sec) * 1000000ull + uint64_t(now.tv_nsec) / 1000;
  }

 private:
  struct Unit {
    uint8_t id = 0;
    bool streaming = false;
    bool slot_quaternion = false;
    uint32_t interval_us = 0;
    uint64_t next_us = 0;
    uint64_t sent = 0;
    uint64_t tares = 0;
  };

  // A host that stops reading must never block the emulator (bytes are dropped instead).
  void make_non_blocking() { ::fcntl(pty_.master(), F_SETFL, ::fcntl(pty_.master(), F_GETFL) | O_NONBLOCK); }

  bool logical() const { return !options_.ids.empty(); }
  bool streams(const Unit& u) const { return u.streaming && u.slot_quaternion && (!logical() || dongle_streaming_); }

  static size_t param_length(uint8_t command) {
    switch (command) {
      case 0x50: return 8;
      case 0x52: return 12;
      case 0xDB:
      case 0xDD: return 4;
      default: return 0;
    }
  }
  static uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }
  static void put32(std::vector<uint8_t>& out, uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(uint8_t(v >> shift));
  }

  void run() {
    while (!stop_) {
      const uint64_t now = monotonic_us();
      const int wait_ms = static_cast<int>(std::min<uint64_t>(5, (next_due_us(now) - now + 999) / 1000));
      {
        std::unique_lock lock(mutex_);
        if (!pty_.plugged()) {
          lock.unlock();
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          continue;
        }
        read_commands(0);
      }
      poll_input(wait_ms);
      std::lock_guard lock(mutex_);
      if (pty_.plugged()) write_delayed(monotonic_us());
      if (pty_.plugged()) stream_due(monotonic_us());
    }
  }

  uint64_t next_due_us(uint64_t now) {
    std::lock_guard lock(mutex_);
    uint64_t next = now + 5000;
    for (const Unit& u : units_) {
      if (streams(u)) next = std::min(next, std::max(u.next_us, now));
    }
    return next;
  }

  void poll_input(int timeout_ms) {
    int fd;
    {
      std::lock_guard lock(mutex_);
      if (!pty_.plugged()) return;
      fd = pty_.master();
    }
    pollfd p{fd, POLLIN, 0};
    if (timeout_ms > 0) ::poll(&p, 1, timeout_ms);  // a closed fd after unplug just returns at once
  }

  // Reads and handles whatever the host wrote (mutex held).
  void read_commands(int timeout_ms) {
    std::vector<uint8_t> bytes = pty_.read(timeout_ms);
    if (bytes.empty()) return;
    raw_input_.insert(raw_input_.end(), bytes.begin(), bytes.end());
    input_.insert(input_.end(), bytes.begin(), bytes.end());
    size_t used = 0;
    while (true) {
      const size_t n = decode_one(used);
      if (n == 0) break;
      used += n;
    }
    input_.erase(input_.begin(), input_.begin() + static_cast<std::ptrdiff_t>(used));
  }

  // Decodes one command at input_[at]; returns the bytes it used, 0 when more are needed.
  size_t decode_one(size_t at) {
    if (at >= input_.size()) return 0;
    const uint8_t start = input_[at];
    if (start < 0xF7 || start > 0xFA) return 1;  // not a start byte: skipped, like the sensor
    const bool with_id = start == 0xF8 || start == 0xFA;
    const size_t head = with_id ? 3 : 2;
    if (input_.size() - at < head) return 0;
    const uint8_t command = input_[at + head - 1];
    const size_t total = head + param_length(command) + 1;
    if (input_.size() - at < total) return 0;
    unsigned sum = 0;
    for (size_t i = at + 1; i < at + total - 1; ++i) sum += input_[i];
    if (uint8_t(sum) != input_[at + total - 1]) return 1;  // bad checksum: ignored
    Received r;
    r.start = start;
    r.id = with_id ? input_[at + 1] : -1;
    r.command = command;
    r.params.assign(input_.begin() + static_cast<std::ptrdiff_t>(at + head),
                    input_.begin() + static_cast<std::ptrdiff_t>(at + total - 1));
    r.raw.assign(input_.begin() + static_cast<std::ptrdiff_t>(at), input_.begin() + static_cast<std::ptrdiff_t>(at + total));
    handle(r);
    received_.push_back(std::move(r));
    return total;
  }

  Unit* unit_for(const Received& r) {
    if (!logical()) return &units_[0];
    for (Unit& u : units_) {
      if (r.id == u.id) return &u;
    }
    return nullptr;  // the dongle itself, or an id nobody answers to
  }

  void handle(const Received& r) {
    const bool header = r.start == 0xF9 || r.start == 0xFA;
    Unit* unit = unit_for(r);
    std::vector<uint8_t> answer;
    switch (r.command) {
      case 0x56:
        if (unit != nullptr) unit->streaming = false;
        if (logical() && r.id < 0) dongle_streaming_ = false;
        break;
      case 0xDD: wired_header_ = be32(r.params.data()); break;
      case 0xDB: wireless_header_ = be32(r.params.data()); break;
      case 0x50:
        if (unit != nullptr) unit->slot_quaternion = r.params[0] == 0x00;
        break;
      case 0x52:
        if (unit != nullptr) unit->interval_us = be32(r.params.data());
        break;
      case 0x55:
        if (unit != nullptr && (!logical() || r.id >= 0)) {
          unit->streaming = true;
          unit->next_us = monotonic_us();
        }
        if (logical() && r.id < 0) dongle_streaming_ = true;
        break;
      case 0x60:
        if (unit != nullptr) ++unit->tares;
        break;
      case 0xDF:
        if (!options_.answer_version || (logical() && unit == nullptr)) return;
        answer.assign(12, ' ');
        std::memcpy(answer.data(), options_.firmware.data(), std::min<size_t>(12, options_.firmware.size()));
        break;
      default: break;
    }
    if (silent_ || (logical() && unit == nullptr && r.id >= 0)) return;
    if (r.command == 0xDF && options_.version_delay_ms > 0) {
      const uint64_t due = monotonic_us() + uint64_t(options_.version_delay_ms) * 1000;
      delayed_.push_back({due, header ? response(unit != nullptr ? unit->id : 0, due, answer) : answer});
      return;
    }
    if (header) {
      write(response(unit != nullptr ? unit->id : 0, monotonic_us(), answer));
    } else if (!answer.empty()) {
      write(answer);
    }
  }

  // Mutex held: the delayed answers whose time has come, oldest first.
  void write_delayed(uint64_t now_us) {
    while (!delayed_.empty() && delayed_.front().first <= now_us) {
      write(delayed_.front().second);
      delayed_.erase(delayed_.begin());
    }
  }

  uint32_t header_flags() const { return logical() ? wireless_header_ : wired_header_; }

  // Header fields in bit order, then the data.
  std::vector<uint8_t> response(uint8_t id, uint64_t now_us, const std::vector<uint8_t>& data) const {
    const uint32_t flags = header_flags();
    std::vector<uint8_t> out;
    unsigned sum = 0;
    for (uint8_t b : data) sum += b;
    if (flags & 0x01) out.push_back(0);
    if (flags & 0x02) put32(out, uint32_t(now_us));
    if (flags & 0x04) out.push_back(0);
    if (flags & 0x08) out.push_back(uint8_t(sum));
    if (flags & 0x10) out.push_back(id);
    if (flags & 0x20) put32(out, 0x12345678u);
    if (flags & 0x40) out.push_back(uint8_t(data.size()));
    out.insert(out.end(), data.begin(), data.end());
    return out;
  }

  static std::vector<uint8_t> quaternion(uint64_t n, size_t unit) {
    const double angle = 0.01 * double(n) + 0.5 * double(unit);
    const float q[4] = {0.0f, 0.0f, float(std::sin(angle / 2)), float(std::cos(angle / 2))};
    std::vector<uint8_t> out;
    for (float f : q) {
      uint32_t bits;
      std::memcpy(&bits, &f, 4);
      put32(out, bits);
    }
    return out;
  }

  // Writes one packet per unit whose time has come, all in one write (mutex held).
  void stream_due(uint64_t now) {
    std::vector<uint8_t> out;
    for (size_t i = 0; i < units_.size(); ++i) {
      Unit& u = units_[i];
      if (!streams(u) || now < u.next_us) continue;
      u.next_us += u.interval_us > 0 ? u.interval_us : 1000;
      if (u.next_us + 100000 < now) u.next_us = now;  // never burst after a long pause
      if (silent_) continue;
      append_packet(out, i, now);
    }
    if (!out.empty()) {
      write(out);
      ++ticks_;
    }
  }

  void append_packet(std::vector<uint8_t>& out, size_t unit, uint64_t now) {
    Unit& u = units_[unit];
    out.insert(out.end(), garbage_.begin(), garbage_.end());
    garbage_.clear();
    std::vector<uint8_t> packet = response(u.id, now, quaternion(u.sent, unit));
    bool faulty = false;
    if (corrupt_next_.exchange(false)) {
      const size_t checksum_at = ((header_flags() & 0x01) ? 1 : 0) + ((header_flags() & 0x02) ? 4 : 0) + ((header_flags() & 0x04) ? 1 : 0);
      packet[checksum_at] ^= 0x5A;
      faulty = true;
    }
    const int keep = truncate_keep_.exchange(-1);
    if (keep >= 0 && static_cast<size_t>(keep) < packet.size()) {
      packet.resize(static_cast<size_t>(keep));
      faulty = true;
    }
    if (!faulty) ++u.sent;
    if (!filter_) {
      out.insert(out.end(), packet.begin(), packet.end());
      return;
    }
    std::vector<std::vector<uint8_t>> chunks;
    filter_(unit, std::move(packet), chunks);
    for (const auto& chunk : chunks) out.insert(out.end(), chunk.begin(), chunk.end());
  }

  void write(const std::vector<uint8_t>& bytes) {
    if (!pty_.plugged() || bytes.empty()) return;
    try {
      pty_.write(bytes);
    } catch (const std::exception&) {  // the host closed its end; nothing to do
    }
  }

  Options options_;
  PseudoTerminal pty_;
  mutable std::mutex mutex_;
  std::vector<Unit> units_;
  std::vector<std::pair<uint64_t, std::vector<uint8_t>>> delayed_;  // (due us, bytes): version_delay_ms
  std::vector<uint8_t> input_;
  std::vector<uint8_t> raw_input_;
  std::vector<Received> received_;
  std::vector<uint8_t> garbage_;
  PacketFilter filter_;
  uint32_t wired_header_ = 0;
  uint32_t wireless_header_ = 0;
  bool dongle_streaming_ = false;
  std::atomic<bool> corrupt_next_{false};
  std::atomic<int> truncate_keep_{-1};
  std::atomic<bool> silent_{false};
  std::atomic<uint64_t> ticks_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace dx::test

#endif  // DEIXIS_TEST_THREESPACE_EMULATOR_HPP

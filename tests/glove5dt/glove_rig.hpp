// Test rig of the glove5dt tests: a glove emulator playing the device side of the 5DT serial
// protocols on a pseudo-terminal, and the real plugin loaded through the PluginHost.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "codec.hpp"
#include "deixis/plugin/plugin_host.hpp"
#include "support/plugins.hpp"
#include "support/pty.hpp"

namespace dx::test {

// A unique path per test and process for pty links and calibration files.
inline std::string scratch_path(const std::string& name) {
  return "/tmp/deixis_glove5dt_" + name + "_" + std::to_string(getpid());
}

// The glove side of the line. Data Glove 5: answers 'A' with 0x55 and 'G' with the info block,
// streams 9-byte packets after 'D' (plus a 10th byte when asked). Data Glove 16: streams "<D"
// packets from the start, an "<I" packet every 50. Between packets it writes what inject()
// queued (garbage, broken packets); set_silent() pauses the stream; unplug()/replug() pull and
// reconnect the cable (a new pty behind the same link). Every streamed packet goes through the
// packet filter when one is set (tests/support/fault_injector.hpp). Non-blocking writes: a
// full pty buffer drops bytes instead of hanging the test.
class GloveEmulator {
 public:
  struct Options {
    bool dg16 = false;
    bool left = false;
    bool tilt = true;
    bool tenth_byte = false;
    bool answer = true;  // false: a port where nothing answers
    int period_us = 0;   // one packet per period; 0: one per loop (about every 3 ms)
  };
  using PacketFilter = std::function<void(std::vector<uint8_t> packet, std::vector<std::vector<uint8_t>>& out)>;

  GloveEmulator(PseudoTerminal& pty, Options options) : pty_(pty), options_(options) {
    ::fcntl(pty_.master(), F_SETFL, ::fcntl(pty_.master(), F_GETFL) | O_NONBLOCK);
    thread_ = std::thread([this] { run(); });
  }
  ~GloveEmulator() { stop(); }

  // Thumb-first readings; a left glove puts them on the wire little first.
  void set_fingers(std::array<uint8_t, 5> fingers, uint8_t pitch = 128, uint8_t roll = 64) {
    std::lock_guard lock(mutex_);
    fingers_ = fingers;
    pitch_ = pitch;
    roll_ = roll;
  }
  void set_dg16(std::array<uint16_t, 16> values) {
    std::lock_guard lock(mutex_);
    dg16_ = values;
  }
  void inject(std::vector<uint8_t> bytes) {
    std::lock_guard lock(mutex_);
    injections_.push_back(std::move(bytes));
  }
  // Returns once the stream loop has seen it (no packet is being written any more).
  void set_silent(bool silent) {
    silent_ = silent;
    const uint64_t seen = loops_;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (running_ && loops_ < seen + 2 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  void set_packet_filter(PacketFilter filter) {
    std::lock_guard lock(mutex_);
    filter_ = std::move(filter);
  }
  // The cable is pulled: the plugin sees a hang-up, the link disappears.
  void unplug() {
    std::lock_guard lock(mutex_);
    pty_.unplug();
    streaming_ = false;
  }
  // Plugged in again: a new pty behind the same link; a Data Glove 5 waits for its handshake.
  void replug() {
    std::lock_guard lock(mutex_);
    pty_.replug();
    ::fcntl(pty_.master(), F_SETFL, ::fcntl(pty_.master(), F_GETFL) | O_NONBLOCK);
    streaming_ = options_.dg16 && options_.answer;
  }
  uint64_t packets() const { return packets_; }
  std::string commands() const {
    std::lock_guard lock(mutex_);
    return commands_;
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }

 private:
  // Mutex held (the pty may be replugged by another thread).
  void send(const uint8_t* bytes, size_t n) {
    if (pty_.plugged()) (void)!::write(pty_.master(), bytes, n);
  }
  void send_packet(const uint8_t* bytes, size_t n) {
    if (!filter_) return send(bytes, n);
    std::vector<std::vector<uint8_t>> chunks;
    filter_(std::vector<uint8_t>(bytes, bytes + n), chunks);
    for (const auto& chunk : chunks) send(chunk.data(), chunk.size());
  }

  void answer_commands(int timeout_ms) {
    uint8_t in[64];
    std::lock_guard lock(mutex_);
    if (!pty_.plugged()) return;
    pollfd p{pty_.master(), POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0 || (p.revents & POLLIN) == 0) return;
    const ssize_t n = ::read(pty_.master(), in, sizeof in);
    for (ssize_t i = 0; i < n; ++i) {
      commands_ += static_cast<char>(in[i]);
      if (!options_.answer || options_.dg16) continue;
      if (in[i] == glove5dt::kDg5Reset) {
        const uint8_t ack = glove5dt::kDg5Ack;
        send(&ack, 1);
      } else if (in[i] == glove5dt::kDg5Info) {
        glove5dt::Dg5Info info{2, 1, options_.left ? glove5dt::Hand::Left : glove5dt::Hand::Right, options_.tilt,
                               "DG5 emulator"};
        const auto bytes = glove5dt::encode_dg5_info(info);
        send(bytes.data(), bytes.size());
      } else if (in[i] == glove5dt::kDg5Stream) {
        streaming_ = true;
      }
    }
  }

  void stream_one() {
    std::lock_guard lock(mutex_);
    for (const auto& bytes : injections_) send(bytes.data(), bytes.size());
    injections_.clear();
    if (options_.dg16) {
      if (packets_ % 50 == 0) {
        const auto info = glove5dt::encode_dg16_info({1, 2, options_.left ? glove5dt::Hand::Left : glove5dt::Hand::Right});
        send(info.data(), info.size());
      }
      const auto packet = glove5dt::encode_dg16_packet(dg16_);
      send_packet(packet.data(), packet.size());
    } else {
      glove5dt::Dg5Packet packet;
      for (size_t i = 0; i < 5; ++i) packet.fingers[i] = fingers_[options_.left ? 4 - i : i];
      packet.pitch = pitch_;
      packet.roll = roll_;
      const auto bytes = glove5dt::encode_dg5_packet(packet);
      send_packet(bytes.data(), bytes.size());
      if (options_.tenth_byte) send(&glove5dt::kDg5Ack, 1);  // the extra 0x55 VRPN reports
    }
    ++packets_;
  }

  void run() {
    streaming_ = options_.dg16 && options_.answer;
    const bool paced = options_.period_us > 0;
    const auto period = std::chrono::microseconds(options_.period_us);
    auto next = std::chrono::steady_clock::now();
    while (running_) {
      answer_commands(paced ? 0 : 1);
      const auto now = std::chrono::steady_clock::now();
      if (streaming_ && !silent_ && (!paced || now >= next)) {
        stream_one();
        next += period;
        if (next + std::chrono::milliseconds(100) < now) next = now;  // no catch-up burst after a pause
      }
      ++loops_;
      std::this_thread::sleep_for(std::chrono::milliseconds(paced ? 1 : 2));
    }
  }

  PseudoTerminal& pty_;
  const Options options_;
  mutable std::mutex mutex_;
  std::array<uint8_t, 5> fingers_{10, 20, 30, 40, 50};
  uint8_t pitch_ = 128, roll_ = 64;
  std::array<uint16_t, 16> dg16_{};
  std::deque<std::vector<uint8_t>> injections_;
  PacketFilter filter_;
  std::string commands_;
  std::atomic<bool> running_{true}, streaming_{false}, silent_{false};
  std::atomic<uint64_t> packets_{0}, loops_{0};
  std::thread thread_;
};

// The built plugin in a PluginHost of its own.
struct PluginRig {
  PluginHost host{options()};
  PluginRecord record;
  PluginRig() { record = host.load(std::string(DEIXIS_PLUGIN_DIR) + "/glove5dt.so"); }
  static PluginHostOptions options() {
    PluginHostOptions o;
    o.use_environment = false;
    o.use_default_dir = false;
    o.on_error = [](const std::string&) {};
    return o;
  }
  Result<Device> open(const std::string& config, bool* config_error = nullptr) {
    return host.open_device("glove5dt", config, config_error);
  }
};

// Reads until `done(sample)` holds for a sample or `seconds` pass; returns every sample read.
inline std::vector<dx_sample> read_until(Device& device, const std::function<bool(const dx_sample&)>& done,
                                         double seconds = 5.0) {
  std::vector<dx_sample> all;
  std::vector<dx_sample> batch(256);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    for (auto& s : batch) s.struct_size = sizeof(dx_sample);
    const Result<uint32_t> n = device.read(batch, 20);
    if (!n.ok()) break;
    for (uint32_t i = 0; i < *n; ++i) {
      all.push_back(batch[i]);
      if (done(batch[i])) return all;
    }
  }
  return all;
}

// The next flexion sample (channel 0) whose first value is near `thumb`.
inline std::optional<dx_sample> flexion_near(Device& device, float thumb, double seconds = 5.0) {
  const auto all = read_until(device, [&](const dx_sample& s) {
    return s.channel == 0 && std::abs(s.data.analog.values[0] - thumb) < 1e-4f;
  }, seconds);
  if (all.empty() || all.back().channel != 0 || std::abs(all.back().data.analog.values[0] - thumb) >= 1e-4f) {
    return std::nullopt;
  }
  return all.back();
}

}  // namespace dx::test

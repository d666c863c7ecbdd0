// The slimevr rig of the fault soak: N emulated SlimeVR trackers on loopback
// (tests/slimevr/emulated_tracker.hpp), driven by one thread that behaves like the firmware:
// handshake every 100 ms until the server answers, sensor info, rotation data at the soak's
// rate (each datagram through the tracker's FaultInjector), heartbeats answered, and a new
// handshake after 3 s without a server packet. Silence: the tracker neither sends nor hears.
// Unplug: its socket is closed; back, it is a new socket (a new source port) handshaking again.
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "fault_soak.hpp"
#include "slimevr/emulated_tracker.hpp"

namespace dx::test {
namespace {

constexpr uint64_t kHandshakeEveryNs = 100000000ull;
constexpr uint64_t kFirmwareTimeoutNs = 3000000000ull;  // connection.cpp TIMEOUT

struct Tracker {
  slimevr::Mac mac{};
  FaultInjector* faults = nullptr;
  std::unique_ptr<EmulatedTracker> link;  // null while unplugged
  FaultInjector::Line line = FaultInjector::Line::Up;
  bool sent_info = false;
  uint64_t last_heard_ns = 0, next_handshake_ns = 0, next_packet_ns = 0, frames = 0;
};

class SlimeVrRig final : public FaultRig {
 public:
  SlimeVrRig(const FaultSoakOptions& o, std::vector<FaultInjector*> injectors)
      : server_port_(free_udp_port()), period_ns_(static_cast<uint64_t>(1e9 / o.rate_hz)), trackers_(injectors.size()) {
    const uint64_t now = monotonic_now_ns();
    for (size_t u = 0; u < trackers_.size(); ++u) {
      trackers_[u].mac = {0x02, 0xDE, 0x1C, 0x50, 0x00, static_cast<uint8_t>(u + 1)};
      trackers_[u].faults = injectors[u];
      plug(trackers_[u], now);
    }
    thread_ = std::thread([this] { run(); });
  }
  ~SlimeVrRig() override {
    stop_ = true;
    thread_.join();
  }

  std::vector<std::string> specs() const override {
    std::string sites;
    for (size_t u = 0; u < trackers_.size(); ++u) {
      sites += (u ? "," : "") + slimevr::format_mac(trackers_[u].mac) + "/0:unit" + std::to_string(u);
    }
    return {"slimevr udp_port=" + std::to_string(server_port_) + " sites=" + sites};
  }
  // Channels are the sites, in unit order; the hub's stall markers are not measurements.
  int unit_of(size_t, const dx_sample& s) const override {
    const bool marker = s.quality == 0.0f && (s.flags & DX_SAMPLE_INTERPOLATED) != 0;
    return marker ? -1 : static_cast<int>(s.channel);
  }

  void set_line(size_t unit, FaultInjector::Line line) override {
    std::lock_guard lock(mutex_);
    Tracker& t = trackers_[unit];
    const uint64_t now = monotonic_now_ns();
    if (line == FaultInjector::Line::Unplugged) t.link.reset();
    if (line == FaultInjector::Line::Up && !t.link) plug(t, now);
    // Back from silence: had it been away for the firmware's timeout, it looks for the server again.
    if (line == FaultInjector::Line::Up && t.link && now > t.last_heard_ns + kFirmwareTimeoutNs) reconnect(t, now);
    t.line = line;
  }

 private:
  void plug(Tracker& t, uint64_t now) {
    t.link = std::make_unique<EmulatedTracker>(server_port_, t.mac);
    reconnect(t, now);
  }
  void reconnect(Tracker& t, uint64_t now) {
    t.link->reset_connection();
    t.sent_info = false;
    t.last_heard_ns = now;
    t.next_handshake_ns = now;
  }

  void run() {
    while (!stop_) {
      {
        std::lock_guard lock(mutex_);
        const uint64_t now = monotonic_now_ns();
        for (Tracker& t : trackers_) {
          if (t.line == FaultInjector::Line::Up && t.link) step(t, now);
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  void step(Tracker& t, uint64_t now) {
    if (t.link->pump(0)) t.last_heard_ns = now;
    if (!t.link->connected()) {
      if (now >= t.next_handshake_ns) {
        t.link->send_handshake();
        t.next_handshake_ns = now + kHandshakeEveryNs;
      }
      t.next_packet_ns = now;
      return;
    }
    if (now > t.last_heard_ns + kFirmwareTimeoutNs) return reconnect(t, now);
    if (!t.sent_info) {
      t.link->send_sensor_info(0);
      t.sent_info = true;
    }
    if (now < t.next_packet_ns) return;
    t.next_packet_ns = t.next_packet_ns + period_ns_ + 100000000ull < now ? now : t.next_packet_ns + period_ns_;
    send_rotation(t, now);
  }

  void send_rotation(Tracker& t, uint64_t now) {
    slimevr::RotationData r;
    r.data_type = slimevr::kDataTypeNormal;
    const double angle = 0.01 * double(t.frames++);
    r.z = static_cast<float>(std::sin(angle / 2));
    r.w = static_cast<float>(std::cos(angle / 2));
    FaultInjector::Chunks datagrams;
    t.faults->shape(slimevr::encode_rotation_data(t.link->next(), r), now, datagrams);
    for (const auto& d : datagrams) t.link->send_raw(d);
  }

  uint16_t server_port_;
  uint64_t period_ns_;
  std::mutex mutex_;
  std::vector<Tracker> trackers_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

std::unique_ptr<FaultRig> make_slimevr_rig(const FaultSoakOptions& o, std::vector<FaultInjector*> injectors) {
  return std::make_unique<SlimeVrRig>(o, std::move(injectors));
}

}  // namespace dx::test

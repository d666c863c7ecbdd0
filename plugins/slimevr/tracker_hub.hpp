// What a SlimeVR server does with the trackers' datagrams, without the socket: handshakes and
// their replies, packet-number ordering, sensor info acks, heartbeats, rotation samples on
// channels, and per-tracker silence (stall). The plugin's reader thread feeds it datagrams and
// clock ticks and sends the replies it returns; tests can drive it directly.
//
// One tracker is one board (one MAC, one UDP source address); its sensors (id 0, the
// extension 1, ...) are channels. Channels of `sites` exist from open, in config order;
// a sensor not in `sites` becomes an extra channel "tracker_<mac>_<id>" when it first reports
// (the channel list grows; the plugin's read returns DX_CHANNELS_CHANGED).
#ifndef DEIXIS_SLIMEVR_TRACKER_HUB_HPP
#define DEIXIS_SLIMEVR_TRACKER_HUB_HPP

#include <deixis/plugin.h>

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "codec.hpp"
#include "sites.hpp"

namespace dx::slimevr {

// An IPv4 UDP address, host byte order.
struct Endpoint {
  uint32_t ip = 0;
  uint16_t port = 0;
  auto operator<=>(const Endpoint&) const = default;
};
std::string format_endpoint(const Endpoint& endpoint);

struct Reply {
  Endpoint to;
  std::vector<uint8_t> bytes;
};

constexpr uint64_t kStallAfterNs = 1000000000ull;      // a tracker silent this long is stalled
constexpr uint64_t kHeartbeatEveryNs = 500000000ull;   // the server's keep-up period
constexpr float kNominalRateHz = 100.0f;
// This many packets in a row numbered below the last accepted one, each above the one before,
// mean the last accepted number was corrupt (a flipped high bit): numbering resumes from them.
constexpr uint64_t kResyncAfterPackets = 8;
constexpr const char* kFrame = "slimevr";

struct HubCounters {
  uint64_t malformed = 0;       // datagrams that do not decode
  uint64_t reordered = 0;       // packet number not above the tracker's last (duplicates too)
  uint64_t unknown_sender = 0;  // non-handshake packets from an address that never handshook
  uint64_t samples = 0;
  std::string last_error;
};

class TrackerHub {
 public:
  // `listening` names the socket for status texts ("UDP 127.0.0.1:6969").
  TrackerHub(std::vector<SiteAssignment> sites, std::string listening);

  // One datagram from `from`, received at now_ns: appends samples and replies to send.
  void receive(std::span<const uint8_t> datagram, const Endpoint& from, uint64_t now_ns, std::vector<dx_sample>& samples,
               std::vector<Reply>& replies);
  // Clock tick: heartbeats to every tracker every 500 ms, trackers silent for 1 s stalled
  // (one quality-0 sample per channel of theirs, repeating the last orientation).
  void tick(uint64_t now_ns, std::vector<dx_sample>& samples, std::vector<Reply>& replies);

  const std::vector<dx_channel_info>& channels() const { return channels_; }
  const HubCounters& counters() const { return counters_; }
  // Counts a datagram rejected before decoding (e.g. larger than the receive buffer).
  void malformed(const std::string& error, const Endpoint& from);
  dx_device_status status(std::string& reason) const;
  // One line per tracker, for the "trackers" command.
  std::string describe(uint64_t now_ns) const;

 private:
  struct Sensor {
    uint32_t channel = 0;
    uint8_t status = 1;  // sensor info status: 0 offline, 1 ok, 2 error
    float last[4] = {0, 0, 0, 1};
  };
  struct Tracker {
    Mac mac{};
    Endpoint endpoint;
    Handshake handshake;
    uint64_t last_number = 0;
    uint64_t rejected_run = 0;   // packets in a row below last_number, each above the one before
    uint64_t last_rejected = 0;
    uint64_t last_packet_ns = 0;
    bool stalled = false;
    bool rotated = false;  // has sent rotation data since its handshake
    std::map<uint8_t, Sensor> sensors;
  };

  bool accept_number(Tracker& tracker, uint64_t number);
  void handle_handshake(const Handshake& handshake, const Endpoint& from, uint64_t now_ns, std::vector<Reply>& replies);
  void handle_packet(Tracker& tracker, const Packet& packet, uint64_t now_ns, std::vector<dx_sample>& samples,
                     std::vector<Reply>& replies);
  void handle_rotation(Tracker& tracker, const Packet& packet, uint64_t now_ns, std::vector<dx_sample>& samples);
  Sensor& sensor(Tracker& tracker, uint8_t sensor_id);
  Tracker* tracker_at(const Endpoint& endpoint);
  void stall(Tracker& tracker, uint64_t now_ns, std::vector<dx_sample>& samples);
  std::string tracker_name(const Tracker& tracker) const;

  std::vector<SiteAssignment> sites_;
  std::string listening_;
  std::vector<dx_channel_info> channels_;
  std::map<Mac, Tracker> trackers_;
  std::map<Endpoint, Mac> by_endpoint_;
  HubCounters counters_;
  uint64_t last_heartbeat_ns_ = 0;
};

}  // namespace dx::slimevr

#endif  // DEIXIS_SLIMEVR_TRACKER_HUB_HPP

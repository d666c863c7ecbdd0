#include "tracker_hub.hpp"

#include <deixis/kit/device.hpp>

#include <cstdio>

namespace dx::slimevr {
namespace {

std::string unassigned_channel_name(const Mac& mac, uint8_t sensor_id) {
  char text[32];
  std::snprintf(text, sizeof(text), "tracker_%02x%02x%02x%02x%02x%02x_%u", mac[0], mac[1], mac[2], mac[3], mac[4], mac[5],
                unsigned(sensor_id));
  return text;
}

dx_sample orientation_sample(uint32_t channel, uint64_t now_ns, uint64_t sequence, const float (&q)[4]) {
  dx_sample sample = kit::make_sample(channel, DX_CHANNEL_ORIENTATION, now_ns);
  for (int i = 0; i < 4; ++i) sample.data.orientation[i] = q[i];
  sample.sequence = sequence;
  return sample;
}

}  // namespace

std::string format_endpoint(const Endpoint& e) {
  char text[32];
  std::snprintf(text, sizeof(text), "%u.%u.%u.%u:%u", (e.ip >> 24) & 255u, (e.ip >> 16) & 255u, (e.ip >> 8) & 255u, e.ip & 255u,
                unsigned(e.port));
  return text;
}

TrackerHub::TrackerHub(std::vector<SiteAssignment> sites, std::string listening)
    : sites_(std::move(sites)), listening_(std::move(listening)) {
  for (const SiteAssignment& site : sites_) {
    channels_.push_back(kit::make_channel(DX_CHANNEL_ORIENTATION, site.site, kFrame, kNominalRateHz));
  }
}

void TrackerHub::malformed(const std::string& error, const Endpoint& from) {
  ++counters_.malformed;
  counters_.last_error = "from " + format_endpoint(from) + ": " + error;
}

TrackerHub::Tracker* TrackerHub::tracker_at(const Endpoint& endpoint) {
  const auto it = by_endpoint_.find(endpoint);
  return it != by_endpoint_.end() ? &trackers_.at(it->second) : nullptr;
}

void TrackerHub::receive(std::span<const uint8_t> datagram, const Endpoint& from, uint64_t now_ns,
                         std::vector<dx_sample>& samples, std::vector<Reply>& replies) {
  Packet packet;
  std::string error;
  if (!decode_tracker_packet(datagram, packet, error)) {
    malformed(error, from);
    return;
  }
  if (const auto* handshake = std::get_if<Handshake>(&packet.body)) {
    handle_handshake(*handshake, from, now_ns, replies);
    return;
  }
  Tracker* tracker = tracker_at(from);
  if (tracker == nullptr) {
    ++counters_.unknown_sender;  // it re-handshakes once it misses our heartbeats for 3 s
    return;
  }
  if (packet.header.number != 0 && !accept_number(*tracker, packet.header.number)) return;
  tracker->last_packet_ns = now_ns;
  tracker->stalled = false;
  handle_packet(*tracker, packet, now_ns, samples, replies);
}

// UDPDevice.isNextPacket: 0 always passes (the firmware's first packet after boot and its
// handshake carry 0); any other number must be above the last one. Unlike the server, a run of
// kResyncAfterPackets increasing numbers below the last one resynchronises: the protocol has
// no checksum of its own, so one datagram whose number was corrupted upwards would otherwise
// silence its tracker until it handshakes again (never, while it hears our heartbeats).
bool TrackerHub::accept_number(Tracker& tracker, uint64_t number) {
  if (number > tracker.last_number) {
    tracker.last_number = number;
    tracker.rejected_run = 0;
    return true;
  }
  const bool run = tracker.rejected_run > 0 && number > tracker.last_rejected;
  tracker.rejected_run = run ? tracker.rejected_run + 1 : 1;
  tracker.last_rejected = number;
  if (tracker.rejected_run >= kResyncAfterPackets) {
    counters_.last_error = "from " + tracker_name(tracker) + ": numbering resumed at packet " + std::to_string(number) +
                           " (the last accepted, " + std::to_string(tracker.last_number) + ", was corrupt)";
    tracker.last_number = number;
    tracker.rejected_run = 0;
    return true;
  }
  ++counters_.reordered;
  counters_.last_error = "from " + tracker_name(tracker) + ": packet " + std::to_string(number) + " not after " +
                         std::to_string(tracker.last_number) + " (reordered or duplicate)";
  return false;
}

void TrackerHub::handle_handshake(const Handshake& handshake, const Endpoint& from, uint64_t now_ns,
                                  std::vector<Reply>& replies) {
  Tracker& tracker = trackers_[handshake.mac];
  if (tracker.mac != handshake.mac || tracker.endpoint != from) {  // new, or moved to another address
    by_endpoint_.erase(tracker.endpoint);
    tracker.mac = handshake.mac;
    tracker.endpoint = from;
  }
  by_endpoint_[from] = handshake.mac;  // an address reused by another board now names this one
  tracker.handshake = handshake;
  tracker.last_number = 0;
  tracker.rejected_run = 0;
  tracker.last_packet_ns = now_ns;
  tracker.stalled = false;
  tracker.rotated = false;
  replies.push_back({from, encode_handshake_reply()});
}

TrackerHub::Sensor& TrackerHub::sensor(Tracker& tracker, uint8_t sensor_id) {
  const auto found = tracker.sensors.find(sensor_id);
  if (found != tracker.sensors.end()) return found->second;
  Sensor created;
  created.channel = static_cast<uint32_t>(channels_.size());
  for (size_t i = 0; i < sites_.size(); ++i) {
    if (sites_[i].mac == tracker.mac && sites_[i].sensor_id == sensor_id) created.channel = static_cast<uint32_t>(i);
  }
  if (created.channel == channels_.size()) {
    channels_.push_back(kit::make_channel(DX_CHANNEL_ORIENTATION, unassigned_channel_name(tracker.mac, sensor_id), kFrame,
                                          kNominalRateHz));
  }
  return tracker.sensors.emplace(sensor_id, created).first->second;
}

void TrackerHub::handle_packet(Tracker& tracker, const Packet& packet, uint64_t now_ns, std::vector<dx_sample>& samples,
                               std::vector<Reply>& replies) {
  if (const auto* info = std::get_if<SensorInfo>(&packet.body)) {
    sensor(tracker, info->sensor_id).status = info->status;
    // The ack stops the firmware resending sensor info every second (updateSensorState).
    replies.push_back({tracker.endpoint, encode_sensor_info_ack(info->sensor_id, info->status)});
  } else if (std::holds_alternative<RotationData>(packet.body)) {
    handle_rotation(tracker, packet, now_ns, samples);
  } else if (packet.header.type == kFeatureFlags) {
    replies.push_back({tracker.endpoint, encode_server_feature_flags()});
  }
}

void TrackerHub::handle_rotation(Tracker& tracker, const Packet& packet, uint64_t now_ns, std::vector<dx_sample>& samples) {
  const auto& rotation = std::get<RotationData>(packet.body);
  if (rotation.data_type != kDataTypeNormal) return;  // correction data: the server ignores it too
  Sensor& s = sensor(tracker, rotation.sensor_id);
  s.last[0] = rotation.x, s.last[1] = rotation.y, s.last[2] = rotation.z, s.last[3] = rotation.w;
  samples.push_back(orientation_sample(s.channel, now_ns, packet.header.number, s.last));
  tracker.rotated = true;
  ++counters_.samples;
}

void TrackerHub::stall(Tracker& tracker, uint64_t now_ns, std::vector<dx_sample>& samples) {
  tracker.stalled = true;
  for (const auto& [id, s] : tracker.sensors) {
    dx_sample marker = orientation_sample(s.channel, now_ns, tracker.last_number, s.last);
    marker.quality = 0.0f;  // the last orientation, repeated: not measured, not to be trusted
    marker.flags = DX_SAMPLE_INTERPOLATED;
    samples.push_back(marker);
  }
  counters_.last_error = tracker_name(tracker) + " silent for more than 1 s";
}

void TrackerHub::tick(uint64_t now_ns, std::vector<dx_sample>& samples, std::vector<Reply>& replies) {
  for (auto& [mac, tracker] : trackers_) {
    if (!tracker.stalled && now_ns > tracker.last_packet_ns + kStallAfterNs) stall(tracker, now_ns, samples);
  }
  if (now_ns < last_heartbeat_ns_ + kHeartbeatEveryNs) return;
  last_heartbeat_ns_ = now_ns;
  // The firmware drops the connection after 3 s without a server packet (connection.cpp TIMEOUT).
  for (const auto& [mac, tracker] : trackers_) replies.push_back({tracker.endpoint, encode_server_heartbeat()});
}

std::string TrackerHub::tracker_name(const Tracker& tracker) const {
  std::string names;
  for (const auto& [id, s] : tracker.sensors) names += (names.empty() ? "" : ", ") + std::string(channels_[s.channel].name);
  return "tracker " + format_mac(tracker.mac) + (names.empty() ? "" : " (" + names + ")");
}

dx_device_status TrackerHub::status(std::string& reason) const {
  if (trackers_.empty()) {
    reason = "waiting for SlimeVR trackers on " + listening_;
    return DX_DEVICE_CONNECTING;
  }
  size_t live = 0, streaming = 0;
  std::string stalled;
  for (const auto& [mac, tracker] : trackers_) {
    if (tracker.stalled) {
      stalled += (stalled.empty() ? "" : "; ") + tracker_name(tracker);
    } else {
      ++live;
      streaming += tracker.rotated ? 1 : 0;
    }
  }
  const std::string silent = stalled.empty() ? "" : "; stalled (silent for more than 1 s): " + stalled;
  if (live == 0) {
    reason = "every tracker stalled (silent for more than 1 s): " + stalled;
    return DX_DEVICE_STALLED;
  }
  if (streaming == 0) {
    reason = std::to_string(live) + " tracker(s) connected, no rotation data yet" + silent;
    return DX_DEVICE_CONNECTING;
  }
  reason = "streaming from " + std::to_string(streaming) + " of " + std::to_string(trackers_.size()) + " tracker(s)" + silent;
  return DX_DEVICE_STREAMING;
}

std::string TrackerHub::describe(uint64_t now_ns) const {
  std::string text;
  for (const auto& [mac, tracker] : trackers_) {
    const double age = now_ns > tracker.last_packet_ns ? double(now_ns - tracker.last_packet_ns) * 1e-9 : 0.0;
    char line[160];
    std::snprintf(line, sizeof(line), "%s at %s firmware '%s' build %u: %s, last packet %llu %.2f s ago", format_mac(mac).c_str(),
                  format_endpoint(tracker.endpoint).c_str(), tracker.handshake.firmware.c_str(),
                  unsigned(tracker.handshake.firmware_build), tracker.stalled ? "stalled" : "live",
                  static_cast<unsigned long long>(tracker.last_number), age);
    text += (text.empty() ? "" : "\n") + std::string(line);
    for (const auto& [id, s] : tracker.sensors) {
      text += "\n  sensor " + std::to_string(id) + " -> " + channels_[s.channel].name + " (status " + std::to_string(s.status) + ")";
    }
  }
  text += (text.empty() ? "" : "\n") + std::string("malformed=") + std::to_string(counters_.malformed) +
          " reordered=" + std::to_string(counters_.reordered) + " unknown_sender=" + std::to_string(counters_.unknown_sender) +
          " samples=" + std::to_string(counters_.samples);
  return text;
}

}  // namespace dx::slimevr

#pragma once
// A SlimeVR tracker on loopback, for tests: sends what the firmware sends (handshake, sensor
// info, rotation data, heartbeats) from its own UDP socket and answers the server's packets as
// SlimeVR-Tracker-ESP's Connection::update does (heartbeat -> heartbeat, ping -> echo, sensor
// info ack -> acked status remembered). Packets are built with the plugin's codec, whose byte
// layout codec_test.cpp checks against hand-written firmware bytes.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "codec.hpp"

namespace dx::test {

// A UDP port on 127.0.0.1 free right now (bound to port 0, read back, closed).
inline uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  uint16_t port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
    port = ntohs(address.sin_port);
  }
  ::close(fd);
  return port;
}

class EmulatedTracker {
 public:
  EmulatedTracker(uint16_t server_port, const slimevr::Mac& mac) : mac_(mac) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof(local));
    server_.sin_family = AF_INET;
    server_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    server_.sin_port = htons(server_port);
  }
  ~EmulatedTracker() { ::close(fd_); }
  EmulatedTracker(const EmulatedTracker&) = delete;
  EmulatedTracker& operator=(const EmulatedTracker&) = delete;

  void send_raw(std::span<const uint8_t> bytes) {
    ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&server_), sizeof(server_));
  }
  // Firmware sendTrackerDiscovery: packet number 0.
  void send_handshake() {
    slimevr::Handshake h;
    h.board = 4;   // BOARD_NODEMCU... any board id; the server only logs it
    h.imu = 10;
    h.mcu = 1;
    h.firmware_build = 19;
    h.firmware = "0.5.0-emulated";
    h.mac = mac_;
    send_raw(slimevr::encode_handshake(h));
  }
  // Sends the handshake every 100 ms until the server's reply arrives (as the firmware's
  // searchForServer does every second). True when it arrived within timeout_ms.
  bool connect(int timeout_ms = 5000) {
    const auto end = clock::now() + std::chrono::milliseconds(timeout_ms);
    while (clock::now() < end) {
      send_handshake();
      pump(100);
      if (connected_) return true;
    }
    return false;
  }
  void send_sensor_info(uint8_t sensor_id, uint8_t status = 1, uint8_t imu = 10) {
    send_raw(slimevr::encode_sensor_info(next(), {sensor_id, status, imu}));
  }
  void send_rotation(uint8_t sensor_id, float x, float y, float z, float w) {
    send_rotation_numbered(next(), sensor_id, x, y, z, w);
  }
  void send_rotation_numbered(uint64_t number, uint8_t sensor_id, float x, float y, float z, float w) {
    slimevr::RotationData r;
    r.sensor_id = sensor_id;
    r.data_type = slimevr::kDataTypeNormal;
    r.x = x, r.y = y, r.z = z, r.w = w;
    send_raw(slimevr::encode_rotation_data(number, r));
  }
  // Firmware sendFeatureFlags: its own flag bytes (none set) after the header.
  void send_feature_flags() {
    std::vector<uint8_t> bytes = slimevr::encode_header(slimevr::kFeatureFlags, next());
    bytes.push_back(0);
    send_raw(bytes);
  }
  void send_heartbeat() { send_raw(slimevr::encode_heartbeat(next())); }
  // The firmware's sendPacketNumber: m_PacketNumber++ from 0.
  uint64_t next() { return number_++; }
  void set_number(uint64_t number) { number_ = number; }

  // Reads the server's datagrams for up to timeout_ms and answers them like the firmware.
  // True when at least one arrived.
  bool pump(int timeout_ms) {
    bool any = false;
    const auto end = clock::now() + std::chrono::milliseconds(timeout_ms);
    while (true) {
      const int left = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(end - clock::now()).count());
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, any ? 0 : (left > 0 ? left : 0)) <= 0) return any;
      uint8_t buffer[256];
      const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
      if (n < 0) return any;
      any = true;
      answer(std::span<const uint8_t>(buffer, static_cast<size_t>(n)));
    }
  }

  bool connected() const { return connected_; }
  // The firmware's connection timeout (3 s without a server packet): it forgets the server,
  // numbers from 0 again and looks for it with handshakes.
  void reset_connection() {
    connected_ = false;
    number_ = 0;
  }
  const std::vector<uint8_t>& handshake_reply() const { return handshake_reply_; }
  int heartbeats_received() const { return heartbeats_; }
  int feature_flags_received() const { return feature_flags_; }
  // Sensor id -> status the server acknowledged (firmware m_AckedSensorState).
  const std::map<uint8_t, uint8_t>& acked() const { return acked_; }

 private:
  using clock = std::chrono::steady_clock;

  void answer(std::span<const uint8_t> bytes) {
    slimevr::ServerPacket packet;
    if (!slimevr::decode_server_packet(bytes, packet)) return;
    switch (packet.kind) {
      case slimevr::ServerPacket::Kind::HandshakeReply:
        handshake_reply_.assign(bytes.begin(), bytes.end());
        connected_ = true;
        break;
      case slimevr::ServerPacket::Kind::Heartbeat:
        ++heartbeats_;
        if (connected_) send_heartbeat();
        break;
      case slimevr::ServerPacket::Kind::PingPong: send_raw(bytes); break;
      case slimevr::ServerPacket::Kind::SensorInfoAck: acked_[packet.sensor_id] = packet.status; break;
      case slimevr::ServerPacket::Kind::FeatureFlags: ++feature_flags_; break;
      case slimevr::ServerPacket::Kind::Other: break;
    }
  }

  int fd_ = -1;
  sockaddr_in server_{};
  slimevr::Mac mac_;
  uint64_t number_ = 0;
  bool connected_ = false;
  std::vector<uint8_t> handshake_reply_;
  int heartbeats_ = 0;
  int feature_flags_ = 0;
  std::map<uint8_t, uint8_t> acked_;
};

}  // namespace dx::test

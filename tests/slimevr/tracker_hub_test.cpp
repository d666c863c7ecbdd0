// The tracker hub on a virtual clock, without sockets: handshake and replies, packet-number
// ordering, channels for assigned and unassigned sensors, heartbeats, stall and recovery.
#include <gtest/gtest.h>

#include <cmath>

#include "codec.hpp"
#include "tracker_hub.hpp"

namespace {

using namespace dx::slimevr;
constexpr uint64_t kMs = 1000000ull;
const Mac kMacA = {0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0x01};
const Mac kMacB = {0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0x02};
const Endpoint kAddrA{0x7F000001, 40001};
const Endpoint kAddrB{0x7F000001, 40002};

struct HubRig {
  TrackerHub hub;
  uint64_t now = 1000 * kMs;
  std::vector<dx_sample> samples;
  std::vector<Reply> replies;

  explicit HubRig(std::vector<SiteAssignment> sites = {}) : hub(std::move(sites), "UDP 127.0.0.1:6969") {}
  void send(const std::vector<uint8_t>& bytes, const Endpoint& from) { hub.receive(bytes, from, now, samples, replies); }
  void handshake(const Mac& mac, const Endpoint& from) {
    Handshake h;
    h.firmware = "0.5.0";
    h.mac = mac;
    send(encode_handshake(h), from);
  }
  void rotate(const Endpoint& from, uint64_t number, uint8_t sensor = 0, float w = 1.0f) {
    RotationData r;
    r.sensor_id = sensor;
    r.data_type = kDataTypeNormal;
    r.x = 0, r.y = 0, r.z = std::sqrt(1 - w * w), r.w = w;
    send(encode_rotation_data(number, r), from);
  }
  void advance(uint64_t ns) {
    now += ns;
    hub.tick(now, samples, replies);
  }
  std::string reason() const {
    std::string text;
    hub.status(text);
    return text;
  }
};

TEST(SlimeVrHub, HandshakeIsAnsweredAndRotationBecomesASampleOnTheAssignedSite) {
  HubRig rig({{kMacA, 0, "spine"}});
  ASSERT_EQ(rig.hub.channels().size(), 1u);
  EXPECT_STREQ(rig.hub.channels()[0].name, "spine");
  EXPECT_STREQ(rig.hub.channels()[0].frame, "slimevr");
  std::string waiting;
  EXPECT_EQ(rig.hub.status(waiting), DX_DEVICE_CONNECTING);
  EXPECT_EQ(waiting, "waiting for SlimeVR trackers on UDP 127.0.0.1:6969");
  rig.handshake(kMacA, kAddrA);
  ASSERT_EQ(rig.replies.size(), 1u);
  EXPECT_EQ(rig.replies[0].to, kAddrA);
  EXPECT_EQ(rig.replies[0].bytes, encode_handshake_reply());
  rig.send(encode_sensor_info(1, {0, 1, 10}), kAddrA);
  ASSERT_EQ(rig.replies.size(), 2u);
  EXPECT_EQ(rig.replies[1].bytes, encode_sensor_info_ack(0, 1));
  rig.rotate(kAddrA, 2, 0, 0.6f);
  ASSERT_EQ(rig.samples.size(), 1u);
  EXPECT_EQ(rig.samples[0].channel, 0u);
  EXPECT_EQ(rig.samples[0].sequence, 2u);
  EXPECT_EQ(rig.samples[0].timestamp_ns, rig.now);
  EXPECT_FLOAT_EQ(rig.samples[0].data.orientation[2], 0.8f);
  EXPECT_FLOAT_EQ(rig.samples[0].data.orientation[3], 0.6f);
  EXPECT_EQ(rig.hub.channels().size(), 1u) << "an assigned sensor adds no channel";
  std::string reason;
  EXPECT_EQ(rig.hub.status(reason), DX_DEVICE_STREAMING);
  EXPECT_EQ(reason, "streaming from 1 of 1 tracker(s)");
}

TEST(SlimeVrHub, PacketsNotAfterTheLastAreRejectedAndCounted) {
  HubRig rig;
  rig.handshake(kMacA, kAddrA);
  for (uint64_t n : {0ull, 1ull, 2ull, 2ull, 1ull, 5ull, 4ull, 6ull}) rig.rotate(kAddrA, n);
  std::vector<uint64_t> sequences;
  for (const dx_sample& s : rig.samples) sequences.push_back(s.sequence);
  EXPECT_EQ(sequences, (std::vector<uint64_t>{0, 1, 2, 5, 6}));
  EXPECT_EQ(rig.hub.counters().reordered, 3u);
  rig.rotate(kAddrA, 3);
  EXPECT_EQ(rig.hub.counters().last_error,
            "from tracker AA:BB:CC:DD:EE:01 (tracker_aabbccddee01_0): packet 3 not after 6 (reordered or duplicate)");
  EXPECT_EQ(rig.hub.counters().reordered, 4u);
  // A new handshake (the tracker rebooted) starts the numbering again.
  rig.handshake(kMacA, kAddrA);
  rig.rotate(kAddrA, 1);
  EXPECT_EQ(rig.samples.back().sequence, 1u);
  EXPECT_EQ(rig.hub.counters().reordered, 4u);
}

// No checksum in the protocol: a datagram whose number had a high bit flipped is accepted (it
// cannot be told from a jump), and the tracker's next packets are below it. Eight of them in a
// row, each after the one before, resume the numbering instead of silencing the tracker.
TEST(SlimeVrHub, ARunOfPacketsBelowACorruptNumberResumesTheNumbering) {
  HubRig rig;
  rig.handshake(kMacA, kAddrA);
  const uint64_t corrupt = 3 | (1ull << 40);
  for (uint64_t n : std::vector<uint64_t>{1, 2, corrupt}) rig.rotate(kAddrA, n);
  for (uint64_t n = 3; n <= 12; ++n) rig.rotate(kAddrA, n);
  std::vector<uint64_t> sequences;
  for (const dx_sample& s : rig.samples) sequences.push_back(s.sequence);
  EXPECT_EQ(sequences, (std::vector<uint64_t>{1, 2, corrupt, 10, 11, 12}));
  EXPECT_EQ(rig.hub.counters().reordered, kResyncAfterPackets - 1);
  rig.rotate(kAddrA, 12);  // a duplicate is still one
  EXPECT_EQ(rig.hub.counters().reordered, kResyncAfterPackets);
}

TEST(SlimeVrHub, PacketsFromAnAddressThatNeverHandshookAreIgnored) {
  HubRig rig;
  rig.rotate(kAddrB, 3);
  EXPECT_TRUE(rig.samples.empty());
  EXPECT_TRUE(rig.replies.empty()) << "no heartbeat either: the tracker times out and handshakes again";
  EXPECT_EQ(rig.hub.counters().unknown_sender, 1u);
  EXPECT_EQ(rig.hub.counters().malformed, 0u);
}

TEST(SlimeVrHub, UnassignedSensorsBecomeExtraChannels) {
  HubRig rig({{kMacA, 0, "spine"}});
  rig.handshake(kMacB, kAddrB);
  rig.handshake(kMacA, kAddrA);
  rig.rotate(kAddrB, 1, 0);
  rig.rotate(kAddrA, 1, 1);  // A's extension sensor, not in sites
  rig.rotate(kAddrA, 2, 0);
  ASSERT_EQ(rig.hub.channels().size(), 3u);
  EXPECT_STREQ(rig.hub.channels()[1].name, "tracker_aabbccddee02_0");
  EXPECT_STREQ(rig.hub.channels()[2].name, "tracker_aabbccddee01_1");
  ASSERT_EQ(rig.samples.size(), 3u);
  EXPECT_EQ(rig.samples[0].channel, 1u);
  EXPECT_EQ(rig.samples[1].channel, 2u);
  EXPECT_EQ(rig.samples[2].channel, 0u);
}

TEST(SlimeVrHub, HeartbeatsEveryHalfSecondAndFeatureFlagsAnswered) {
  HubRig rig;
  rig.handshake(kMacA, kAddrA);
  rig.replies.clear();
  for (int i = 0; i < 100; ++i) rig.advance(10 * kMs);  // 1 s
  int heartbeats = 0;
  for (const Reply& r : rig.replies) heartbeats += r.bytes == encode_server_heartbeat() ? 1 : 0;
  EXPECT_EQ(heartbeats, 2);
  rig.replies.clear();
  std::vector<uint8_t> flags = encode_header(kFeatureFlags, 1);
  flags.push_back(0);
  rig.send(flags, kAddrA);
  ASSERT_EQ(rig.replies.size(), 1u);
  EXPECT_EQ(rig.replies[0].bytes, encode_server_feature_flags());
}

TEST(SlimeVrHub, SilentTrackerStallsAloneAndRecovers) {
  HubRig rig({{kMacA, 0, "spine"}, {kMacB, 0, "head"}});
  rig.handshake(kMacA, kAddrA);
  rig.handshake(kMacB, kAddrB);
  rig.rotate(kAddrA, 1);
  rig.rotate(kAddrB, 1, 0, 0.6f);
  uint64_t number = 2;
  for (int i = 0; i < 90; ++i) {  // 900 ms: B keeps quiet, A streams
    rig.advance(10 * kMs);
    rig.rotate(kAddrA, number++);
  }
  EXPECT_EQ(rig.reason(), "streaming from 2 of 2 tracker(s)");
  rig.samples.clear();
  for (int i = 0; i < 20; ++i) {
    rig.advance(10 * kMs);
    rig.rotate(kAddrA, number++);
  }
  std::string reason;
  EXPECT_EQ(rig.hub.status(reason), DX_DEVICE_STREAMING) << "the others keep streaming";
  EXPECT_EQ(reason, "streaming from 1 of 2 tracker(s); stalled (silent for more than 1 s): tracker AA:BB:CC:DD:EE:02 (head)");
  int markers = 0;
  for (const dx_sample& s : rig.samples) {
    if (s.channel != 1) continue;
    ++markers;
    EXPECT_EQ(s.quality, 0.0f);
    EXPECT_EQ(s.flags, DX_SAMPLE_INTERPOLATED);
    EXPECT_FLOAT_EQ(s.data.orientation[3], 0.6f) << "the last orientation, repeated";
  }
  EXPECT_EQ(markers, 1) << "one marker per stall";
  rig.rotate(kAddrB, 2);
  EXPECT_EQ(rig.reason(), "streaming from 2 of 2 tracker(s)");
  rig.advance(1100 * kMs);
  EXPECT_EQ(rig.hub.status(reason), DX_DEVICE_STALLED);
  EXPECT_NE(reason.find("every tracker stalled"), std::string::npos) << reason;
  EXPECT_NE(reason.find("AA:BB:CC:DD:EE:01 (spine)"), std::string::npos) << reason;
}

}  // namespace

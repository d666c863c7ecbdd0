// Entry points of the device codecs, compiled from the plugins' codec libraries (the same
// sources the drivers link): 3-Space packets, SlimeVR datagrams, 5DT serial streams, USB
// reports and calibration files, Wii remote reports. Stream parsers are fed the input twice,
// at once and in uneven chunks: a parser must find the same packets wherever reads split them.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_entries.hpp"
#include "glove5dt/calibration.hpp"
#include "glove5dt/codec.hpp"
#include "slimevr/codec.hpp"
#include "slimevr/tracker_hub.hpp"
#include "threespace/codec.hpp"
#include "wiimote/codec.hpp"
#include "wiimote/protocol.hpp"

namespace dx::fuzz {
namespace {

// Feeds `bytes` to `feed` in chunks of 1, 2, 5, 13, 64 bytes in turn (how reads split a stream).
template <class Feed>
void feed_in_chunks(std::span<const uint8_t> bytes, Feed&& feed) {
  static constexpr size_t kChunks[] = {1, 2, 5, 13, 64};
  size_t at = 0;
  for (size_t i = 0; at < bytes.size(); ++i) {
    const size_t take = std::min(kChunks[i % std::size(kChunks)], bytes.size() - at);
    feed(bytes.subspan(at, take));
    at += take;
  }
}

// A stream parser that found different packets depending on how its input was split: a bug the
// sanitizers cannot see, so it aborts like one (libFuzzer saves the input).
[[noreturn]] void chunking_changed_the_packets(const char* parser) {
  std::fprintf(stderr, "%s: feeding the same bytes in chunks gave other packets than at once\n", parser);
  std::abort();
}

Outcome packets_outcome(size_t packets, uint64_t errors) {
  if (packets > 0) return {true, ""};
  return {false, "no packet decoded (" + std::to_string(errors) + " errors counted)"};
}

std::vector<threespace::Packet> threespace_packets(std::span<const uint8_t> stream, uint32_t flags, bool chunked,
                                                   uint64_t& errors) {
  static constexpr uint8_t kLengths[] = {0, threespace::kFirmwareVersionLength, threespace::kQuaternionLength};
  static constexpr uint8_t kIds[] = {0, 1, 2, 3, 4, 5, 6, 7};
  threespace::StreamParser parser(flags, kLengths, kIds);
  std::vector<threespace::Packet> packets;
  auto feed = [&](std::span<const uint8_t> bytes) {
    parser.feed(bytes);
    threespace::Packet packet;
    while (parser.next(packet)) packets.push_back(packet);
  };
  if (chunked) feed_in_chunks(stream, feed);
  else feed(stream);
  errors = parser.errors();
  return packets;
}

bool same_packets(const std::vector<threespace::Packet>& a, const std::vector<threespace::Packet>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].length != b[i].length || std::memcmp(a[i].data.data(), b[i].data.data(), a[i].length) != 0 ||
        a[i].header.timestamp_us != b[i].header.timestamp_us || a[i].header.logical_id != b[i].header.logical_id)
      return false;
  return true;
}

}  // namespace

Outcome threespace(std::span<const uint8_t> data) {
  // The first byte picks the header the driver asked for: wired, or logical ids behind a dongle.
  if (data.empty()) return {false, "no header byte"};
  const uint32_t flags = (data[0] & 1) ? threespace::kLogicalHeader : threespace::kWiredHeader;
  uint64_t errors = 0, chunked_errors = 0;
  const auto packets = threespace_packets(data.subspan(1), flags, false, errors);
  if (!same_packets(packets, threespace_packets(data.subspan(1), flags, true, chunked_errors)))
    chunking_changed_the_packets("threespace::StreamParser");
  threespace::TimestampUnwrapper clock;
  for (const auto& packet : packets) {
    float q[4];
    if (packet.length == threespace::kQuaternionLength) (void)threespace::decode_quaternion(packet.bytes(), q);
    if (packet.length == threespace::kFirmwareVersionLength) (void)threespace::classify_firmware(packet.bytes());
    (void)clock.next_ns(packet.header.timestamp_us);
  }
  return packets_outcome(packets.size(), errors);
}

Outcome slimevr(std::span<const uint8_t> data) {
  // Each record is one datagram, decoded alone and then handed to the server's tracker hub
  // (handshakes, ordering, sensors, ticks) from one address, 10 ms apart.
  slimevr::TrackerHub hub({{{0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0x01}, 0, "spine"}}, "fuzz");
  const slimevr::Endpoint from{0x7F000001u, 6969};
  std::vector<dx_sample> samples;
  std::vector<slimevr::Reply> replies;
  uint64_t now_ns = 1000000000ull;
  size_t decoded = 0;
  std::string error;
  for_each_record(data, [&](std::span<const uint8_t> datagram) {
    slimevr::Packet packet;
    if (slimevr::decode_tracker_packet(datagram, packet, error)) ++decoded;
    slimevr::ServerPacket reply;
    (void)slimevr::decode_server_packet(datagram, reply);
    hub.receive(datagram, from, now_ns, samples, replies);
    now_ns += 10000000ull;
    hub.tick(now_ns, samples, replies);
  });
  std::string reason;
  (void)hub.status(reason);
  (void)hub.describe(now_ns);
  if (decoded > 0) return {true, ""};
  return {false, error.empty() ? "no datagram" : error};
}

namespace {

Outcome glove_dg5_stream(std::span<const uint8_t> stream) {
  glove5dt::Dg5Parser whole, chunked;
  std::vector<glove5dt::Dg5Packet> packets, chunked_packets;
  whole.feed(stream, packets);
  feed_in_chunks(stream, [&](std::span<const uint8_t> bytes) { chunked.feed(bytes, chunked_packets); });
  if (packets.size() != chunked_packets.size()) chunking_changed_the_packets("glove5dt::Dg5Parser");
  for (size_t i = 0; i < packets.size(); ++i)
    if (packets[i].fingers != chunked_packets[i].fingers) chunking_changed_the_packets("glove5dt::Dg5Parser");
  for (const auto& packet : packets) (void)glove5dt::dg5_frame(packet, glove5dt::Hand::Left, true);
  return packets_outcome(packets.size(), whole.errors());
}

Outcome glove_dg16_stream(std::span<const uint8_t> stream) {
  glove5dt::Dg16Parser whole, chunked;
  std::vector<glove5dt::RawFrame> frames, chunked_frames;
  whole.feed(stream, frames);
  feed_in_chunks(stream, [&](std::span<const uint8_t> bytes) { chunked.feed(bytes, chunked_frames); });
  if (frames.size() != chunked_frames.size()) chunking_changed_the_packets("glove5dt::Dg16Parser");
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].values != chunked_frames[i].values) chunking_changed_the_packets("glove5dt::Dg16Parser");
  return packets_outcome(frames.size() + (whole.info() ? 1 : 0), whole.errors());
}

// USB: records are input reports (the first one also read as a Data Glove 5 'G' answer).
Outcome glove_usb_reports(std::span<const uint8_t> data) {
  size_t decoded = 0;
  std::string error;
  bool first = true;
  for_each_record(data, [&](std::span<const uint8_t> report) {
    if (first) (void)glove5dt::parse_dg5_info(report, error);
    first = false;
    for (auto model : {glove5dt::Model::Ultra5, glove5dt::Model::Ultra14})
      if (glove5dt::decode_ultra_report(report, model, error)) ++decoded;
  });
  if (decoded > 0) return {true, ""};
  return {false, error.empty() ? "no report" : error};
}

Outcome glove_calibration_file(std::span<const uint8_t> text) {
  glove5dt::Calibration calibration;
  std::string error;
  if (calibration.load(write_scratch_file("input.cal", text), error)) return {true, ""};
  return {false, error};
}

}  // namespace

Outcome glove5dt(std::span<const uint8_t> data) {
  // The first byte picks the codec: Data Glove 5 stream, Data Glove 16 stream, USB reports,
  // calibration file.
  if (data.empty()) return {false, "no codec byte"};
  const auto rest = data.subspan(1);
  switch (data[0] % 4) {
    case 0: return glove_dg5_stream(rest);
    case 1: return glove_dg16_stream(rest);
    case 2: return glove_usb_reports(rest);
    default: return glove_calibration_file(rest);
  }
}

Outcome wiimote(std::span<const uint8_t> data) {
  // Each record is one input report: decoded alone, then run through the session state machine
  // (calibration read, status, button edges, accelerometer) 10 ms apart.
  wiimote::Protocol protocol;
  wiimote::Outputs outputs;
  protocol.start(outputs);
  std::vector<dx_sample> samples;
  uint64_t now_ns = 1000000000ull;
  size_t decoded = 0;
  std::string error, handled_error;
  for_each_record(data, [&](std::span<const uint8_t> report) {
    wiimote::InputReport input;
    if (wiimote::decode_input(report, input, error) == wiimote::DecodeResult::Ok) ++decoded;
    (void)protocol.handle(report, now_ns, outputs, samples, handled_error);
    now_ns += 10000000ull;
  });
  (void)protocol.describe();
  (void)protocol.calibration_source();
  if (decoded > 0) return {true, ""};
  return {false, error.empty() ? "no report" : error};
}

}  // namespace dx::fuzz

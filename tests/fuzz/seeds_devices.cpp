// Seeds of the device codecs: what each device sends, through the codecs' own encoders (as
// the emulators and the driver tests make it). Framing as the entries read it (fuzz_entries.hpp).
#include <cmath>
#include <stdexcept>

#include "seeds.hpp"

#ifdef DEIXIS_FUZZ_DEVICE_CODECS
#include "glove5dt/calibration.hpp"
#include "glove5dt/codec.hpp"
#include "slimevr/codec.hpp"
#include "threespace/codec.hpp"
#include "wiimote/codec.hpp"

namespace dx::fuzz {
namespace {

void append(std::vector<uint8_t>& out, std::span<const uint8_t> bytes) { out.insert(out.end(), bytes.begin(), bytes.end()); }

// A streaming session: the firmware version, the start acknowledgement, three quaternions.
std::vector<uint8_t> threespace_stream(bool logical) {
  using namespace threespace;
  const uint32_t flags = logical ? kLogicalHeader : kWiredHeader;
  std::vector<uint8_t> stream = {uint8_t(logical ? 1 : 0)};
  Header header;
  header.logical_id = logical ? 2 : 0;
  const std::string firmware = "25Apr2013A00";
  append(stream, encode_response(flags, header, text_bytes(firmware)));
  append(stream, encode_response(flags, header, {}));
  for (uint32_t i = 0; i < 3; ++i) {
    header.timestamp_us = 1000 + 8333 * i;
    const float q[4] = {0.0f, 0.6f * float(i) / 3.0f, 0.0f, 1.0f - 0.1f * float(i)};
    float n = 0;
    for (float v : q) n += v * v;
    const float unit[4] = {q[0] / std::sqrt(n), q[1] / std::sqrt(n), q[2] / std::sqrt(n), q[3] / std::sqrt(n)};
    append(stream, encode_response(flags, header, encode_quaternion(unit)));
  }
  return stream;
}

// A tracker's session: handshake, sensor info, rotations, a heartbeat; then the server's replies.
std::vector<uint8_t> slimevr_session() {
  using namespace slimevr;
  std::vector<uint8_t> records;
  Handshake handshake;
  handshake.board = 2;
  handshake.imu = 8;
  handshake.firmware_build = 17;
  handshake.firmware = "0.4.0";
  handshake.mac = {0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0x01};
  append_record(records, encode_handshake(handshake));
  append_record(records, encode_sensor_info(1, {0, 1, 8}));
  for (uint64_t n = 2; n < 5; ++n) {
    RotationData rotation;
    rotation.data_type = kDataTypeNormal;
    rotation.y = 0.1f * float(n);
    rotation.w = std::sqrt(1.0f - rotation.y * rotation.y);
    append_record(records, encode_rotation_data(n, rotation));
  }
  append_record(records, encode_heartbeat(5));
  append_record(records, encode_handshake_reply());
  append_record(records, encode_sensor_info_ack(0, 1));
  append_record(records, encode_server_feature_flags());
  return records;
}

std::vector<Seed> glove5dt_seeds(const std::filesystem::path& scratch) {
  using namespace glove5dt;
  std::vector<uint8_t> dg5 = {0};
  for (uint8_t i = 0; i < 3; ++i) append(dg5, encode_dg5_packet({{10, 20, uint8_t(30 + i), 40, 50}, 128, uint8_t(100 + i)}));
  std::vector<uint8_t> dg16 = {1};
  append(dg16, encode_dg16_info({1, 2, Hand::Left, true}));
  for (uint16_t i = 0; i < 2; ++i) {
    std::array<uint16_t, kDg16Sensors> values{};
    for (size_t s = 0; s < values.size(); ++s) values[s] = uint16_t(100 * s + i);
    append(dg16, encode_dg16_packet(values));
  }
  std::vector<uint8_t> usb = {2};
  const auto info = encode_dg5_info({2, 1, Hand::Right, true, "DG5 Ultra"});
  append_record(usb, info);
  for (int16_t i = 0; i < 2; ++i) {
    std::array<int16_t, 16> values{};
    for (size_t s = 0; s < values.size(); ++s) values[s] = int16_t(300 * s + i);
    const auto report = encode_ultra_report(values);
    append_record(usb, {report.begin(), report.end()});
  }
  Calibration calibration(Model::DataGlove5);
  const float open[5] = {10, 11, 12, 13, 14}, fist[5] = {200, 201, 202, 203, 204};
  calibration.set_lower(open);
  calibration.set_upper(fist);
  std::string error;
  if (!calibration.save((scratch / "glove.cal").string(), error)) throw std::runtime_error(error);
  std::vector<uint8_t> file = {3};
  append(file, read_bytes(scratch / "glove.cal"));
  return {{"dg5", dg5}, {"dg16", dg16}, {"usb", usb}, {"calibration", file}};
}

// A session: status, the calibration block read from EEPROM, buttons and accelerometer.
std::vector<uint8_t> wiimote_session() {
  using namespace wiimote;
  std::vector<uint8_t> records;
  append_record(records, encode_status_report(0, 0x10, 0xC0));
  const auto block = encode_calibration({{0x1F0, 0x200, 0x210}, {0x258, 0x26A, 0x27C}});
  append_record(records, encode_read_data_report(0, uint16_t(kCalibrationAddress), 0, block));
  append_record(records, encode_buttons_report(kButtonA));
  for (uint16_t i = 0; i < 3; ++i) append_record(records, encode_buttons_accel_report(kButtonB, {uint16_t(0x200 + i), 0x200, 0x268}));
  append_record(records, {kInAcknowledge, 0, 0, kOutLeds, 0});
  return records;
}

}  // namespace

std::vector<Seed> device_seeds(std::string_view target, const std::filesystem::path& scratch) {
  if (target == "threespace") return {{"wired", threespace_stream(false)}, {"logical", threespace_stream(true)}};
  if (target == "slimevr") return {{"session", slimevr_session()}};
  if (target == "glove5dt") return glove5dt_seeds(scratch);
  if (target == "wiimote") return {{"session", wiimote_session()}};
  throw std::invalid_argument("no fuzz target " + std::string(target));
}

}  // namespace dx::fuzz
#else
namespace dx::fuzz {
std::vector<Seed> device_seeds(std::string_view target, const std::filesystem::path&) {
  throw std::invalid_argument("no fuzz target " + std::string(target) + " in a build without plugins");
}
}  // namespace dx::fuzz
#endif

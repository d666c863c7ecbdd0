// threespace: Yost Labs 3-Space sensors (firmware 2.x binary protocol) over a serial port, one
// wired unit per port or up to 15 logical ids behind a wireless dongle. A reader thread resets
// and syncs the units, then parses the stream into a SampleQueue that read() drains.
// Protocol: codec.hpp; user's page: docs/devices/threespace.md.
#include <deixis/kit/config.hpp>
#include <deixis/kit/device.hpp>
#include <deixis/kit/reader_thread.hpp>
#include <deixis/kit/sample_queue.hpp>
#include <deixis/kit/serial_port.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "codec.hpp"

namespace {

namespace kit = dx::kit;
using namespace dx::threespace;
using Clock = std::chrono::steady_clock;

constexpr dx_config_key kKeys[] = {
    {sizeof(dx_config_key), "port", "path", "", "serial port of the sensor or of its wireless dongle (required)"},
    {sizeof(dx_config_key), "baud", "int", "115200", "baud rate (the 3-Space default)"},
    {sizeof(dx_config_key), "ids", "string", "",
     "logical ids behind one dongle, e.g. 0,1,2,3,4 (0xF8 framing); absent: one wired unit"},
    {sizeof(dx_config_key), "sites", "string", "", "channel names in unit order, e.g. spine,head (default unit<id>)"},
    {sizeof(dx_config_key), "rate", "float", "120", "stream rate of every unit in Hz (1..1000)"},
    kit::kRealtimeKey,
};

constexpr size_t kMaxUnits = 15;          // logical ids of one dongle (0..14)
constexpr int kReadTimeoutMs = 50;        // while syncing: how often the reader checks its deadlines
constexpr int kBlock = -1;                // while streaming: wait for bytes (stop interrupts the port)
constexpr int kWriteTimeoutMs = 200;
constexpr auto kSettle = std::chrono::milliseconds(50);  // streamed bytes in flight after 0x56
constexpr auto kAnswerTimeout = std::chrono::milliseconds(1000);
// While unanswered, 0xDF is sent again this often within kAnswerTimeout: a unit that comes back
// (or whose first query was lost) answers within this, not after the next reset.
constexpr auto kQueryRepeat = std::chrono::milliseconds(200);
// Data lengths accepted in each phase: the firmware version while syncing; the acknowledgement
// of the header-framed 0x55 and quaternions until the first sample; then quaternions. A slow
// unit answers every 0xDF that kQueryRepeat sent, so answers to the repeats can arrive after
// the first was accepted: firmware-length packets are framed (and ignored, as acknowledgements
// are) while streaming too, rather than counted as damaged.
constexpr uint8_t kSyncLengths[] = {kFirmwareVersionLength};
constexpr uint8_t kStartLengths[] = {0, kFirmwareVersionLength, kQuaternionLength};
constexpr uint8_t kStreamLengths[] = {kFirmwareVersionLength, kQuaternionLength};

struct Settings {
  std::string port;
  int baud = 115200;
  bool logical = false;
  std::vector<uint8_t> ids;  // one entry (0) for a wired unit
  std::vector<std::string> sites;
  double rate_hz = 120;
  kit::Realtime realtime = kit::Realtime::kAuto;
};

bool parse_ids(const kit::Config& config, Settings& s, std::string& error) {
  s.ids = {0};
  if (!config.has("ids")) return true;
  std::vector<std::string> items;
  if (!config.list("ids", items, error)) return false;
  s.logical = true;
  s.ids.clear();
  for (const std::string& item : items) {
    int64_t id = -1;
    if (!kit::parse_int64(item, id) || id < 0 || id >= static_cast<int64_t>(kMaxUnits)) {
      error = "ids=" + config.text("ids") + ": '" + item + "' is not a logical id in 0..14";
      return false;
    }
    if (std::find(s.ids.begin(), s.ids.end(), id) != s.ids.end()) {
      error = "ids=" + config.text("ids") + ": logical id " + item + " given twice";
      return false;
    }
    s.ids.push_back(static_cast<uint8_t>(id));
  }
  return true;
}

bool parse_sites(const kit::Config& config, Settings& s, std::string& error) {
  if (!config.has("sites")) {
    for (uint8_t id : s.ids) s.sites.push_back("unit" + std::to_string(id));
    return true;
  }
  if (!config.list("sites", s.sites, error)) return false;
  if (s.sites.size() != s.ids.size()) {
    error = "sites=" + config.text("sites") + ": " + std::to_string(s.sites.size()) + " names for " +
            std::to_string(s.ids.size()) + (s.ids.size() == 1 ? " unit" : " units");
    return false;
  }
  for (size_t i = 0; i < s.sites.size(); ++i) {
    if (std::find(s.sites.begin(), s.sites.begin() + static_cast<std::ptrdiff_t>(i), s.sites[i]) !=
        s.sites.begin() + static_cast<std::ptrdiff_t>(i)) {
      error = "sites=" + config.text("sites") + ": '" + s.sites[i] + "' given twice";
      return false;
    }
  }
  return true;
}

bool parse_settings(const char* text, Settings& s, std::string& error) {
  kit::Config config;
  if (!kit::Config::parse(text, kKeys, config, error)) return false;
  int64_t baud = s.baud;
  if (!config.require("port", s.port, error) || !config.integer("baud", 1200, 4000000, baud, error) ||
      !config.number("rate", 1, 1000, s.rate_hz, error))
    return false;
  s.baud = static_cast<int>(baud);
  return parse_ids(config, s, error) && parse_sites(config, s, error) && kit::parse_realtime(config, s.realtime, error) &&
         kit::check_realtime(s.realtime, error);
}

struct Unit {
  uint64_t sequence = 0;
  TimestampUnwrapper clock;
};

class ThreeSpace final : public kit::Device {
 public:
  ThreeSpace(kit::Host host, Settings settings, std::unique_ptr<kit::SerialPort> port)
      : host_(host),
        settings_(std::move(settings)),
        port_(std::move(port)),
        parser_(settings_.logical ? kLogicalHeader : kWiredHeader, kSyncLengths, settings_.ids),
        units_(settings_.ids.size()),
        rate_hz_(settings_.rate_hz) {
    state_.set(DX_DEVICE_CONNECTING, "resetting " + settings_.port);
    reader_ = std::jthread([this](std::stop_token stop) { run(stop); });
  }
  ~ThreeSpace() override {
    reader_.request_stop();
    if (reader_.joinable()) reader_.join();
  }

  dx_device_status status(std::string& reason) const override { return state_.get(reason); }

  std::vector<dx_channel_info> channels() const override {
    std::vector<dx_channel_info> out;
    for (const std::string& site : settings_.sites) {
      out.push_back(kit::make_channel(DX_CHANNEL_ORIENTATION, site, "threespace", static_cast<float>(rate_hz_.load())));
    }
    return out;
  }

  dx_result read(std::span<dx_sample> out, uint32_t& count, uint32_t timeout_ms) override {
    count = 0;
    if (refused_) return DX_NOT_SUPPORTED;
    count = queue_.drain(out, timeout_ms);
    if (count == 0 && lost_) return DX_DEVICE_LOST;
    if (channels_changed_.exchange(false)) return DX_CHANNELS_CHANGED;
    return DX_OK;
  }

  dx_result command(const std::string& name, const std::string& args, std::string& reply) override {
    if (name == "tare") return tare(args, reply);
    if (name == "set_rate") return set_rate(args, reply);
    return Device::command(name, args, reply);
  }

 private:
  Address address(size_t unit) const { return Address{settings_.logical, settings_.ids[unit]}; }

  bool send(const std::vector<uint8_t>& bytes, std::string& error) {
    std::lock_guard lock(write_mutex_);
    return port_->write(bytes, kWriteTimeoutMs, error);
  }

  // tare "" tares every unit; tare SITE (or its unit index) one of them.
  dx_result tare(const std::string& args, std::string& reply) {
    std::vector<size_t> targets;
    for (size_t i = 0; i < settings_.sites.size(); ++i) {
      if (args.empty() || args == settings_.sites[i] || args == std::to_string(i)) targets.push_back(i);
    }
    if (targets.empty()) {
      reply = "tare: no unit '" + args + "' (sites: " + join_sites() + ")";
      return DX_INVALID_ARGUMENT;
    }
    std::string names;
    for (size_t unit : targets) {
      if (!send(encode_command(address(unit), false, kCmdTare), reply)) return DX_ERROR;
      names += (names.empty() ? "" : ",") + settings_.sites[unit];
    }
    reply = "tared " + names;
    return DX_OK;
  }

  dx_result set_rate(const std::string& args, std::string& reply) {
    double rate = 0;
    if (!kit::parse_double(args, rate) || rate < 1 || rate > 1000) {
      reply = "set_rate " + args + ": expected a rate in Hz in 1..1000";
      return DX_INVALID_ARGUMENT;
    }
    for (size_t unit = 0; unit < units_.size(); ++unit) {
      if (!send(encode_stream_timing(address(unit), interval_us_for_rate(rate), kDurationForever, 0), reply)) return DX_ERROR;
    }
    rate_hz_ = rate;
    channels_changed_ = true;  // the host re-reads rate_hz
    reply = "rate " + args + " Hz (interval " + std::to_string(interval_us_for_rate(rate)) + " us)";
    return DX_OK;
  }

  std::string join_sites() const {
    std::string out;
    for (const std::string& site : settings_.sites) out += (out.empty() ? "" : ",") + site;
    return out;
  }

  void run(std::stop_token stop) {
    std::string priority, error;
    const bool prepared = kit::prepare_reader_thread("threespace", settings_.realtime, priority, error);
    set_reader_priority(priority);
    if (!prepared) return lose(error);
    const std::stop_callback wake(stop, [this] { port_->interrupt(); });
    if (!sync(stop) || stop.stop_requested()) return;
    if (!start_streaming(error)) return lose(error);
    state_.set(DX_DEVICE_CONNECTING, "streaming requested from " + std::to_string(units_.size()) + " unit(s), firmware " +
                                         firmware_ + "; waiting for the first packet");
    stream(stop);
  }

  // Reset and sync: stop streaming, drop what is in flight, set the response header, and ask
  // every unit for its firmware version until all answer.
  bool sync(std::stop_token stop) {
    while (!stop.stop_requested()) {
      std::string error;
      for (size_t unit = 0; unit < units_.size(); ++unit) {
        if (!send(encode_command(address(unit), false, kCmdStopStreaming), error)) return lose(error), false;
      }
      std::this_thread::sleep_for(kSettle);
      port_->discard_input();
      parser_.clear();
      parser_.set_lengths(kSyncLengths);
      if (!send(encode_set_header(settings_.logical, settings_.logical ? kLogicalHeader : kWiredHeader), error))
        return lose(error), false;
      size_t answered = 0;
      while (answered < units_.size() && query_firmware(answered, stop)) ++answered;
      if (lost_ || refused_) return false;
      if (answered == units_.size()) return true;
      state_.set(DX_DEVICE_CONNECTING, "no answer to get firmware version (0xDF) from " + settings_.sites[answered] +
                                           " (logical id " + std::to_string(settings_.ids[answered]) + ") on " +
                                           settings_.port + " within 1 s; resetting again");
    }
    return false;
  }

  bool query_firmware(size_t unit, std::stop_token stop) {
    const auto deadline = Clock::now() + kAnswerTimeout;
    auto next_query = Clock::now();
    while (!stop.stop_requested() && Clock::now() < deadline) {
      if (Clock::now() >= next_query) {
        std::string error;
        if (!send(encode_command(address(unit), true, kCmdFirmwareVersion), error)) return lose(error), false;
        next_query += kQueryRepeat;
      }
      if (!pump(kReadTimeoutMs)) return false;
      Packet packet;
      while (parser_.next(packet)) {
        if (packet.length != kFirmwareVersionLength || packet.header.failed) continue;
        if (settings_.logical && packet.header.logical_id != settings_.ids[unit]) continue;
        return accept_firmware(unit, classify_firmware(packet.bytes()));
      }
    }
    return false;
  }

  bool accept_firmware(size_t unit, const FirmwareVersion& version) {
    if (!version.supported) {
      refused_ = true;
      state_.set(DX_DEVICE_FAILED, settings_.sites[unit] + " on " + settings_.port + ": " + version.reason);
      host_.log(DX_LOG_ERROR, "threespace: " + settings_.sites[unit] + ": " + version.reason);
      queue_.wake();
      return false;
    }
    firmware_ = version.text;
    return true;
  }

  bool start_streaming(std::string& error) {
    const uint8_t slots[] = {kCmdTaredQuaternion};
    const uint32_t interval = interval_us_for_rate(rate_hz_.load());
    parser_.set_lengths(kStartLengths);
    for (size_t unit = 0; unit < units_.size(); ++unit) {
      if (!send(encode_stream_slots(address(unit), slots), error) ||
          !send(encode_stream_timing(address(unit), interval, kDurationForever, 0), error) ||
          !send(encode_command(address(unit), true, kCmdStartStreaming), error))
        return false;
    }
    // A dongle forwards its units' streams once it is told to stream too (Yost's TssDongle::startStreaming).
    return !settings_.logical || send(encode_command(Address{}, false, kCmdStartStreaming), error);
  }

  void stream(std::stop_token stop) {
    std::vector<dx_sample> batch;
    batch.reserve(64);
    // One wake-up per burst of bytes: the reader sleeps in poll() until the port has data (or is
    // lost, or stop interrupts it), reads all of it at once, and hands every sample parsed from
    // it to the host in one push (one notification).
    while (!stop.stop_requested()) {
      if (!pump(kBlock)) return;
      const uint64_t received_ns = last_read_ns_;
      Packet packet;
      while (parser_.next(packet)) handle(packet, received_ns, batch);
      sync_errors();
      if (!batch.empty()) {
        if (!streaming_) announce_streaming();
        queue_.push(batch);
        batch.clear();
      }
    }
  }

  void handle(const Packet& packet, uint64_t received_ns, std::vector<dx_sample>& batch) {
    if (packet.length != kQuaternionLength) return;  // acknowledgements, late firmware answers
    const size_t unit = unit_of(packet);
    dx_sample sample = kit::make_sample(static_cast<uint32_t>(unit), DX_CHANNEL_ORIENTATION, received_ns);
    if (packet.header.failed || !decode_quaternion(packet.bytes(), sample.data.orientation)) {
      errors.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    sample.sequence = units_[unit].sequence++;
    sample.device_time_ns = units_[unit].clock.next_ns(packet.header.timestamp_us);
    batch.push_back(sample);
  }

  size_t unit_of(const Packet& packet) const {
    if (!settings_.logical) return 0;
    const auto it = std::find(settings_.ids.begin(), settings_.ids.end(), packet.header.logical_id);
    return static_cast<size_t>(it - settings_.ids.begin());  // the parser accepts configured ids only
  }

  void announce_streaming() {
    streaming_ = true;
    parser_.set_lengths(kStreamLengths);
    state_.set(DX_DEVICE_STREAMING, "streaming " + std::to_string(units_.size()) + " unit(s) at " +
                                        std::to_string(rate_hz_.load()) + " Hz, firmware " + firmware_);
  }

  // Reads what the port has into the parser; false (and the device lost) when the port is gone.
  bool pump(int timeout_ms) {
    uint8_t buffer[1024];
    size_t count = 0;
    std::string error;
    const kit::SerialPort::ReadResult r = port_->read(buffer, timeout_ms, count, error);
    if (r == kit::SerialPort::ReadResult::Lost) return lose(error), false;
    last_read_ns_ = kit::monotonic_ns();
    if (r == kit::SerialPort::ReadResult::Data) parser_.feed(std::span<const uint8_t>(buffer, count));
    return true;
  }

  void sync_errors() {
    const uint64_t total = parser_.errors();
    if (total > counted_errors_) errors.fetch_add(total - counted_errors_, std::memory_order_relaxed);
    counted_errors_ = total;
  }

  void lose(const std::string& reason) {
    sync_errors();
    state_.set(DX_DEVICE_FAILED, reason);
    lost_ = true;
    queue_.wake();
  }

  kit::Host host_;
  Settings settings_;
  std::unique_ptr<kit::SerialPort> port_;
  kit::DeviceState state_;
  kit::SampleQueue queue_{dropped};
  StreamParser parser_;  // reader thread only
  std::vector<Unit> units_;
  std::mutex write_mutex_;
  std::atomic<double> rate_hz_;
  std::atomic<bool> lost_{false};
  std::atomic<bool> refused_{false};
  std::atomic<bool> channels_changed_{false};
  std::string firmware_;      // reader thread only
  bool streaming_ = false;    // reader thread only
  uint64_t counted_errors_ = 0;
  uint64_t last_read_ns_ = 0;
  std::jthread reader_;  // last member: started when the rest exists
};

dx_result open_threespace(const kit::Host& host, const char* config, std::unique_ptr<kit::Device>& out,
                          std::string& error) {
  Settings settings;
  if (!parse_settings(config, settings, error)) return DX_INVALID_ARGUMENT;
  std::unique_ptr<kit::SerialPort> port = kit::SerialPort::open(settings.port, settings.baud, error);
  if (port == nullptr) return kit::serial_port_exists(settings.port) ? DX_ERROR : DX_DEVICE_LOST;
  out = std::make_unique<ThreeSpace>(host, std::move(settings), std::move(port));
  return DX_OK;
}

int32_t threespace_present(const char* config) {
  kit::Config parsed;
  std::string error;
  if (!kit::Config::parse(config, kKeys, parsed, error) || !parsed.has("port")) return -1;
  return kit::serial_port_exists(parsed.text("port")) ? 1 : 0;
}

constexpr kit::Driver kDriver{"threespace", "1.0.0", kKeys, open_threespace, threespace_present};

}  // namespace

DX_KIT_DEVICE_PLUGIN(kDriver)

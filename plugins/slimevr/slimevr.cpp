// slimevr: SlimeVR trackers over UDP (docs/devices/slimevr.md). The plugin is a minimal
// SlimeVR server: a reader thread owns the socket and a TrackerHub (the protocol state),
// pushes samples into the kit's queue and sends the hub's replies; read() drains the queue.
#include <deixis/kit/config.hpp>
#include <deixis/kit/device.hpp>
#include <deixis/kit/reader_thread.hpp>
#include <deixis/kit/sample_queue.hpp>

#include <array>
#include <mutex>
#include <thread>

#include "sites.hpp"
#include "tracker_hub.hpp"
#include "udp_socket.hpp"

namespace dx::slimevr {
namespace {

const dx_config_key kKeys[] = {
    {sizeof(dx_config_key), "udp_port", "int", "6969", "UDP port the trackers send to (the SlimeVR server's)"},
    {sizeof(dx_config_key), "bind", "string", "127.0.0.1",
     "IPv4 address to listen on; 0.0.0.0 accepts trackers on the network"},
    {sizeof(dx_config_key), "sites", "string", "",
     "MAC/ID:SITE,... e.g. AA:BB:CC:DD:EE:01/0:spine; other sensors become channels tracker_<mac>_<id>"},
    kit::kRealtimeKey,
};

constexpr int kWaitMs = 20;              // tick granularity: stall detection and heartbeats
constexpr size_t kDatagramCapacity = 1472;  // the server's receive buffer (1500 MTU - IP - UDP)
constexpr int kDatagramsPerTick = 256;   // then tick, so a flood cannot starve stall detection

class SlimeVrDevice final : public kit::Device {
 public:
  SlimeVrDevice(const kit::Host& host, std::unique_ptr<UdpSocket> socket, std::vector<SiteAssignment> sites,
                std::string listening, kit::Realtime realtime)
      : host_(host),
        socket_(std::move(socket)),
        hub_(std::move(sites), std::move(listening)),
        queue_(dropped),
        realtime_(realtime) {
    channels_ = hub_.channels();
    channels_size_ = channels_.size();
    publish_status();
    reader_ = std::jthread([this](std::stop_token stop) { run(stop); });
  }

  dx_device_status status(std::string& reason) const override { return state_.get(reason); }

  std::vector<dx_channel_info> channels() const override {
    std::lock_guard lock(channels_mutex_);
    return channels_;
  }

  dx_result read(std::span<dx_sample> out, uint32_t& count, uint32_t timeout_ms) override {
    count = queue_.drain(out, timeout_ms);
    // Read after the drain: a sample of a new channel was pushed after its channel was published.
    const uint32_t generation = generation_.load();
    if (generation == reported_generation_) return DX_OK;
    reported_generation_ = generation;
    return DX_CHANNELS_CHANGED;
  }

  dx_result command(const std::string& name, const std::string& args, std::string& reply) override {
    if (name != "trackers") return Device::command(name, args, reply);
    std::lock_guard lock(hub_mutex_);
    reply = hub_.describe(kit::monotonic_ns());
    return DX_OK;
  }

 private:
  void run(const std::stop_token& stop) {
    std::string priority, refused;
    const bool prepared = kit::prepare_reader_thread("slimevr", realtime_, priority, refused);
    set_reader_priority(priority);
    if (!prepared) {
      state_.set(DX_DEVICE_FAILED, refused);
      return;
    }
    std::array<uint8_t, kDatagramCapacity> buffer;
    std::vector<dx_sample> samples;
    std::vector<Reply> replies;
    while (!stop.stop_requested()) {
      socket_->wait(kWaitMs);
      samples.clear();
      replies.clear();
      {
        std::lock_guard lock(hub_mutex_);
        receive_all(buffer, samples, replies);
        hub_.tick(kit::monotonic_ns(), samples, replies);
        publish();
      }
      queue_.push(samples);
      for (const Reply& reply : replies) socket_->send(reply.bytes, reply.to);
    }
  }

  void receive_all(std::span<uint8_t> buffer, std::vector<dx_sample>& samples, std::vector<Reply>& replies) {
    for (int i = 0; i < kDatagramsPerTick; ++i) {
      size_t size = 0;
      Endpoint from;
      const UdpSocket::Receive r = socket_->receive(buffer, size, from);
      if (r == UdpSocket::Receive::None) return;
      if (r == UdpSocket::Receive::Truncated) {
        hub_.malformed("datagram of " + std::to_string(size) + " bytes is larger than any SlimeVR packet", from);
        continue;
      }
      hub_.receive(buffer.first(size), from, kit::monotonic_ns(), samples, replies);
    }
  }

  // Channels before samples (see read), then the counters and the status.
  void publish() {
    if (hub_.channels().size() != channels_size_) {
      {
        std::lock_guard lock(channels_mutex_);
        channels_ = hub_.channels();
      }
      channels_size_ = hub_.channels().size();
      generation_.fetch_add(1);
    }
    errors.store(hub_.counters().malformed + hub_.counters().reordered);
    publish_status();
  }

  void publish_status() {
    std::string reason;
    const dx_device_status status = hub_.status(reason);
    if (status == last_status_ && reason == last_reason_) return;
    host_.log(status == DX_DEVICE_STALLED ? DX_LOG_WARN : DX_LOG_INFO, reason);
    state_.set(status, reason);
    last_status_ = status;
    last_reason_ = reason;
  }

  kit::Host host_;
  std::unique_ptr<UdpSocket> socket_;
  std::mutex hub_mutex_;
  TrackerHub hub_;  // the reader's, and "trackers" under hub_mutex_
  kit::DeviceState state_;
  kit::SampleQueue queue_;
  const kit::Realtime realtime_;
  mutable std::mutex channels_mutex_;
  std::vector<dx_channel_info> channels_;
  size_t channels_size_ = 0;
  std::atomic<uint32_t> generation_{0};
  uint32_t reported_generation_ = 0;  // the host's thread only
  dx_device_status last_status_ = DX_DEVICE_CLOSED;
  std::string last_reason_;
  std::jthread reader_;  // last: stopped and joined before the rest is destroyed
};

bool read_config(const char* text, Endpoint& address, std::vector<SiteAssignment>& sites, kit::Realtime& realtime,
                 std::string& error) {
  kit::Config config;
  if (!kit::Config::parse(text, kKeys, config, error)) return false;
  int64_t port = 6969;
  if (!config.integer("udp_port", 1, 65535, port, error)) return false;
  const std::string bind = config.text("bind", "127.0.0.1");
  if (!parse_ipv4(bind, address.ip)) {
    error = "bind=" + bind + ": expected an IPv4 address such as 127.0.0.1 or 0.0.0.0";
    return false;
  }
  address.port = static_cast<uint16_t>(port);
  std::vector<std::string> items;
  return config.list("sites", items, error) && parse_sites(items, sites, error) &&
         kit::parse_realtime(config, realtime, error) && kit::check_realtime(realtime, error);
}

dx_result open_slimevr(const kit::Host& host, const char* text, std::unique_ptr<kit::Device>& out, std::string& error) {
  Endpoint address;
  std::vector<SiteAssignment> sites;
  kit::Realtime realtime = kit::Realtime::kAuto;
  if (!read_config(text, address, sites, realtime, error)) return DX_INVALID_ARGUMENT;
  std::unique_ptr<UdpSocket> socket = UdpSocket::bind(address, error);
  if (socket == nullptr) return DX_ERROR;  // busy or absent now, maybe not later: the host retries
  out = std::make_unique<SlimeVrDevice>(host, std::move(socket), std::move(sites), "UDP " + format_endpoint(address),
                                         realtime);
  return DX_OK;
}

constexpr kit::Driver kDriver{"slimevr", "1.0.0", kKeys, open_slimevr, nullptr};

}  // namespace
}  // namespace dx::slimevr

DX_KIT_DEVICE_PLUGIN(dx::slimevr::kDriver)

#include "glove_device.hpp"

#include <deixis/kit/config.hpp>

#include <sstream>

namespace dx::glove5dt {
namespace {

constexpr int kPollMs = 50;                // how soon the reader sees a stop request
constexpr float kAutoMinSpanFraction = 0.05f;  // auto calibration: ranges of at least 5 % of full scale

std::string join(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& s : items) text += (text.empty() ? "" : " ") + s;
  return text;
}

std::string side_name(const GloveIdentity& id) { return hand_name(id.hand); }

}  // namespace

GloveDevice::GloveDevice(std::unique_ptr<FrameSource> source, GloveIdentity identity, CalibrationOptions calibration,
                         kit::Realtime realtime)
    : source_(std::move(source)),
      identity_(std::move(identity)),
      queue_(dropped),
      realtime_(realtime),
      calibration_(std::move(calibration)) {
  state_.set(DX_DEVICE_CONNECTING, "waiting for the first packet: " + identity_.description);
  reader_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

GloveDevice::~GloveDevice() {
  reader_.request_stop();
  if (reader_.joinable()) reader_.join();
}

dx_device_status GloveDevice::status(std::string& reason) const { return state_.get(reason); }

std::vector<dx_channel_info> GloveDevice::channels() const {
  std::vector<dx_channel_info> list;
  const std::string side = side_name(identity_);
  list.push_back(kit::make_channel(DX_CHANNEL_ANALOG, side + "_glove", "", identity_.rate_hz,
                                   static_cast<uint32_t>(sensor_count(identity_.model))));
  if (identity_.has_tilt) {
    list.push_back(kit::make_channel(DX_CHANNEL_ANALOG, side + "_glove_tilt", "", identity_.rate_hz, 2, "deg"));
  }
  return list;
}

dx_result GloveDevice::read(std::span<dx_sample> out, uint32_t& count, uint32_t timeout_ms) {
  count = queue_.drain(out, timeout_ms);
  if (count == 0 && lost_.load()) return DX_DEVICE_LOST;
  return DX_OK;
}

void GloveDevice::run(std::stop_token stop) {
  std::string priority, refused;
  const bool prepared = kit::prepare_reader_thread("glove5dt", realtime_, priority, refused);
  set_reader_priority(priority);
  if (!prepared) {
    state_.set(DX_DEVICE_FAILED, refused);
    return;
  }
  std::vector<RawFrame> frames;
  while (!stop.stop_requested()) {
    frames.clear();
    std::string error;
    const FrameSource::Poll r = source_->poll(kPollMs, frames, error);
    errors.store(source_->malformed());
    if (r == FrameSource::Poll::Lost) {
      state_.set(DX_DEVICE_FAILED, "device lost: " + error);
      lost_.store(true);
      queue_.wake();
      return;
    }
    const uint64_t now = kit::monotonic_ns();
    for (const RawFrame& frame : frames) publish(frame, now);
  }
}

float GloveDevice::min_span() const {
  return calibration_.automatic ? kAutoMinSpanFraction * raw_full_scale(identity_.model) : 0.0f;
}

void GloveDevice::publish(const RawFrame& frame, uint64_t now_ns) {
  dx_sample samples[2];
  dx_sample& flex = samples[0] = kit::make_sample(0, DX_CHANNEL_ANALOG, now_ns);
  flex.data.analog.count = frame.count;
  Calibration::Result scaled;
  {
    std::lock_guard lock(mutex_);
    latest_ = frame;
    if (calibration_.automatic) calibration_.calibration.observe(frame.sensors());
    scaled = calibration_.calibration.apply(frame.sensors(), {flex.data.analog.values, frame.count}, min_span());
  }
  flex.flags = (scaled.calibrated ? 0u : DX_SAMPLE_UNCALIBRATED) | (scaled.clipped ? DX_SAMPLE_CLIPPED : 0u);
  flex.sequence = sequence_;
  size_t n = 1;
  if (identity_.has_tilt) {
    dx_sample& tilt = samples[n++] = kit::make_sample(1, DX_CHANNEL_ANALOG, now_ns);
    tilt.data.analog.count = 2;
    tilt.data.analog.values[0] = frame.pitch_deg;
    tilt.data.analog.values[1] = frame.roll_deg;
    tilt.sequence = sequence_;
  }
  ++sequence_;
  if (state_.status() != DX_DEVICE_STREAMING) state_.set(DX_DEVICE_STREAMING, "streaming: " + identity_.description);
  queue_.push(std::span<const dx_sample>(samples, n));
}

std::string GloveDevice::calibration_text() const {
  const Calibration& c = calibration_.calibration;
  std::ostringstream text;
  text << (c.complete(min_span()) ? "calibrated" : "uncalibrated")
       << (calibration_.automatic ? " auto" : " manual");
  const auto names = sensor_names(identity_.model);
  for (size_t i = 0; i < c.size(); ++i) text << " " << names[i] << "=" << c.lower(i) << ".." << c.upper(i);
  return text.str();
}

dx_result GloveDevice::calibrate_end(bool fist, std::string& reply) {
  std::lock_guard lock(mutex_);
  if (!latest_) {
    reply = "no reading from the glove yet: " + identity_.description;
    return DX_ERROR;
  }
  if (fist) {
    calibration_.calibration.set_upper(latest_->sensors());
  } else {
    calibration_.calibration.set_lower(latest_->sensors());
  }
  reply = calibration_text();
  return DX_OK;
}

dx_result GloveDevice::set_automatic(const std::string& args, std::string& reply) {
  std::lock_guard lock(mutex_);
  if (args == "on" || args == "1") {
    calibration_.automatic = true;
  } else if (args == "off" || args == "0") {
    calibration_.automatic = false;
  } else {
    reply = "auto_calibrate: expected 'on' or 'off', got '" + args + "'";
    return DX_INVALID_ARGUMENT;
  }
  reply = calibration_text();
  return DX_OK;
}

dx_result GloveDevice::save_or_load(bool save, const std::string& args, std::string& reply) {
  std::lock_guard lock(mutex_);
  const std::string path = args.empty() ? calibration_.path : args;
  const char* name = save ? "save_calibration" : "load_calibration";
  if (path.empty()) {
    reply = std::string(name) + ": give a PATH (the config has no calibration=PATH)";
    return DX_INVALID_ARGUMENT;
  }
  std::string error;
  const bool ok = save ? calibration_.calibration.save(path, error) : calibration_.calibration.load(path, error);
  if (!ok) {
    reply = error;
    return DX_ERROR;
  }
  reply = std::string(save ? "saved to " : "loaded from ") + path + ": " + calibration_text();
  return DX_OK;
}

dx_result GloveDevice::command(const std::string& name, const std::string& args, std::string& reply) {
  if (name == "roles") {
    reply = join(role_names(identity_.model, identity_.hand));
  } else if (name == "sensors") {
    std::vector<std::string> names;
    for (std::string_view n : sensor_names(identity_.model)) names.emplace_back(n);
    reply = join(names);
  } else if (name == "info") {
    reply = identity_.description;
  } else if (name == "calibration") {
    std::lock_guard lock(mutex_);
    reply = calibration_text();
  } else if (name == "calibrate_open" || name == "calibrate_fist") {
    return calibrate_end(name == "calibrate_fist", reply);
  } else if (name == "auto_calibrate") {
    return set_automatic(args, reply);
  } else if (name == "save_calibration" || name == "load_calibration") {
    return save_or_load(name == "save_calibration", args, reply);
  } else if (name == "reset_calibration") {
    std::lock_guard lock(mutex_);
    calibration_.calibration.clear();
    reply = calibration_text();
  } else {
    reply = "glove5dt: unknown command '" + name +
            "' (known: roles, sensors, info, calibration, calibrate_open, calibrate_fist, auto_calibrate, "
            "save_calibration, load_calibration, reset_calibration, stats)";
    return DX_NOT_SUPPORTED;
  }
  return DX_OK;
}

}  // namespace dx::glove5dt

#include "deixis/recording/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>

#include "deixis/recording/sample_codec.hpp"

namespace dx::recording {
namespace {

void append_float(std::string& out, float v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof(buffer), v).ptr;  // shortest exact
  out.append(buffer, end);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  for (;;) {
    const size_t comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    line.remove_prefix(comma + 1);
  }
}

// Which header column holds what (-1: absent).
struct Columns {
  int site = -1, t_ns = -1, t_s = -1, device_time_ns = -1, type = -1;
  int q[4] = {-1, -1, -1, -1};
  size_t count = 0;
};

int find_column(const std::vector<std::string_view>& header, std::initializer_list<std::string_view> names) {
  for (size_t i = 0; i < header.size(); ++i)
    for (std::string_view n : names)
      if (header[i] == n) return int(i);
  return -1;
}

Result<Columns> read_header(const std::vector<std::string_view>& header, const std::string& where) {
  Columns c;
  c.count = header.size();
  c.site = find_column(header, {"site", "channel"});
  c.t_ns = find_column(header, {"t_ns"});
  c.t_s = find_column(header, {"t_s"});
  c.device_time_ns = find_column(header, {"device_time_ns"});
  c.type = find_column(header, {"type"});
  // x/y/z/w, the export's v0..v3, or qx/qy/qz/qw (the orientation CSV `deixis eval vest` reads).
  const char* names[4][3] = {{"x", "v0", "qx"}, {"y", "v1", "qy"}, {"z", "v2", "qz"}, {"w", "v3", "qw"}};
  for (int i = 0; i < 4; ++i) c.q[i] = find_column(header, {names[i][0], names[i][1], names[i][2]});
  if (c.site < 0) return make_error("{}: header: no site (or channel) column", where);
  for (int i = 0; i < 4; ++i)
    if (c.q[i] < 0) return make_error("{}: header: no {} (or {}, {}) column", where, names[i][0], names[i][1], names[i][2]);
  return c;
}

bool parse_number(std::string_view text, double& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(out);
}
bool parse_uint(std::string_view text, uint64_t& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && !text.empty();
}

struct Row {
  std::string_view site;
  float q[4] = {};
  std::optional<uint64_t> t_ns;
  uint64_t device_time_ns = 0;
};

// One data row; the error names the field.
Result<Row> read_row(const std::vector<std::string_view>& f, const Columns& c) {
  Row row;
  row.site = f[size_t(c.site)];
  if (row.site.empty()) return make_error("field site: empty");
  if (row.site.size() >= DX_NAME_CAPACITY) return make_error("field site: '{}' is longer than {} bytes", row.site, DX_NAME_CAPACITY - 1);
  const char* names[4] = {"x", "y", "z", "w"};
  double norm = 0;
  for (int i = 0; i < 4; ++i) {
    double v = 0;
    if (!parse_number(f[size_t(c.q[i])], v)) return make_error("field {}: '{}' is not a number", names[i], f[size_t(c.q[i])]);
    row.q[i] = float(v);
    norm += v * v;
  }
  norm = std::sqrt(norm);
  if (std::abs(norm - 1.0) > 0.01) return make_error("fields x..w: not a unit quaternion (norm {:.4g})", norm);
  if (c.t_ns >= 0) {
    uint64_t t = 0;
    if (!parse_uint(f[size_t(c.t_ns)], t)) return make_error("field t_ns: '{}' is not an integer >= 0", f[size_t(c.t_ns)]);
    row.t_ns = t;
  } else if (c.t_s >= 0) {
    // Nanoseconds in 64 bits reach 1.8e10 s; a larger time would wrap into garbage.
    constexpr double kMaxSeconds = 1e10;
    double t = 0;
    if (!parse_number(f[size_t(c.t_s)], t) || t < 0 || t > kMaxSeconds)
      return make_error("field t_s: '{}' is not a time in seconds from 0 to 1e10", f[size_t(c.t_s)]);
    row.t_ns = uint64_t(std::llround(t * 1e9));
  }
  if (c.device_time_ns >= 0 && !f[size_t(c.device_time_ns)].empty() &&
      !parse_uint(f[size_t(c.device_time_ns)], row.device_time_ns))
    return make_error("field device_time_ns: '{}' is not an integer >= 0", f[size_t(c.device_time_ns)]);
  return row;
}

// Builds samples from rows: frames, timestamps, channels per site.
class CsvBuilder {
 public:
  explicit CsvBuilder(const OrientationCsvOptions& options) : options_(options) {}

  Status add(const Row& row) {
    const uint32_t channel = channel_of(row.site);
    const bool new_frame = samples_.empty() ||
                           (row.t_ns ? *row.t_ns != last_t_ : std::find(in_frame_.begin(), in_frame_.end(), channel) != in_frame_.end());
    if (new_frame && !samples_.empty()) ++frame_;
    if (new_frame) in_frame_.clear();
    in_frame_.push_back(channel);
    const uint64_t t = row.t_ns ? *row.t_ns : uint64_t(std::llround(double(frame_) * 1e9 / options_.rate_hz));
    if (!samples_.empty() && t < last_t_) return make_error("field t: {} ns is before the previous row's {} ns", t, last_t_);
    last_t_ = t;
    dx_sample s{};
    s.struct_size = sizeof(dx_sample);
    s.channel = channel;
    s.type = DX_CHANNEL_ORIENTATION;
    s.timestamp_ns = t;
    s.sequence = frame_;
    s.device_time_ns = row.device_time_ns;
    s.quality = DX_QUALITY_UNKNOWN;
    std::memcpy(s.data.orientation, row.q, sizeof(row.q));
    samples_.push_back(s);
    return {};
  }

  OrientationCsv finish() {
    double rate = options_.rate_hz;
    const double span_s = double(last_t_ - samples_.front().timestamp_ns) * 1e-9;
    if (rate <= 0 && frame_ > 0 && span_s > 0) rate = double(frame_) / span_s;
    for (dx_channel_info& c : channels_) c.rate_hz = float(rate);
    return {std::move(channels_), std::move(samples_)};
  }

 private:
  uint32_t channel_of(std::string_view site) {
    for (const dx_channel_info& c : channels_)
      if (site == c.name) return c.index;
    dx_channel_info c{};
    c.struct_size = sizeof(dx_channel_info);
    c.index = uint32_t(channels_.size());
    c.type = DX_CHANNEL_ORIENTATION;
    std::memcpy(c.name, site.data(), site.size());
    std::strncpy(c.frame, options_.frame.c_str(), sizeof(c.frame) - 1);
    channels_.push_back(c);
    return c.index;
  }

  const OrientationCsvOptions& options_;
  std::vector<dx_channel_info> channels_;
  std::vector<dx_sample> samples_;
  std::vector<uint32_t> in_frame_;  // channels seen in the current frame
  uint64_t frame_ = 0;
  uint64_t last_t_ = 0;
};

}  // namespace

size_t payload_value_count(const dx_channel_info& channel) {
  switch (channel.type) {
    case DX_CHANNEL_ORIENTATION: return 4;
    case DX_CHANNEL_ANALOG: return std::min<uint32_t>(channel.analog_count, DX_ANALOG_CAPACITY);
    case DX_CHANNEL_BUTTON: return 2;
    default: return 3;
  }
}

std::string export_csv_header(size_t value_columns) {
  std::string header = "t_ns,device_time_ns,device,channel,type";
  for (size_t i = 0; i < value_columns; ++i) header += ",v" + std::to_string(i);
  return header + "\n";
}

std::string export_csv_row(std::string_view device, std::string_view channel, const dx_sample& s, size_t value_columns) {
  std::string row = std::to_string(s.timestamp_ns) + "," + std::to_string(s.device_time_ns) + ",";
  row.append(device).append(",").append(channel).append(",").append(channel_type_name(s.type));
  size_t written = 0;
  auto floats = [&](const float* values, size_t count) {
    for (size_t i = 0; i < count; ++i, ++written) {
      row += ',';
      append_float(row, values[i]);
    }
  };
  switch (s.type) {
    case DX_CHANNEL_ORIENTATION: floats(s.data.orientation, 4); break;
    case DX_CHANNEL_ANALOG: floats(s.data.analog.values, std::min<uint32_t>(s.data.analog.count, DX_ANALOG_CAPACITY)); break;
    case DX_CHANNEL_BUTTON:
      row += "," + std::to_string(s.data.button.code) + "," + std::to_string(s.data.button.pressed);
      written = 2;
      break;
    default: floats(s.data.vector, 3); break;
  }
  for (; written < value_columns; ++written) row += ',';
  return row + "\n";
}

Result<OrientationCsv> parse_orientation_csv(std::string_view text, const std::string& file_name,
                                             const OrientationCsvOptions& options) {
  std::optional<Columns> columns;
  CsvBuilder builder(options);
  size_t line_number = 0, rows = 0;
  while (!text.empty()) {
    const size_t end = text.find('\n');
    const std::string_view line = trim(text.substr(0, end));
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
    ++line_number;
    if (line.empty() || line.front() == '#') continue;
    const std::string where = file_name + ":" + std::to_string(line_number);
    const std::vector<std::string_view> fields = split_fields(line);
    if (!columns) {
      auto header = read_header(fields, where);
      if (!header) return header.error();
      columns = *header;
      if (columns->t_ns < 0 && columns->t_s < 0 && !(options.rate_hz > 0))
        return make_error("{}: header: no t_ns or t_s column, and no rate given (rate=HZ)", where);
      continue;
    }
    if (fields.size() != columns->count)
      return make_error("{}: {} fields, the header has {}", where, fields.size(), columns->count);
    if (columns->type >= 0 && fields[size_t(columns->type)] != "orientation") continue;  // an export's other rows
    auto row = read_row(fields, *columns);
    if (!row) return make_error("{}: {}", where, row.error().message);
    if (Status s = builder.add(*row); !s) return make_error("{}: {}", where, s.message());
    ++rows;
  }
  if (!columns) return make_error("{}: empty (no header line)", file_name);
  if (rows == 0) return make_error("{}: no orientation rows", file_name);
  return builder.finish();
}

}  // namespace dx::recording

#include "deixis/recording/recording.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "deixis/recording/sample_codec.hpp"

namespace dx::recording {
namespace {

// The schema (docs/recording.md). Sample timestamps and sequences are stored as the int64 of
// the same bits; samples are inserted in host-timestamp order, so rowid order is replay order.
constexpr const char* kSchema = R"sql(
CREATE TABLE version (schema INTEGER NOT NULL, created_by TEXT NOT NULL);
CREATE TABLE devices (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, config TEXT NOT NULL);
CREATE TABLE channels (device INTEGER NOT NULL REFERENCES devices(id), channel INTEGER NOT NULL,
                       name TEXT NOT NULL, type INTEGER NOT NULL, frame TEXT NOT NULL, rate_hz REAL NOT NULL,
                       units TEXT NOT NULL, analog_count INTEGER NOT NULL, PRIMARY KEY (device, channel));
CREATE TABLE samples (device INTEGER NOT NULL, channel INTEGER NOT NULL, t_ns INTEGER NOT NULL,
                      device_time_ns INTEGER NOT NULL, sequence INTEGER NOT NULL, type INTEGER NOT NULL,
                      flags INTEGER NOT NULL, quality REAL NOT NULL, payload BLOB NOT NULL);
)sql";

constexpr const char* kSelectSamples =
    "SELECT device, channel, t_ns, device_time_ns, sequence, type, flags, quality, payload FROM samples "
    "WHERE ?1 = 0 OR device = ?1 ORDER BY rowid";

int64_t as_int64(uint64_t v) { return static_cast<int64_t>(v); }
uint64_t as_uint64(int64_t v) { return static_cast<uint64_t>(v); }

std::string unique_name(const std::vector<std::string>& taken, const std::string& name) {
  auto used = [&](const std::string& n) { return std::find(taken.begin(), taken.end(), n) != taken.end(); };
  if (!used(name)) return name;
  for (int n = 2;; ++n)
    if (!used(name + "#" + std::to_string(n))) return name + "#" + std::to_string(n);
}

void copy_name(char* out, size_t capacity, const std::string& text) {
  std::memset(out, 0, capacity);
  std::memcpy(out, text.data(), std::min(text.size(), capacity - 1));
}

}  // namespace

// ---- Writer ---------------------------------------------------------------------------------

Result<std::unique_ptr<Writer>> Writer::create(const std::string& path, WriterOptions options) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return make_error("{}: already exists (a recording is never overwritten)", path);
  std::unique_ptr<Writer> writer(new Writer(path, options));
  sqlite3* handle = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &handle, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  writer->db_ = sql::Connection(handle);
  if (rc != SQLITE_OK) return make_error("{}: cannot create: {}", path, writer->db_.last_error());
  if (Status s = writer->prepare(); !s) return s.error();
  return writer;
}

Writer::~Writer() {
  if (db_.get() != nullptr) (void)close();
}

Status Writer::prepare() {
  // WAL with a sync at every commit: a commit is durable, what came after it is what a crash loses.
  if (Status s = db_.exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL;"); !s) return fail("set up", s.message());
  if (Status s = db_.exec(kSchema); !s) return fail("create the schema", s.message());
  auto version = sql::Statement::prepare(db_, "INSERT INTO version (schema, created_by) VALUES (?, ?)");
  if (!version) return fail("create the schema", version.error().message);
  version->bind(1, int64_t(kSchemaVersion)).bind(2, std::string_view("deixis"));
  if (Status s = version->run(); !s) return fail("create the schema", s.message());
  auto insert = sql::Statement::prepare(
      db_, "INSERT INTO samples (device, channel, t_ns, device_time_ns, sequence, type, flags, quality, payload) "
           "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!insert) return fail("prepare", insert.error().message);
  insert_sample_.emplace(std::move(*insert));
  return begin();
}

Status Writer::fail(const std::string& what, const std::string& why) { return make_error("{}: cannot {}: {}", path_, what, why); }

Status Writer::begin() {
  if (Status s = db_.exec("BEGIN IMMEDIATE"); !s) return fail("begin a transaction", s.message());
  in_transaction_ = true;
  last_commit_ = std::chrono::steady_clock::now();
  return {};
}

Status Writer::commit() {
  if (!in_transaction_) return {};
  in_transaction_ = false;
  if (Status s = db_.exec("COMMIT"); !s) return fail("commit", s.message());
  committed_ = samples_;
  return begin();
}

Status Writer::commit_if_due() {
  const auto since = std::chrono::steady_clock::now() - last_commit_;
  if (std::chrono::duration<double>(since).count() < options_.commit_interval_s) return {};
  return commit();
}

Status Writer::close() {
  if (db_.get() == nullptr) return {};
  Status result;
  if (in_transaction_) {
    in_transaction_ = false;
    if (Status s = db_.exec("COMMIT"); !s) result = fail("commit", s.message());
    else committed_ = samples_;
  }
  insert_sample_.reset();
  if (result) (void)db_.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  db_ = sql::Connection();
  return result;
}

std::string Writer::device_name(int device) const {
  return device >= 1 && size_t(device) <= device_names_.size() ? device_names_[size_t(device - 1)] : "";
}

Result<int> Writer::add_device(const std::string& name, const std::string& config,
                               const std::vector<dx_channel_info>& channels) {
  const std::string unique = unique_name(device_names_, name);
  auto insert = sql::Statement::prepare(db_, "INSERT INTO devices (id, name, config) VALUES (?, ?, ?)");
  if (!insert) return fail("add a device", insert.error().message).error();
  const int id = int(device_names_.size()) + 1;
  insert->bind(1, int64_t(id)).bind(2, std::string_view(unique)).bind(3, std::string_view(config));
  if (Status s = insert->run(); !s) return fail("add device " + unique, s.message()).error();
  device_names_.push_back(unique);
  if (Status s = set_channels(id, channels); !s) return s.error();
  return id;
}

Status Writer::set_channels(int device, const std::vector<dx_channel_info>& channels) {
  auto remove = sql::Statement::prepare(db_, "DELETE FROM channels WHERE device = ?");
  auto insert = sql::Statement::prepare(
      db_, "INSERT INTO channels (device, channel, name, type, frame, rate_hz, units, analog_count) "
           "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  if (!remove || !insert) return fail("write channels", db_.last_error());
  remove->bind(1, int64_t(device));
  if (Status s = remove->run(); !s) return fail("write channels", s.message());
  for (uint32_t i = 0; i < channels.size(); ++i) {
    const dx_channel_info& c = channels[i];
    insert->reset();
    insert->bind(1, int64_t(device)).bind(2, int64_t(i)).bind(3, std::string_view(c.name));
    insert->bind(4, int64_t(c.type)).bind(5, std::string_view(c.frame)).bind(6, double(c.rate_hz));
    insert->bind(7, std::string_view(c.units)).bind(8, int64_t(c.analog_count));
    if (Status s = insert->run(); !s) return fail("write channel " + std::string(c.name), s.message());
  }
  return {};
}

Status Writer::append(int device, const dx_sample& s) {
  if (!insert_sample_) return fail("append", "the file is closed");
  const std::vector<uint8_t> payload = encode_payload(s);
  sql::Statement& insert = *insert_sample_;
  insert.reset();
  insert.bind(1, int64_t(device)).bind(2, int64_t(s.channel)).bind(3, as_int64(s.timestamp_ns));
  insert.bind(4, as_int64(s.device_time_ns)).bind(5, as_int64(s.sequence)).bind(6, int64_t(s.type));
  insert.bind(7, int64_t(s.flags)).bind(8, double(s.quality)).bind_blob(9, payload.data(), payload.size());
  if (Status st = insert.run(); !st) return fail("append a sample", st.message());
  ++samples_;
  return commit_if_due();
}

// ---- Reader ---------------------------------------------------------------------------------

Result<std::unique_ptr<Reader>> Reader::open(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return make_error("{}: no such recording", path);
  std::unique_ptr<Reader> reader(new Reader(path));
  // Read-write when possible, so that the WAL a killed writer left is recovered.
  const bool writable = access(path.c_str(), W_OK) == 0;
  sqlite3* handle = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &handle, writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY, nullptr);
  reader->db_ = sql::Connection(handle);
  if (rc != SQLITE_OK) return make_error("{}: cannot open: {}", path, reader->db_.last_error());
  sqlite3_busy_timeout(handle, 2000);
  if (Status s = reader->check_schema(); !s) return s.error();
  if (Status s = reader->load_devices(); !s) return s.error();
  return reader;
}

Status Reader::check_schema() {
  auto check = sql::Statement::prepare(db_, "PRAGMA quick_check");
  if (!check) return make_error("{}: not a Deixis recording ({})", path_, check.error().message);
  auto row = check->step();
  if (!row) return make_error("{}: not a Deixis recording ({})", path_, row.error().message);
  if (!*row || check->text(0) != "ok")
    return make_error("{}: damaged recording (integrity check: {})", path_, *row ? check->text(0) : "no answer");
  auto version = sql::Statement::prepare(db_, "SELECT schema FROM version");
  if (!version) return make_error("{}: not a Deixis recording (no version table)", path_);
  auto has = version->step();
  if (!has || !*has) return make_error("{}: not a Deixis recording (empty version table)", path_);
  if (version->integer(0) != kSchemaVersion)
    return make_error("{}: schema version {}, this build reads version {} (a newer or older Deixis wrote it)", path_,
                      version->integer(0), kSchemaVersion);
  return {};
}

Status Reader::load_devices() {
  auto devices = sql::Statement::prepare(db_, "SELECT id, name, config FROM devices ORDER BY id");
  auto channels = sql::Statement::prepare(
      db_, "SELECT device, channel, name, type, frame, rate_hz, units, analog_count FROM channels ORDER BY device, channel");
  if (!devices || !channels) return make_error("{}: not a Deixis recording ({})", path_, db_.last_error());
  for (;;) {
    auto row = devices->step();
    if (!row) return make_error("{}: devices: {}", path_, row.error().message);
    if (!*row) break;
    devices_.push_back({int(devices->integer(0)), devices->text(1), devices->text(2), {}});
  }
  for (;;) {
    auto row = channels->step();
    if (!row) return make_error("{}: channels: {}", path_, row.error().message);
    if (!*row) break;
    const int device = int(channels->integer(0));
    RecordedDevice* owner = const_cast<RecordedDevice*>(device_by_id(device));
    const int64_t index = channels->integer(1);
    const int64_t type = channels->integer(3);
    const std::string where = fmt::format("{}: channels row (device {}, channel {})", path_, device, index);
    if (owner == nullptr) return make_error("{}: field device: no such device", where);
    if (index != int64_t(owner->channels.size())) return make_error("{}: field channel: expected {}", where, owner->channels.size());
    if (!known_channel_type(type)) return make_error("{}: field type: unknown channel type {}", where, type);
    dx_channel_info info{};
    info.struct_size = sizeof(dx_channel_info);
    info.index = uint32_t(index);
    info.type = dx_channel_type(type);
    copy_name(info.name, sizeof(info.name), channels->text(2));
    copy_name(info.frame, sizeof(info.frame), channels->text(4));
    info.rate_hz = float(channels->real(5));
    copy_name(info.units, sizeof(info.units), channels->text(6));
    info.analog_count = uint32_t(std::clamp<int64_t>(channels->integer(7), 0, DX_ANALOG_CAPACITY));
    owner->channels.push_back(info);
  }
  return {};
}

const RecordedDevice* Reader::device_by_id(int id) const {
  for (const RecordedDevice& d : devices_)
    if (d.id == id) return &d;
  return nullptr;
}

Result<const RecordedDevice*> Reader::find_device(const std::string& name) const {
  std::string names;
  for (const RecordedDevice& d : devices_) {
    if (d.name == name) return &d;
    names += (names.empty() ? "" : ", ") + d.name;
  }
  return make_error("{}: no device '{}' in the recording (it has: {})", path_, name, names.empty() ? "none" : names);
}

Result<Reader::Cursor> Reader::samples(int device) const {
  auto statement = sql::Statement::prepare(db_, kSelectSamples);
  if (!statement) return make_error("{}: samples: {}", path_, statement.error().message);
  statement->bind(1, int64_t(device));
  return Cursor(*this, std::move(*statement), device);
}

void Reader::Cursor::rewind() {
  statement_.reset();
  statement_.bind(1, int64_t(device_));
  row_ = 0;
}

Result<bool> Reader::Cursor::next(RecordedSample& out) {
  auto row = statement_.step();
  if (!row) return make_error("{}: samples row {}: {}", reader_->path_, row_ + 1, row.error().message);
  if (!*row) return false;
  ++row_;
  auto decoded = reader_->decode_row(statement_);
  if (!decoded) return make_error("{}: samples row {}: {}", reader_->path_, row_, decoded.error().message);
  out = *decoded;
  return true;
}

Result<RecordedSample> Reader::decode_row(const sql::Statement& row) const {
  RecordedSample out;
  out.device = int(row.integer(0));
  const RecordedDevice* device = device_by_id(out.device);
  if (device == nullptr) return make_error("field device: no device {}", out.device);
  const int64_t channel = row.integer(1);
  if (channel < 0 || channel >= int64_t(device->channels.size()))
    return make_error("field channel: {} is not a channel of {} ({} channels)", channel, device->name, device->channels.size());
  dx_sample& s = out.sample;
  std::memset(&s, 0, sizeof(s));
  s.struct_size = sizeof(dx_sample);
  s.channel = uint32_t(channel);
  // Compared as a number first: an out-of-range value is no dx_channel_type at all.
  const int64_t type = row.integer(5);
  if (!known_channel_type(type) || dx_channel_type(type) != device->channels[size_t(channel)].type)
    return make_error("field type: {} on {} channel '{}'", type, channel_type_name(device->channels[size_t(channel)].type),
                      device->channels[size_t(channel)].name);
  s.type = dx_channel_type(type);
  s.timestamp_ns = as_uint64(row.integer(2));
  s.device_time_ns = as_uint64(row.integer(3));
  s.sequence = as_uint64(row.integer(4));
  s.flags = uint32_t(row.integer(6));
  s.quality = float(row.real(7));
  std::string error;
  if (!decode_payload(row.blob(8), s, error)) return make_error("field payload: {}", error);
  return out;
}

Result<Summary> Reader::summary() const {
  Summary summary;
  for (const RecordedDevice& d : devices_) {
    DeviceSummary ds{d, {}, 0};
    for (const dx_channel_info& c : d.channels) ds.channels.push_back({c, 0});
    summary.devices.push_back(std::move(ds));
  }
  auto counts = sql::Statement::prepare(
      db_, "SELECT device, channel, count(*), min(t_ns), max(t_ns) FROM samples GROUP BY device, channel");
  if (!counts) return make_error("{}: samples: {}", path_, counts.error().message);
  bool any = false;
  for (;;) {
    auto row = counts->step();
    if (!row) return make_error("{}: samples: {}", path_, row.error().message);
    if (!*row) break;
    const int device = int(counts->integer(0));
    const int64_t channel = counts->integer(1);
    auto it = std::find_if(summary.devices.begin(), summary.devices.end(), [&](const auto& d) { return d.device.id == device; });
    if (it == summary.devices.end() || channel < 0 || channel >= int64_t(it->channels.size()))
      return make_error("{}: samples: {} rows of device {} channel {}, which the file does not describe", path_,
                        counts->integer(2), device, channel);
    const uint64_t n = uint64_t(counts->integer(2));
    it->channels[size_t(channel)].samples = n;
    it->samples += n;
    summary.samples += n;
    const uint64_t first = as_uint64(counts->integer(3)), last = as_uint64(counts->integer(4));
    summary.first_ns = any ? std::min(summary.first_ns, first) : first;
    summary.last_ns = any ? std::max(summary.last_ns, last) : last;
    any = true;
  }
  return summary;
}

}  // namespace dx::recording

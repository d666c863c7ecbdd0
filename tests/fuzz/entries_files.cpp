// Entry points of the file parsers: assets, scenarios, vests, CSV, recordings, the gesture
// database. Files the API only opens by path go through a scratch file.
#include <string>
#include <string_view>

#include "deixis/asset/bvh_import.hpp"
#include "deixis/asset/gltf_import.hpp"
#include "deixis/asset/scenario.hpp"
#include "deixis/gesture/database.hpp"
#include "deixis/recording/csv.hpp"
#include "deixis/recording/recording.hpp"
#include "deixis/vest/vest_file.hpp"
#include "fuzz_entries.hpp"

namespace dx::fuzz {
namespace {

std::string_view as_text(std::span<const uint8_t> data) {
  return {reinterpret_cast<const char*>(data.data()), data.size()};
}

template <class T>
Outcome outcome_of(const Result<T>& result) {
  if (result) return {true, ""};
  return {false, result.error().message};
}

// Reads every sample of an open recording, as `deixis recording export` would.
Outcome read_recording(const recording::Reader& reader) {
  if (auto summary = reader.summary(); !summary) return outcome_of(summary);
  if (!reader.devices().empty())
    if (auto device = reader.find_device(reader.devices().front().name); !device) return outcome_of(device);
  auto cursor = reader.samples();
  if (!cursor) return outcome_of(cursor);
  recording::RecordedSample sample;
  for (;;) {
    auto more = cursor->next(sample);
    if (!more) return outcome_of(more);
    if (!*more) return {true, ""};
  }
}

// Everything `deixis db list/show` and the pointing command read from a database.
Outcome read_database(const GestureDatabase& db) {
  auto clusters = db.list_clusters();
  if (!clusters) return outcome_of(clusters);
  for (const auto& cluster : *clusters) {
    if (auto loaded = db.load_cluster(cluster.name); !loaded) return outcome_of(loaded);
    if (auto settings = db.cluster_settings(cluster.name); !settings) return outcome_of(settings);
  }
  return outcome_of(db.recent_changes());
}

}  // namespace

Outcome gltf(std::span<const uint8_t> data) {
  // The importer tells .glb from .gltf by the magic bytes, not by the name.
  GltfImportOptions options;
  options.max_file_bytes = 1u << 20;
  return outcome_of(load_gltf(write_scratch_file("input.gltf", data), options));
}

Outcome bvh(std::span<const uint8_t> data) { return outcome_of(parse_bvh(as_text(data), "input.bvh")); }

Outcome scenario(std::span<const uint8_t> data) {
  return outcome_of(parse_scenario(std::string(as_text(data)), "input.json"));
}

Outcome vest(std::span<const uint8_t> data) { return outcome_of(vest::parse_vest(as_text(data), "input.json")); }

Outcome orientation_csv(std::span<const uint8_t> data) {
  // The options byte: bit 0 a rate (a file without a time column needs one), bit 1 the frame.
  if (data.empty()) return {false, "no options byte"};
  recording::OrientationCsvOptions options;
  options.rate_hz = (data[0] & 1) ? 120.0 : 0.0;
  options.frame = (data[0] & 2) ? "enu" : "y_up";
  return outcome_of(recording::parse_orientation_csv(as_text(data.subspan(1)), "input.csv", options));
}

Outcome dxrec(std::span<const uint8_t> data) {
  auto reader = recording::Reader::open(write_scratch_file("input.dxrec", data));
  if (!reader) return outcome_of(reader);
  return read_recording(**reader);
}

Outcome gesture_db(std::span<const uint8_t> data) {
  const std::string path = write_scratch_file("input.db", data);
  {
    auto db = GestureDatabase::open(path, DbOpenMode::kReadOnly);
    if (!db) return outcome_of(db);
    if (auto read = read_database(*db); !read.accepted) return read;
  }
  // Opening for writing migrates an old schema; undo replays the journal's rows.
  auto db = GestureDatabase::open(path, DbOpenMode::kReadWrite);
  if (!db) return outcome_of(db);
  db->set_busy_timeout(std::chrono::milliseconds(0));
  (void)db->undo_last_change();  // an empty journal is an error, and a fine outcome
  return read_database(*db);
}

}  // namespace dx::fuzz

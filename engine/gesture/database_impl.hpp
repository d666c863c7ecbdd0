#pragma once
// Private to the gesture database's sources: the connection with its error helpers, the schema
// (database_schema.cpp), the row readers and writers shared by database.cpp (open, read, add,
// remove) and database_changes.cpp (refine, replace, settings), and the undo journal
// (database_journal.cpp).
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/gesture/database.hpp"
#include "sqlite.hpp"

namespace dx {

// The columns of a data table, in the order the journal copies them: version 1's, then the
// ones version 2 added.
struct TableColumns {
  const char* table;
  std::vector<const char*> v1;
  std::vector<const char*> v2;
};
const TableColumns& skeleton_columns();
const TableColumns& cluster_columns();
const TableColumns& example_columns();
// "a, b, c" of all columns (v1 and v2), each prefixed with `prefix` (e.g. "e.").
std::string column_list(const TableColumns& table, std::string_view prefix = "");

// Schema SQL. Version 1 exactly as it shipped (a fresh file is created as version 1 then
// migrated, so both paths give the same tables); the migration to version 2 with the journal.
extern const char* const kGestureSchemaV1;
std::string gesture_migration_to_v2();

std::string pointing_to_json(const PointingOptions& p);
std::optional<PointingOptions> pointing_from_json(const std::string& text);

// A cluster row, as the writers need it.
struct ClusterRow {
  int64_t id = 0;
  std::string name;
  std::string gesture;
  std::string arm;
  int64_t skeleton_id = 0;
  PointingOptions pointing;
};

// An example row: its metadata and, when asked for, its source motion.
struct ExampleRow {
  int64_t id = 0;
  int64_t skeleton_id = 0;
  ExampleInfo info;
  Motion motion;
};

// One change, as the journal records it before the change is made.
struct JournalChange {
  std::string kind;         // add | refine | replace | remove | remove_cluster | settings
  std::string description;  // "refine of 'ex3' in cluster 'point'"
  int64_t cluster_id = 0;
  bool cluster_created = false;   // the change creates the cluster row (nothing to keep)
  std::vector<int64_t> example_ids;  // example rows it alters or removes (kept as they are)
};

// "refine of 'ex3' in cluster 'point'": a journal entry's description.
std::string describe_change(std::string_view kind, std::string_view example, std::string_view cluster);

struct GestureDatabase::Impl {
  std::string path;
  sql::Connection db;
  int version = kGestureSchemaVersion;  // of the open file (1 only when opened read-only)
  std::chrono::milliseconds busy_timeout = kGestureDbBusyTimeout;

  Error fail(std::string_view what) const;
  // A failed SQLite call: the locked-by-another-process message when it was busy.
  Error sql_fail(std::string_view during, const std::string& message) const;
  Status begin_write(sql::Transaction& transaction) const;
  Status commit(sql::Transaction& transaction, std::string_view what) const;
  // Prepares, binds integers ?1, ?2, ... and runs one statement.
  Status run(std::string_view during, std::string_view sql, std::initializer_list<int64_t> values) const;

  Status check_schema(bool writable);
  Status check_columns(const TableColumns& table, bool with_v2) const;
  Status migrate_to_v2();

  Result<int64_t> store_skeleton(const Skeleton& skeleton, const std::string& name);
  Result<Skeleton> read_skeleton(int64_t id) const;
  Status update_timing(int64_t cluster_id);
  Status remove_orphan_skeletons();

  Result<std::optional<ClusterRow>> find_cluster(std::string_view name) const;
  Result<ClusterRow> require_cluster(std::string_view name) const;  // an error naming it when absent
  // A source motion from its row's BLOBs; an error naming the example when sizes disagree.
  Result<Motion> decode_motion(const std::string& name, float frame_rate, size_t frames, size_t joints,
                               std::span<const uint8_t> translations, std::span<const uint8_t> rotations) const;
  Result<std::optional<ExampleRow>> find_example(int64_t cluster_id, std::string_view name, bool with_motion) const;
  // Gesture, arm and skeleton topology of `input` against the cluster's.
  Status check_compatible(const ExampleInput& input, const ClusterRow& cluster, const std::string& label) const;
  Status check_topology(const Skeleton& skeleton, const ClusterRow& cluster, const std::string& label) const;
  // The stroke (detected, or the given one checked) and the metadata at it.
  Result<ExampleInfo> analyse(const ExampleInput& input, const PointingOptions& pointing, const std::string& label) const;
  Result<int64_t> insert_cluster(const ExampleInput& input, int64_t skeleton_id, const PointingOptions& pointing);
  Result<int64_t> insert_example(int64_t cluster_id, int64_t skeleton_id, const ExampleInfo& info, const Motion& motion);
  Status update_example(int64_t example_id, int64_t skeleton_id, const ExampleInfo& info, const Motion& motion);

  // The journal (database_journal.cpp). record() runs before the change touches anything and
  // trims the journal to kGestureJournalLength entries.
  Result<int64_t> journal_record(const JournalChange& change);
  Status journal_created_example(int64_t journal_id, int64_t example_id);
  Result<std::string> journal_undo();
};

// Checks an ExampleInput's pointers, names, skeleton and motion (no database needed).
Status validate_input(const ExampleInput& input, const std::string& label, bool need_name = true);

// The example metadata columns read_example_info reads, in order, from column `first` on.
// Version 1 files have no demonstrations column: 1 is read instead.
std::string example_info_columns(int version);
ExampleInfo read_example_info(const sql::Statement& stmt, int first);

}  // namespace dx

// The gesture database's schema: version 1 as it shipped, the migration to version 2 (example
// demonstrations, cluster settings, the undo journal) and the checks on open.
// docs/gestures.md describes every column.
#include <algorithm>

#include <nlohmann/json.hpp>

#include "database_impl.hpp"

namespace dx {

const char* const kGestureSchemaV1 = R"sql(
CREATE TABLE skeletons (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  joint_count INTEGER NOT NULL,
  joint_names TEXT NOT NULL,
  parents BLOB NOT NULL,
  rest BLOB NOT NULL
);
CREATE TABLE clusters (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  gesture TEXT NOT NULL,
  arm TEXT NOT NULL CHECK (arm IN ('right', 'left')),
  skeleton_id INTEGER NOT NULL REFERENCES skeletons(id),
  frame_rate REAL NOT NULL,
  frame_count INTEGER NOT NULL,
  stroke_frame INTEGER NOT NULL,
  pointing TEXT NOT NULL
);
CREATE TABLE examples (
  id INTEGER PRIMARY KEY,
  cluster_id INTEGER NOT NULL REFERENCES clusters(id),
  name TEXT NOT NULL,
  skeleton_id INTEGER NOT NULL REFERENCES skeletons(id),
  frame_rate REAL NOT NULL,
  frame_count INTEGER NOT NULL,
  joint_count INTEGER NOT NULL,
  root_translations BLOB NOT NULL,
  rotations BLOB NOT NULL,
  stroke_time_s REAL NOT NULL,
  wrist_x REAL NOT NULL, wrist_y REAL NOT NULL, wrist_z REAL NOT NULL,
  wrist_qx REAL NOT NULL, wrist_qy REAL NOT NULL, wrist_qz REAL NOT NULL, wrist_qw REAL NOT NULL,
  tip_x REAL NOT NULL, tip_y REAL NOT NULL, tip_z REAL NOT NULL,
  dir_x REAL NOT NULL, dir_y REAL NOT NULL, dir_z REAL NOT NULL,
  UNIQUE (cluster_id, name)
);
)sql";

const TableColumns& skeleton_columns() {
  static const TableColumns table{"skeletons", {"id", "name", "joint_count", "joint_names", "parents", "rest"}, {}};
  return table;
}
const TableColumns& cluster_columns() {
  static const TableColumns table{
      "clusters",
      {"id", "name", "gesture", "arm", "skeleton_id", "frame_rate", "frame_count", "stroke_frame", "pointing"},
      {"settings"}};
  return table;
}
const TableColumns& example_columns() {
  static const TableColumns table{
      "examples",
      {"id", "cluster_id", "name", "skeleton_id", "frame_rate", "frame_count", "joint_count", "root_translations",
       "rotations", "stroke_time_s", "wrist_x", "wrist_y", "wrist_z", "wrist_qx", "wrist_qy", "wrist_qz", "wrist_qw",
       "tip_x", "tip_y", "tip_z", "dir_x", "dir_y", "dir_z"},
      {"demonstrations"}};
  return table;
}

std::string column_list(const TableColumns& table, std::string_view prefix) {
  std::string out;
  for (const auto* columns : {&table.v1, &table.v2})
    for (const char* column : *columns) out += fmt::format("{}{}{}", out.empty() ? "" : ", ", prefix, column);
  return out;
}

namespace {

// The journal's copy of a data table: the same columns, untyped (values are copied as they
// are) and unconstrained, plus the journal entry they belong to.
std::string journal_copy_table(const TableColumns& table) {
  return fmt::format("CREATE TABLE journal_{0} (journal_id INTEGER NOT NULL, {1});\n"
                     "CREATE INDEX journal_{0}_entry ON journal_{0} (journal_id);\n",
                     table.table, column_list(table));
}

}  // namespace

std::string gesture_migration_to_v2() {
  std::string sql = R"sql(
ALTER TABLE examples ADD COLUMN demonstrations INTEGER NOT NULL DEFAULT 1;
ALTER TABLE clusters ADD COLUMN settings TEXT NOT NULL DEFAULT '{}';
CREATE TABLE journal (
  id INTEGER PRIMARY KEY,
  kind TEXT NOT NULL,
  description TEXT NOT NULL,
  cluster_id INTEGER NOT NULL,
  cluster_created INTEGER NOT NULL,
  created_example_id INTEGER
);
)sql";
  for (const auto* table : {&skeleton_columns(), &cluster_columns(), &example_columns()})
    sql += journal_copy_table(*table);
  sql += "PRAGMA user_version = 2;\n";
  return sql;
}

std::string pointing_to_json(const PointingOptions& p) {
  nlohmann::ordered_json j;
  j["hand_axis"] = {p.hand_axis.x, p.hand_axis.y, p.hand_axis.z};
  j["hand_tip_offset"] = p.hand_tip_offset;
  j["distal_extension"] = p.distal_extension;
  j["use_fingers"] = p.use_fingers;
  return j.dump();
}

std::optional<PointingOptions> pointing_from_json(const std::string& text) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  PointingOptions p;
  try {
    const auto& axis = j.at("hand_axis");
    p.hand_axis = {axis.at(0).get<float>(), axis.at(1).get<float>(), axis.at(2).get<float>()};
    p.hand_tip_offset = j.at("hand_tip_offset").get<float>();
    p.distal_extension = j.at("distal_extension").get<float>();
    p.use_fingers = j.at("use_fingers").get<bool>();
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
  return p;
}

Status GestureDatabase::Impl::check_columns(const TableColumns& table, bool with_v2) const {
  auto info = sql::Statement::prepare(db, fmt::format("PRAGMA table_info({})", table.table));
  if (!info) return fail(fmt::format("broken gesture database ({})", info.error().message));
  std::vector<std::string> present;
  for (;;) {
    auto r = info->step();
    if (!r) return fail(fmt::format("broken gesture database ({})", r.error().message));
    if (!*r) break;
    present.push_back(info->text(1));
  }
  if (present.empty()) return fail(fmt::format("broken gesture database: no table '{}'", table.table));
  for (const auto* columns : {&table.v1, &table.v2}) {
    if (columns == &table.v2 && !with_v2) break;
    for (const char* column : *columns)
      if (std::find(present.begin(), present.end(), column) == present.end())
        return fail(fmt::format("broken gesture database: table '{}' has no column '{}'", table.table, column));
  }
  return {};
}

Status GestureDatabase::Impl::migrate_to_v2() {
  sql::Transaction transaction(db);
  if (auto s = begin_write(transaction); !s) return s;
  // Another process may have migrated it while this one waited for the lock.
  auto current = sql::Statement::prepare(db, "PRAGMA user_version");
  if (!current) return sql_fail("migrating to schema version 2", current.error().message);
  if (auto r = current->step(); !r) return sql_fail("migrating to schema version 2", r.error().message);
  if (current->integer(0) == 1)
    if (auto s = db.exec(gesture_migration_to_v2().c_str()); !s) return sql_fail("migrating to schema version 2", s.message());
  if (auto s = commit(transaction, "migrating to schema version 2"); !s) return s;
  version = 2;
  return {};
}

Status GestureDatabase::Impl::check_schema(bool writable) {
  auto version_stmt = sql::Statement::prepare(db, "PRAGMA user_version");
  if (!version_stmt) return fail(fmt::format("not a gesture database ({})", version_stmt.error().message));
  auto row = version_stmt->step();
  if (!row) return fail(fmt::format("not a gesture database ({})", row.error().message));
  const int64_t file_version = version_stmt->integer(0);

  auto tables_stmt = sql::Statement::prepare(db, "SELECT count(*) FROM sqlite_master");
  if (!tables_stmt) return fail(fmt::format("not a gesture database ({})", tables_stmt.error().message));
  if (auto r = tables_stmt->step(); !r) return fail(fmt::format("not a gesture database ({})", r.error().message));
  const int64_t objects = tables_stmt->integer(0);

  if (file_version > kGestureSchemaVersion)
    return fail(fmt::format("gesture schema version {} is newer than this build supports ({}); update deixis",
                            file_version, kGestureSchemaVersion));
  if (file_version == 0) {
    if (objects > 0) return fail("not a gesture database (it has other tables and no gesture schema version)");
    if (!writable) return fail("empty database (no gesture schema); open it for writing to create one");
    sql::Transaction transaction(db);
    if (auto s = begin_write(transaction); !s) return s;
    const std::string schema = std::string(kGestureSchemaV1) + gesture_migration_to_v2();
    if (auto s = db.exec(schema.c_str()); !s) return sql_fail("creating the schema", s.message());
    return commit(transaction, "creating the schema");
  }
  if (file_version < 0) return fail(fmt::format("unknown gesture schema version {}", file_version));
  version = int(file_version);
  const bool v2 = version >= 2;
  for (const auto* table : {&skeleton_columns(), &cluster_columns(), &example_columns()})
    if (auto s = check_columns(*table, v2); !s) return s;
  if (v2) {
    auto journal = sql::Statement::prepare(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name IN "
                                               "('journal', 'journal_skeletons', 'journal_clusters', 'journal_examples')");
    if (!journal) return fail(fmt::format("broken gesture database ({})", journal.error().message));
    if (auto r = journal->step(); !r) return fail(fmt::format("broken gesture database ({})", r.error().message));
    if (journal->integer(0) != 4) return fail("broken gesture database: the change journal's tables are missing");
  }
  if (version == 1 && writable) return migrate_to_v2();
  return {};
}

}  // namespace dx

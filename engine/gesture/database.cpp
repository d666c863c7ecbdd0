#include "deixis/gesture/database.hpp"

#include <cstring>
#include <filesystem>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "deixis/gesture/time_warp.hpp"
#include "sqlite.hpp"

namespace dx {

namespace {

static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::quat) == 16, "BLOBs are packed float32");

// Schema version 1. docs/gestures.md describes every column.
constexpr const char* kSchema = R"sql(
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
PRAGMA user_version = 1;
)sql";

struct TableColumns {
  const char* table;
  std::vector<const char*> columns;
};
const std::vector<TableColumns>& required_columns() {
  static const std::vector<TableColumns> tables = {
      {"skeletons", {"id", "name", "joint_count", "joint_names", "parents", "rest"}},
      {"clusters", {"id", "name", "gesture", "arm", "skeleton_id", "frame_rate", "frame_count", "stroke_frame", "pointing"}},
      {"examples", {"id", "cluster_id", "name", "skeleton_id", "frame_rate", "frame_count", "joint_count",
                    "root_translations", "rotations", "stroke_time_s", "wrist_x", "wrist_y", "wrist_z", "wrist_qx",
                    "wrist_qy", "wrist_qz", "wrist_qw", "tip_x", "tip_y", "tip_z", "dir_x", "dir_y", "dir_z"}},
  };
  return tables;
}

template <class T>
std::vector<T> from_blob(std::span<const uint8_t> blob) {
  std::vector<T> out(blob.size() / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), blob.data(), out.size() * sizeof(T));
  return out;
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

bool same_topology(const Skeleton& a, const Skeleton& b) {
  return a.joint_names == b.joint_names && a.parents == b.parents;
}

}  // namespace

struct GestureDatabase::Impl {
  std::string path;
  sql::Connection db;

  Error fail(std::string_view what) const { return make_error("{}: {}", path, what); }
  Error sql_fail(std::string_view during, const std::string& message) const {
    return make_error("{}: {} failed ({})", path, during, message);
  }

  Status check_schema(bool writable);
  Result<int64_t> store_skeleton(const Skeleton& skeleton, const std::string& name);
  Result<Skeleton> read_skeleton(int64_t id) const;
  Status update_timing(int64_t cluster_id);
  Status remove_orphan_skeletons();
};

Status GestureDatabase::Impl::check_schema(bool writable) {
  auto version_stmt = sql::Statement::prepare(db, "PRAGMA user_version");
  if (!version_stmt) return fail(fmt::format("not a gesture database ({})", version_stmt.error().message));
  auto row = version_stmt->step();
  if (!row) return fail(fmt::format("not a gesture database ({})", row.error().message));
  const int64_t version = version_stmt->integer(0);

  auto tables_stmt = sql::Statement::prepare(db, "SELECT count(*) FROM sqlite_master");
  if (!tables_stmt) return fail(fmt::format("not a gesture database ({})", tables_stmt.error().message));
  if (auto r = tables_stmt->step(); !r) return fail(fmt::format("not a gesture database ({})", r.error().message));
  const int64_t objects = tables_stmt->integer(0);

  if (version > kGestureSchemaVersion)
    return fail(fmt::format("gesture schema version {} is newer than this build supports ({}); update deixis",
                            version, kGestureSchemaVersion));
  if (version == 0) {
    if (objects > 0) return fail("not a gesture database (it has other tables and no gesture schema version)");
    if (!writable) return fail("empty database (no gesture schema); open it for writing to create one");
    sql::Transaction transaction(db);
    if (auto s = transaction.begin(); !s) return sql_fail("creating the schema", s.message());
    if (auto s = db.exec(kSchema); !s) return sql_fail("creating the schema", s.message());
    if (auto s = transaction.commit(); !s) return sql_fail("creating the schema", s.message());
    return {};
  }
  if (version < 0) return fail(fmt::format("unknown gesture schema version {}", version));
  for (const auto& table : required_columns()) {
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
    for (const char* column : table.columns)
      if (std::find(present.begin(), present.end(), column) == present.end())
        return fail(fmt::format("broken gesture database: table '{}' has no column '{}'", table.table, column));
  }
  return {};
}

Result<int64_t> GestureDatabase::Impl::store_skeleton(const Skeleton& skeleton, const std::string& name) {
  const std::string names = nlohmann::json(skeleton.joint_names).dump();
  std::vector<int32_t> parents(skeleton.parents.begin(), skeleton.parents.end());
  std::vector<float> rest;
  rest.reserve(skeleton.size() * 10);
  for (const auto& t : skeleton.rest_local) {
    const float values[10] = {t.translation.x, t.translation.y, t.translation.z, t.rotation.x, t.rotation.y,
                              t.rotation.z,    t.rotation.w,    t.scale.x,       t.scale.y,    t.scale.z};
    rest.insert(rest.end(), values, values + 10);
  }
  // Examples recorded on one skeleton (same joints and rest pose) share its row and its name.
  auto find = sql::Statement::prepare(
      db, "SELECT id FROM skeletons WHERE joint_count = ?2 AND joint_names = ?3 AND parents = ?4 AND rest = ?5 "
          "ORDER BY id LIMIT 1");
  if (!find) return sql_fail("looking up a skeleton", find.error().message);
  find->bind(2, int64_t(skeleton.size())).bind(3, names);
  find->bind_blob(4, parents.data(), parents.size() * sizeof(int32_t)).bind_blob(5, rest.data(), rest.size() * sizeof(float));
  auto found = find->step();
  if (!found) return sql_fail("looking up a skeleton", found.error().message);
  if (*found) return find->integer(0);

  auto insert = sql::Statement::prepare(
      db, "INSERT INTO skeletons (name, joint_count, joint_names, parents, rest) VALUES (?1, ?2, ?3, ?4, ?5)");
  if (!insert) return sql_fail("storing a skeleton", insert.error().message);
  insert->bind(1, name).bind(2, int64_t(skeleton.size())).bind(3, names);
  insert->bind_blob(4, parents.data(), parents.size() * sizeof(int32_t)).bind_blob(5, rest.data(), rest.size() * sizeof(float));
  if (auto s = insert->run(); !s) return sql_fail("storing a skeleton", s.message());
  return sqlite3_last_insert_rowid(db.get());
}

Result<Skeleton> GestureDatabase::Impl::read_skeleton(int64_t id) const {
  auto stmt = sql::Statement::prepare(db, "SELECT name, joint_count, joint_names, parents, rest FROM skeletons WHERE id = ?1");
  if (!stmt) return sql_fail("reading a skeleton", stmt.error().message);
  stmt->bind(1, id);
  auto row = stmt->step();
  if (!row) return sql_fail("reading a skeleton", row.error().message);
  if (!*row) return fail(fmt::format("broken gesture database: skeleton {} is missing", id));
  const size_t n = size_t(stmt->integer(1));
  const auto names = nlohmann::json::parse(stmt->text(2), nullptr, false);
  const auto parents = stmt->blob(3);
  const auto rest = stmt->blob(4);
  if (!names.is_array() || names.size() != n || parents.size() != n * 4 || rest.size() != n * 40)
    return fail(fmt::format("broken gesture database: skeleton {} ('{}') has inconsistent joint data", id, stmt->text(0)));
  Skeleton skeleton;
  for (const auto& name : names) {
    if (!name.is_string()) return fail(fmt::format("broken gesture database: skeleton {} has a joint name that is not text", id));
    skeleton.joint_names.push_back(name.get<std::string>());
  }
  for (int32_t p : from_blob<int32_t>(parents)) skeleton.parents.push_back(p);
  const auto values = from_blob<float>(rest);
  for (size_t i = 0; i < n; ++i) {
    const float* v = &values[i * 10];
    Transform t;
    t.translation = {v[0], v[1], v[2]};
    t.rotation = glm::quat(v[6], v[3], v[4], v[5]);
    t.scale = {v[7], v[8], v[9]};
    skeleton.rest_local.push_back(t);
  }
  if (auto s = skeleton.validate(); !s) return fail(fmt::format("broken gesture database: {}", s.message()));
  return skeleton;
}

// The cluster's common timing from all its examples (same rule as align_cluster).
Status GestureDatabase::Impl::update_timing(int64_t cluster_id) {
  auto stmt = sql::Statement::prepare(
      db, "SELECT stroke_time_s, frame_count, frame_rate FROM examples WHERE cluster_id = ?1 ORDER BY id");
  if (!stmt) return sql_fail("reading the cluster timing", stmt.error().message);
  stmt->bind(1, cluster_id);
  std::vector<double> strokes, durations;
  float frame_rate = 0.0f;
  for (;;) {
    auto row = stmt->step();
    if (!row) return sql_fail("reading the cluster timing", row.error().message);
    if (!*row) break;
    if (strokes.empty()) frame_rate = float(stmt->real(2));
    strokes.push_back(stmt->real(0));
    durations.push_back(double(stmt->integer(1) - 1) / double(float(stmt->real(2))));
  }
  if (strokes.empty()) return {};
  auto timing = common_timing(strokes, durations, frame_rate);
  if (!timing) return fail(timing.error().message);
  auto update = sql::Statement::prepare(
      db, "UPDATE clusters SET frame_rate = ?1, frame_count = ?2, stroke_frame = ?3 WHERE id = ?4");
  if (!update) return sql_fail("storing the cluster timing", update.error().message);
  update->bind(1, double(timing->frame_rate)).bind(2, int64_t(timing->frame_count));
  update->bind(3, int64_t(timing->stroke_frame)).bind(4, cluster_id);
  if (auto s = update->run(); !s) return sql_fail("storing the cluster timing", s.message());
  return {};
}

Status GestureDatabase::Impl::remove_orphan_skeletons() {
  if (auto s = db.exec("DELETE FROM skeletons WHERE id NOT IN (SELECT skeleton_id FROM examples) "
                       "AND id NOT IN (SELECT skeleton_id FROM clusters)");
      !s)
    return sql_fail("removing unused skeletons", s.message());
  return {};
}

GestureDatabase::GestureDatabase(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GestureDatabase::GestureDatabase(GestureDatabase&&) noexcept = default;
GestureDatabase& GestureDatabase::operator=(GestureDatabase&&) noexcept = default;
GestureDatabase::~GestureDatabase() = default;

const std::string& GestureDatabase::path() const { return impl_->path; }

Result<GestureDatabase> GestureDatabase::open(const std::string& path, DbOpenMode mode) {
  namespace fs = std::filesystem;
  std::error_code error;
  const bool exists = fs::exists(path, error);
  if (!exists && mode != DbOpenMode::kCreate) return make_error("{}: no such gesture database", path);
  if (exists && fs::is_directory(path, error)) return make_error("{}: is a directory, not a gesture database", path);
  int flags = mode == DbOpenMode::kReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (mode == DbOpenMode::kCreate) flags |= SQLITE_OPEN_CREATE;
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->db = sql::Connection(raw);
  if (rc != SQLITE_OK) return impl->fail(fmt::format("cannot open ({})", impl->db.last_error()));
  sqlite3_busy_timeout(raw, 5000);
  sqlite3_extended_result_codes(raw, 1);
  if (auto s = impl->db.exec("PRAGMA foreign_keys = ON"); !s)
    return impl->fail(fmt::format("not a gesture database ({})", s.message()));
  if (auto s = impl->check_schema(mode != DbOpenMode::kReadOnly); !s) return s.error();
  return GestureDatabase(std::move(impl));
}

Result<std::vector<ClusterInfo>> GestureDatabase::list_clusters() const {
  auto clusters = sql::Statement::prepare(
      impl_->db,
      "SELECT c.id, c.name, c.gesture, c.arm, s.name, s.joint_count, c.frame_rate, c.frame_count, c.stroke_frame, "
      "c.pointing FROM clusters c JOIN skeletons s ON s.id = c.skeleton_id ORDER BY c.name");
  if (!clusters) return impl_->sql_fail("listing clusters", clusters.error().message);
  auto examples = sql::Statement::prepare(
      impl_->db,
      "SELECT name, stroke_time_s, frame_count, frame_rate, wrist_x, wrist_y, wrist_z, wrist_qx, wrist_qy, wrist_qz, "
      "wrist_qw, tip_x, tip_y, tip_z, dir_x, dir_y, dir_z FROM examples WHERE cluster_id = ?1 ORDER BY id");
  if (!examples) return impl_->sql_fail("listing examples", examples.error().message);
  std::vector<ClusterInfo> result;
  for (;;) {
    auto row = clusters->step();
    if (!row) return impl_->sql_fail("listing clusters", row.error().message);
    if (!*row) break;
    ClusterInfo info;
    info.name = clusters->text(1);
    info.gesture = clusters->text(2);
    auto arm = parse_arm(clusters->text(3));
    if (!arm) return impl_->fail(fmt::format("broken gesture database: cluster '{}': {}", info.name, arm.error().message));
    info.arm = *arm;
    info.skeleton_name = clusters->text(4);
    info.joint_count = size_t(clusters->integer(5));
    info.frame_rate = float(clusters->real(6));
    info.frame_count = size_t(clusters->integer(7));
    const size_t stroke_frame = size_t(clusters->integer(8));
    info.stroke_time_s = info.frame_rate > 0 ? stroke_frame / double(info.frame_rate) : 0.0;
    info.duration_s = info.frame_rate > 0 && info.frame_count > 1 ? (info.frame_count - 1) / double(info.frame_rate) : 0.0;
    auto pointing = pointing_from_json(clusters->text(9));
    if (!pointing) return impl_->fail(fmt::format("broken gesture database: cluster '{}': bad pointing options", info.name));
    info.pointing = *pointing;
    examples->reset();
    examples->bind(1, clusters->integer(0));
    for (;;) {
      auto e = examples->step();
      if (!e) return impl_->sql_fail("listing examples", e.error().message);
      if (!*e) break;
      ExampleInfo example;
      example.name = examples->text(0);
      example.stroke_time_s = examples->real(1);
      example.frame_count = size_t(examples->integer(2));
      example.frame_rate = float(examples->real(3));
      example.duration_s = example.frame_count > 1 ? (example.frame_count - 1) / double(example.frame_rate) : 0.0;
      auto f = [&](int c) { return float(examples->real(c)); };
      example.stroke.wrist_position = {f(4), f(5), f(6)};
      example.stroke.wrist_rotation = glm::quat(f(10), f(7), f(8), f(9));
      example.stroke.fingertip = {f(11), f(12), f(13)};
      example.stroke.direction = {f(14), f(15), f(16)};
      info.examples.push_back(std::move(example));
    }
    result.push_back(std::move(info));
  }
  return result;
}

Result<GestureCluster> GestureDatabase::load_cluster(std::string_view name) const {
  auto clusters = list_clusters();
  if (!clusters) return clusters.error();
  const ClusterInfo* info = nullptr;
  for (const auto& c : *clusters)
    if (c.name == name) info = &c;
  if (!info) return impl_->fail(fmt::format("no cluster '{}'", name));

  GestureCluster cluster;
  cluster.name = info->name;
  cluster.gesture = info->gesture;
  cluster.arm = info->arm;
  cluster.skeleton_name = info->skeleton_name;
  cluster.pointing = info->pointing;

  auto ids = sql::Statement::prepare(impl_->db, "SELECT skeleton_id FROM clusters WHERE name = ?1");
  if (!ids) return impl_->sql_fail("loading a cluster", ids.error().message);
  ids->bind(1, name);
  if (auto r = ids->step(); !r || !*r) return impl_->fail(fmt::format("no cluster '{}'", name));
  auto skeleton = impl_->read_skeleton(ids->integer(0));
  if (!skeleton) return skeleton.error();
  cluster.skeleton = std::move(*skeleton);

  auto rows = sql::Statement::prepare(
      impl_->db,
      "SELECT e.name, e.skeleton_id, e.frame_rate, e.frame_count, e.joint_count, e.root_translations, e.rotations "
      "FROM examples e JOIN clusters c ON c.id = e.cluster_id WHERE c.name = ?1 ORDER BY e.id");
  if (!rows) return impl_->sql_fail("loading examples", rows.error().message);
  rows->bind(1, name);
  std::map<int64_t, Skeleton> skeletons;
  for (size_t index = 0;; ++index) {
    auto row = rows->step();
    if (!row) return impl_->sql_fail("loading examples", row.error().message);
    if (!*row) break;
    GestureExample example;
    example.name = rows->text(0);
    const int64_t skeleton_id = rows->integer(1);
    if (!skeletons.count(skeleton_id)) {
      auto s = impl_->read_skeleton(skeleton_id);
      if (!s) return s.error();
      skeletons.emplace(skeleton_id, std::move(*s));
    }
    example.skeleton = skeletons.at(skeleton_id);
    Motion& motion = example.source;
    motion.name = example.name;
    motion.frame_rate = float(rows->real(2));
    const size_t frames = size_t(rows->integer(3)), joints = size_t(rows->integer(4));
    const auto translations = rows->blob(5);
    const auto rotations = rows->blob(6);
    if (translations.size() != frames * sizeof(glm::vec3) || rotations.size() != frames * joints * sizeof(glm::quat))
      return impl_->fail(fmt::format("broken gesture database: example '{}': motion BLOBs do not match {} frames of {} joints",
                                     example.name, frames, joints));
    motion.joint_count = joints;
    motion.root_translations = from_blob<glm::vec3>(translations);
    motion.rotations = from_blob<glm::quat>(rotations);
    if (auto s = motion.validate(example.skeleton); !s)
      return impl_->fail(fmt::format("broken gesture database: {}", s.message()));
    const ExampleInfo& meta = info->examples.at(index);
    example.source_stroke_time_s = meta.stroke_time_s;
    example.stroke = meta.stroke;
    cluster.examples.push_back(std::move(example));
  }
  if (auto s = align_cluster(cluster); !s) return impl_->fail(s.message());
  return cluster;
}

Result<ExampleInfo> GestureDatabase::add_example(const ExampleInput& input) {
  const std::string label = fmt::format("example '{}'", input.name);
  if (!input.skeleton || !input.motion) return impl_->fail(fmt::format("{}: no skeleton or motion", label));
  if (input.cluster.empty()) return impl_->fail(fmt::format("{}: empty cluster name", label));
  if (input.name.empty()) return impl_->fail("example with an empty name");
  if (auto s = input.skeleton->validate(); !s) return impl_->fail(fmt::format("{}: {}", label, s.message()));
  if (auto s = input.motion->validate(*input.skeleton); !s) return impl_->fail(fmt::format("{}: {}", label, s.message()));

  sql::Transaction transaction(impl_->db);
  if (auto s = transaction.begin(); !s) return impl_->sql_fail("starting a write", s.message());

  // The cluster, when it exists: it fixes gesture, arm, skeleton topology and pointing options.
  auto find = sql::Statement::prepare(impl_->db, "SELECT id, gesture, arm, skeleton_id, pointing FROM clusters WHERE name = ?1");
  if (!find) return impl_->sql_fail("looking up the cluster", find.error().message);
  find->bind(1, input.cluster);
  auto found = find->step();
  if (!found) return impl_->sql_fail("looking up the cluster", found.error().message);
  std::optional<int64_t> cluster_id;
  PointingOptions pointing = input.pointing;
  if (*found) {
    cluster_id = find->integer(0);
    if (find->text(1) != input.gesture)
      return impl_->fail(fmt::format("{}: cluster '{}' holds '{}' gestures, not '{}'", label, input.cluster, find->text(1), input.gesture));
    if (find->text(2) != arm_name(input.arm))
      return impl_->fail(fmt::format("{}: cluster '{}' is for the {} arm, not the {}", label, input.cluster, find->text(2), arm_name(input.arm)));
    auto reference = impl_->read_skeleton(find->integer(3));
    if (!reference) return reference.error();
    if (!same_topology(*reference, *input.skeleton))
      return impl_->fail(fmt::format("{}: its skeleton ({} joints) does not match cluster '{}' ({} joints: names and parents must be equal)",
                                     label, input.skeleton->size(), input.cluster, reference->size()));
    auto stored = pointing_from_json(find->text(4));
    if (!stored) return impl_->fail(fmt::format("broken gesture database: cluster '{}': bad pointing options", input.cluster));
    pointing = *stored;
    auto duplicate = sql::Statement::prepare(impl_->db, "SELECT 1 FROM examples WHERE cluster_id = ?1 AND name = ?2");
    if (!duplicate) return impl_->sql_fail("looking up the example", duplicate.error().message);
    duplicate->bind(1, *cluster_id).bind(2, input.name);
    auto exists = duplicate->step();
    if (!exists) return impl_->sql_fail("looking up the example", exists.error().message);
    if (*exists) return impl_->fail(fmt::format("{}: cluster '{}' already has an example with this name", label, input.cluster));
  }

  // Stroke detection and the metadata at the stroke, before anything is written.
  auto rig = make_pointer_rig(*input.skeleton, input.arm, pointing);
  if (!rig) return impl_->fail(fmt::format("{}: {}", label, rig.error().message));
  auto stroke = detect_stroke(*input.skeleton, *input.motion, *rig, input.stroke);
  if (!stroke) return impl_->fail(fmt::format("{} refused: {}", label, stroke.error().message));
  ExampleInfo info;
  info.name = input.name;
  info.stroke_time_s = stroke->stroke_time_s;
  info.frame_count = input.motion->frame_count();
  info.frame_rate = input.motion->frame_rate;
  info.duration_s = input.motion->duration();
  info.stroke = pointing_at(*input.skeleton, *rig, *input.motion, stroke->stroke_time_s);

  auto skeleton_id = impl_->store_skeleton(*input.skeleton, input.skeleton_name.empty() ? input.name : input.skeleton_name);
  if (!skeleton_id) return skeleton_id.error();
  if (!cluster_id) {
    auto insert = sql::Statement::prepare(
        impl_->db,
        "INSERT INTO clusters (name, gesture, arm, skeleton_id, frame_rate, frame_count, stroke_frame, pointing) "
        "VALUES (?1, ?2, ?3, ?4, ?5, 0, 0, ?6)");
    if (!insert) return impl_->sql_fail("storing the cluster", insert.error().message);
    insert->bind(1, input.cluster).bind(2, input.gesture).bind(3, std::string_view(arm_name(input.arm)));
    insert->bind(4, *skeleton_id).bind(5, double(input.motion->frame_rate)).bind(6, pointing_to_json(pointing));
    if (auto s = insert->run(); !s) return impl_->sql_fail("storing the cluster", s.message());
    cluster_id = sqlite3_last_insert_rowid(impl_->db.get());
  }

  auto insert = sql::Statement::prepare(
      impl_->db,
      "INSERT INTO examples (cluster_id, name, skeleton_id, frame_rate, frame_count, joint_count, root_translations, "
      "rotations, stroke_time_s, wrist_x, wrist_y, wrist_z, wrist_qx, wrist_qy, wrist_qz, wrist_qw, tip_x, tip_y, "
      "tip_z, dir_x, dir_y, dir_z) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, "
      "?17, ?18, ?19, ?20, ?21, ?22)");
  if (!insert) return impl_->sql_fail("storing the example", insert.error().message);
  const Motion& motion = *input.motion;
  insert->bind(1, *cluster_id).bind(2, input.name).bind(3, *skeleton_id).bind(4, double(motion.frame_rate));
  insert->bind(5, int64_t(motion.frame_count())).bind(6, int64_t(motion.joint_count));
  insert->bind_blob(7, motion.root_translations.data(), motion.root_translations.size() * sizeof(glm::vec3));
  insert->bind_blob(8, motion.rotations.data(), motion.rotations.size() * sizeof(glm::quat));
  insert->bind(9, info.stroke_time_s);
  const PointingFrame& p = info.stroke;
  const float meta[13] = {p.wrist_position.x, p.wrist_position.y, p.wrist_position.z, p.wrist_rotation.x,
                          p.wrist_rotation.y, p.wrist_rotation.z, p.wrist_rotation.w, p.fingertip.x,
                          p.fingertip.y,      p.fingertip.z,      p.direction.x,      p.direction.y,
                          p.direction.z};
  for (int i = 0; i < 13; ++i) insert->bind(10 + i, double(meta[i]));
  if (auto s = insert->run(); !s) return impl_->sql_fail("storing the example", s.message());

  if (auto s = impl_->update_timing(*cluster_id); !s) return s.error();
  if (auto s = transaction.commit(); !s) return impl_->sql_fail("committing the example", s.message());
  return info;
}

Status GestureDatabase::remove_example(std::string_view cluster, std::string_view example) {
  sql::Transaction transaction(impl_->db);
  if (auto s = transaction.begin(); !s) return impl_->sql_fail("starting a write", s.message());
  auto find = sql::Statement::prepare(
      impl_->db, "SELECT e.id, c.id FROM examples e JOIN clusters c ON c.id = e.cluster_id WHERE c.name = ?1 AND e.name = ?2");
  if (!find) return impl_->sql_fail("looking up the example", find.error().message);
  find->bind(1, cluster).bind(2, example);
  auto row = find->step();
  if (!row) return impl_->sql_fail("looking up the example", row.error().message);
  if (!*row) return impl_->fail(fmt::format("cluster '{}' has no example '{}'", cluster, example));
  const int64_t example_id = find->integer(0), cluster_id = find->integer(1);
  auto erase = sql::Statement::prepare(impl_->db, "DELETE FROM examples WHERE id = ?1");
  if (!erase) return impl_->sql_fail("removing the example", erase.error().message);
  erase->bind(1, example_id);
  if (auto s = erase->run(); !s) return impl_->sql_fail("removing the example", s.message());
  // A cluster without examples has no timing: it goes with its last example.
  auto drop = sql::Statement::prepare(
      impl_->db, "DELETE FROM clusters WHERE id = ?1 AND NOT EXISTS (SELECT 1 FROM examples WHERE cluster_id = ?1)");
  if (!drop) return impl_->sql_fail("removing the cluster", drop.error().message);
  drop->bind(1, cluster_id);
  if (auto s = drop->run(); !s) return impl_->sql_fail("removing the cluster", s.message());
  if (auto s = impl_->update_timing(cluster_id); !s) return s;
  if (auto s = impl_->remove_orphan_skeletons(); !s) return s;
  if (auto s = transaction.commit(); !s) return impl_->sql_fail("committing the removal", s.message());
  return {};
}

Status GestureDatabase::remove_cluster(std::string_view cluster) {
  sql::Transaction transaction(impl_->db);
  if (auto s = transaction.begin(); !s) return impl_->sql_fail("starting a write", s.message());
  auto find = sql::Statement::prepare(impl_->db, "SELECT id FROM clusters WHERE name = ?1");
  if (!find) return impl_->sql_fail("looking up the cluster", find.error().message);
  find->bind(1, cluster);
  auto row = find->step();
  if (!row) return impl_->sql_fail("looking up the cluster", row.error().message);
  if (!*row) return impl_->fail(fmt::format("no cluster '{}'", cluster));
  const int64_t id = find->integer(0);
  for (const char* sql_text : {"DELETE FROM examples WHERE cluster_id = ?1", "DELETE FROM clusters WHERE id = ?1"}) {
    auto erase = sql::Statement::prepare(impl_->db, sql_text);
    if (!erase) return impl_->sql_fail("removing the cluster", erase.error().message);
    erase->bind(1, id);
    if (auto s = erase->run(); !s) return impl_->sql_fail("removing the cluster", s.message());
  }
  if (auto s = impl_->remove_orphan_skeletons(); !s) return s;
  if (auto s = transaction.commit(); !s) return impl_->sql_fail("committing the removal", s.message());
  return {};
}

Status GestureDatabase::vacuum() {
  if (auto s = impl_->db.exec("VACUUM"); !s) return impl_->sql_fail("VACUUM", s.message());
  return {};
}

}  // namespace dx

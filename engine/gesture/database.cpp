#include "deixis/gesture/database.hpp"

#include <cstring>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "database_impl.hpp"
#include "deixis/gesture/time_warp.hpp"

namespace dx {

namespace {

static_assert(sizeof(glm::vec3) == 12 && sizeof(glm::quat) == 16, "BLOBs are packed float32");

template <class T>
std::vector<T> from_blob(std::span<const uint8_t> blob) {
  std::vector<T> out(blob.size() / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), blob.data(), out.size() * sizeof(T));
  return out;
}

}  // namespace

Error GestureDatabase::Impl::fail(std::string_view what) const { return make_error("{}: {}", path, what); }

Error GestureDatabase::Impl::sql_fail(std::string_view during, const std::string& message) const {
  if (db.busy())
    return make_error("{}: {} failed: the database is locked by another process (waited {:.1f} s); try again when it has finished",
                      path, during, busy_timeout.count() / 1000.0);
  if (db.error_code() == SQLITE_FULL || db.error_code() == SQLITE_IOERR)
    return make_error("{}: {} failed ({}; the disk may be full or the file at its size limit); the file keeps its old content",
                      path, during, message);
  return make_error("{}: {} failed ({})", path, during, message);
}

Status GestureDatabase::Impl::begin_write(sql::Transaction& transaction) const {
  if (auto s = transaction.begin(); !s) return sql_fail("starting a write", s.message());
  return {};
}

Status GestureDatabase::Impl::commit(sql::Transaction& transaction, std::string_view what) const {
  if (auto s = transaction.commit(); !s) return sql_fail(what, s.message());
  return {};
}

Status GestureDatabase::Impl::run(std::string_view during, std::string_view sql, std::initializer_list<int64_t> values) const {
  auto stmt = sql::Statement::prepare(db, sql);
  if (!stmt) return sql_fail(during, stmt.error().message);
  int index = 1;
  for (int64_t value : values) stmt->bind(index++, value);
  if (auto s = stmt->run(); !s) return sql_fail(during, s.message());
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

void GestureDatabase::set_busy_timeout(std::chrono::milliseconds timeout) {
  impl_->busy_timeout = timeout;
  sqlite3_busy_timeout(impl_->db.get(), int(timeout.count()));
}

namespace {

// A writer killed mid-transaction leaves a hot journal (PATH-journal) that the next connection
// rolls back, which a read-only connection may not do: a short read-write connection does it.
Status roll_back_unfinished_write(const std::string& path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE, nullptr);
  sql::Connection db(raw);
  if (rc != SQLITE_OK) return Error{db.last_error()};
  sqlite3_busy_timeout(raw, int(kGestureDbBusyTimeout.count()));
  return db.exec("SELECT count(*) FROM sqlite_master");
}

}  // namespace

Result<GestureDatabase> GestureDatabase::open(const std::string& path, DbOpenMode mode) {
  namespace fs = std::filesystem;
  std::error_code error;
  const bool exists = fs::exists(path, error);
  if (!exists && mode != DbOpenMode::kCreate) return make_error("{}: no such gesture database", path);
  if (exists && fs::is_directory(path, error)) return make_error("{}: is a directory, not a gesture database", path);
  int flags = mode == DbOpenMode::kReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (mode == DbOpenMode::kCreate) flags |= SQLITE_OPEN_CREATE;
  for (int attempt = 0;; ++attempt) {
    sqlite3* raw = nullptr;
    const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->db = sql::Connection(raw);
    if (rc != SQLITE_OK) return impl->fail(fmt::format("cannot open ({})", impl->db.last_error()));
    sqlite3_busy_timeout(raw, int(impl->busy_timeout.count()));
    sqlite3_extended_result_codes(raw, 1);
    Status status = impl->db.exec("PRAGMA foreign_keys = ON");
    if (!status) return impl->fail(fmt::format("not a gesture database ({})", status.message()));
    status = impl->check_schema(mode != DbOpenMode::kReadOnly);
    if (status) return GestureDatabase(std::move(impl));
    const bool unfinished_write = mode == DbOpenMode::kReadOnly && impl->db.error_code() == SQLITE_READONLY &&
                                  fs::exists(path + "-journal", error);
    if (!unfinished_write || attempt > 0) return status.error();
    if (auto s = roll_back_unfinished_write(path); !s)
      return make_error("{}: a process died while writing it and its unfinished change cannot be rolled back ({}); "
                        "open it for writing once",
                        path, s.message());
  }
}

Result<std::vector<ClusterInfo>> GestureDatabase::list_clusters() const {
  auto clusters = sql::Statement::prepare(
      impl_->db,
      "SELECT c.id, c.name, c.gesture, c.arm, s.name, s.joint_count, c.frame_rate, c.frame_count, c.stroke_frame, "
      "c.pointing FROM clusters c JOIN skeletons s ON s.id = c.skeleton_id ORDER BY c.name");
  if (!clusters) return impl_->sql_fail("listing clusters", clusters.error().message);
  auto examples = sql::Statement::prepare(
      impl_->db, fmt::format("SELECT {} FROM examples WHERE cluster_id = ?1 ORDER BY id", example_info_columns(impl_->version)));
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
      ExampleInfo example = read_example_info(*examples, 0);
      info.examples.push_back(std::move(example));
    }
    result.push_back(std::move(info));
  }
  return result;
}

Result<GestureCluster> GestureDatabase::load_cluster(std::string_view name) const {
  // One snapshot: another process's change between the reads below cannot mix two states.
  sql::Transaction snapshot(impl_->db);
  if (auto s = snapshot.begin_read(); !s) return impl_->sql_fail("starting a read", s.message());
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
    auto motion = impl_->decode_motion(example.name, float(rows->real(2)), size_t(rows->integer(3)),
                                       size_t(rows->integer(4)), rows->blob(5), rows->blob(6));
    if (!motion) return motion.error();
    example.source = std::move(*motion);
    if (auto s = example.source.validate(example.skeleton); !s)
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
  if (auto s = validate_input(input, label); !s) return impl_->fail(s.message());
  sql::Transaction transaction(impl_->db);
  if (auto s = impl_->begin_write(transaction); !s) return s.error();

  // The cluster, when it exists: it fixes gesture, arm, skeleton topology and pointing options.
  auto cluster = impl_->find_cluster(input.cluster);
  if (!cluster) return cluster.error();
  PointingOptions pointing = input.pointing;
  if (*cluster) {
    if (auto s = impl_->check_compatible(input, **cluster, label); !s) return s.error();
    pointing = (*cluster)->pointing;
    auto duplicate = impl_->find_example((*cluster)->id, input.name, /*with_motion=*/false);
    if (!duplicate) return duplicate.error();
    if (*duplicate) return impl_->fail(fmt::format("{}: cluster '{}' already has an example with this name", label, input.cluster));
  }
  // The stroke and the metadata at it, before anything is written.
  auto info = impl_->analyse(input, pointing, label);
  if (!info) return info.error();

  auto skeleton_id = impl_->store_skeleton(*input.skeleton, input.skeleton_name.empty() ? input.name : input.skeleton_name);
  if (!skeleton_id) return skeleton_id.error();
  const bool created = !*cluster;
  Result<int64_t> cluster_id = created ? impl_->insert_cluster(input, *skeleton_id, pointing) : (*cluster)->id;
  if (!cluster_id) return cluster_id.error();
  auto journal_id = impl_->journal_record({"add", describe_change("add", input.name, input.cluster), *cluster_id, created, {}});
  if (!journal_id) return journal_id.error();
  auto example_id = impl_->insert_example(*cluster_id, *skeleton_id, *info, *input.motion);
  if (!example_id) return example_id.error();
  if (auto s = impl_->journal_created_example(*journal_id, *example_id); !s) return s.error();
  if (auto s = impl_->update_timing(*cluster_id); !s) return s.error();
  if (auto s = impl_->commit(transaction, "committing the example"); !s) return s.error();
  return info;
}

Status GestureDatabase::remove_example(std::string_view cluster, std::string_view example) {
  sql::Transaction transaction(impl_->db);
  if (auto s = impl_->begin_write(transaction); !s) return s;
  auto row = impl_->require_cluster(cluster);
  if (!row) return row.error();
  auto found = impl_->find_example(row->id, example, /*with_motion=*/false);
  if (!found) return found.error();
  if (!*found) return impl_->fail(fmt::format("cluster '{}' has no example '{}'", cluster, example));
  const int64_t example_id = (*found)->id, cluster_id = row->id;
  auto journal = impl_->journal_record({"remove", describe_change("remove", example, cluster), cluster_id, false, {example_id}});
  if (!journal) return journal.error();
  if (auto s = impl_->run("removing the example", "DELETE FROM examples WHERE id = ?1", {example_id}); !s) return s;
  // A cluster without examples has no timing: it goes with its last example.
  if (auto s = impl_->run("removing the cluster",
                          "DELETE FROM clusters WHERE id = ?1 AND NOT EXISTS (SELECT 1 FROM examples WHERE cluster_id = ?1)",
                          {cluster_id});
      !s)
    return s;
  if (auto s = impl_->update_timing(cluster_id); !s) return s;
  if (auto s = impl_->remove_orphan_skeletons(); !s) return s;
  return impl_->commit(transaction, "committing the removal");
}

Status GestureDatabase::remove_cluster(std::string_view cluster) {
  sql::Transaction transaction(impl_->db);
  if (auto s = impl_->begin_write(transaction); !s) return s;
  auto row = impl_->require_cluster(cluster);
  if (!row) return row.error();
  const int64_t id = row->id;
  auto examples = sql::Statement::prepare(impl_->db, "SELECT id FROM examples WHERE cluster_id = ?1 ORDER BY id");
  if (!examples) return impl_->sql_fail("looking up the examples", examples.error().message);
  examples->bind(1, id);
  JournalChange change{"remove_cluster", fmt::format("remove of cluster '{}'", cluster), id, false, {}};
  for (;;) {
    auto next = examples->step();
    if (!next) return impl_->sql_fail("looking up the examples", next.error().message);
    if (!*next) break;
    change.example_ids.push_back(examples->integer(0));
  }
  if (auto journal = impl_->journal_record(change); !journal) return journal.error();
  for (const char* sql_text : {"DELETE FROM examples WHERE cluster_id = ?1", "DELETE FROM clusters WHERE id = ?1"})
    if (auto s = impl_->run("removing the cluster", sql_text, {id}); !s) return s;
  if (auto s = impl_->remove_orphan_skeletons(); !s) return s;
  return impl_->commit(transaction, "committing the removal");
}

Status GestureDatabase::vacuum() {
  if (auto s = impl_->db.exec("VACUUM"); !s) return impl_->sql_fail("VACUUM", s.message());
  return {};
}

}  // namespace dx

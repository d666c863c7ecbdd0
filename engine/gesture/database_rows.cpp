// Reading and writing cluster and example rows, and checking what goes into them: shared by
// add_example, refine_example and replace_example.
#include <cstring>

#include "database_impl.hpp"

namespace dx {

namespace {

template <class T>
std::vector<T> from_blob(std::span<const uint8_t> blob) {
  std::vector<T> out(blob.size() / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), blob.data(), out.size() * sizeof(T));
  return out;
}

bool same_topology(const Skeleton& a, const Skeleton& b) {
  return a.joint_names == b.joint_names && a.parents == b.parents;
}

// Binds ?2 ... ?23 of the example INSERT and UPDATE below (?1 is the cluster or the row).
void bind_example(sql::Statement& stmt, int64_t skeleton_id, const ExampleInfo& info, const Motion& motion) {
  stmt.bind(2, info.name).bind(3, skeleton_id).bind(4, double(motion.frame_rate));
  stmt.bind(5, int64_t(motion.frame_count())).bind(6, int64_t(motion.joint_count));
  stmt.bind_blob(7, motion.root_translations.data(), motion.root_translations.size() * sizeof(glm::vec3));
  stmt.bind_blob(8, motion.rotations.data(), motion.rotations.size() * sizeof(glm::quat));
  stmt.bind(9, info.stroke_time_s);
  const PointingFrame& p = info.stroke;
  const float meta[13] = {p.wrist_position.x, p.wrist_position.y, p.wrist_position.z, p.wrist_rotation.x,
                          p.wrist_rotation.y, p.wrist_rotation.z, p.wrist_rotation.w, p.fingertip.x,
                          p.fingertip.y,      p.fingertip.z,      p.direction.x,      p.direction.y,
                          p.direction.z};
  for (int i = 0; i < 13; ++i) stmt.bind(10 + i, double(meta[i]));
  stmt.bind(23, int64_t(info.demonstrations));
}

constexpr const char* kInsertExample =
    "INSERT INTO examples (cluster_id, name, skeleton_id, frame_rate, frame_count, joint_count, root_translations, "
    "rotations, stroke_time_s, wrist_x, wrist_y, wrist_z, wrist_qx, wrist_qy, wrist_qz, wrist_qw, tip_x, tip_y, "
    "tip_z, dir_x, dir_y, dir_z, demonstrations) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, "
    "?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23)";
constexpr const char* kUpdateExample =
    "UPDATE examples SET name = ?2, skeleton_id = ?3, frame_rate = ?4, frame_count = ?5, joint_count = ?6, "
    "root_translations = ?7, rotations = ?8, stroke_time_s = ?9, wrist_x = ?10, wrist_y = ?11, wrist_z = ?12, "
    "wrist_qx = ?13, wrist_qy = ?14, wrist_qz = ?15, wrist_qw = ?16, tip_x = ?17, tip_y = ?18, tip_z = ?19, "
    "dir_x = ?20, dir_y = ?21, dir_z = ?22, demonstrations = ?23 WHERE id = ?1";

}  // namespace

std::string example_info_columns(int version) {
  return fmt::format("name, stroke_time_s, frame_count, frame_rate, wrist_x, wrist_y, wrist_z, wrist_qx, wrist_qy, "
                     "wrist_qz, wrist_qw, tip_x, tip_y, tip_z, dir_x, dir_y, dir_z, {}",
                     version >= 2 ? "demonstrations" : "1");
}

ExampleInfo read_example_info(const sql::Statement& stmt, int first) {
  ExampleInfo example;
  example.name = stmt.text(first);
  example.stroke_time_s = stmt.real(first + 1);
  example.frame_count = size_t(stmt.integer(first + 2));
  example.frame_rate = float(stmt.real(first + 3));
  example.duration_s = example.frame_count > 1 ? (example.frame_count - 1) / double(example.frame_rate) : 0.0;
  auto f = [&](int c) { return float(stmt.real(first + c)); };
  example.stroke.wrist_position = {f(4), f(5), f(6)};
  example.stroke.wrist_rotation = glm::quat(f(10), f(7), f(8), f(9));
  example.stroke.fingertip = {f(11), f(12), f(13)};
  example.stroke.direction = {f(14), f(15), f(16)};
  example.demonstrations = int(stmt.integer(first + 17));
  return example;
}

Status validate_input(const ExampleInput& input, const std::string& label, bool need_name) {
  if (!input.skeleton || !input.motion) return make_error("{}: no skeleton or motion", label);
  if (input.cluster.empty()) return make_error("{}: empty cluster name", label);
  if (need_name && input.name.empty()) return Error{"example with an empty name"};
  if (auto s = input.skeleton->validate(); !s) return make_error("{}: {}", label, s.message());
  if (auto s = input.motion->validate(*input.skeleton); !s) return make_error("{}: {}", label, s.message());
  return {};
}

Result<std::optional<ClusterRow>> GestureDatabase::Impl::find_cluster(std::string_view name) const {
  auto find = sql::Statement::prepare(db, "SELECT id, gesture, arm, skeleton_id, pointing FROM clusters WHERE name = ?1");
  if (!find) return sql_fail("looking up the cluster", find.error().message);
  find->bind(1, name);
  auto found = find->step();
  if (!found) return sql_fail("looking up the cluster", found.error().message);
  if (!*found) return std::optional<ClusterRow>();
  ClusterRow row;
  row.id = find->integer(0);
  row.name = std::string(name);
  row.gesture = find->text(1);
  row.arm = find->text(2);
  row.skeleton_id = find->integer(3);
  auto pointing = pointing_from_json(find->text(4));
  if (!pointing) return fail(fmt::format("broken gesture database: cluster '{}': bad pointing options", name));
  row.pointing = *pointing;
  return std::optional<ClusterRow>(std::move(row));
}

Result<ClusterRow> GestureDatabase::Impl::require_cluster(std::string_view name) const {
  auto row = find_cluster(name);
  if (!row) return row.error();
  if (!*row) return fail(fmt::format("no cluster '{}'", name));
  return std::move(**row);
}

Result<std::optional<ExampleRow>> GestureDatabase::Impl::find_example(int64_t cluster_id, std::string_view name,
                                                                      bool with_motion) const {
  auto find = sql::Statement::prepare(
      db, fmt::format("SELECT id, skeleton_id, joint_count, {}, {} FROM examples WHERE cluster_id = ?1 AND name = ?2",
                      with_motion ? "root_translations, rotations" : "NULL, NULL", example_info_columns(version)));
  if (!find) return sql_fail("looking up the example", find.error().message);
  find->bind(1, cluster_id).bind(2, name);
  auto found = find->step();
  if (!found) return sql_fail("looking up the example", found.error().message);
  if (!*found) return std::optional<ExampleRow>();
  ExampleRow row;
  row.id = find->integer(0);
  row.skeleton_id = find->integer(1);
  row.info = read_example_info(*find, 5);
  if (with_motion) {
    auto motion = decode_motion(row.info.name, row.info.frame_rate, row.info.frame_count, size_t(find->integer(2)),
                                find->blob(3), find->blob(4));
    if (!motion) return motion.error();
    row.motion = std::move(*motion);
  }
  return std::optional<ExampleRow>(std::move(row));
}

Result<Motion> GestureDatabase::Impl::decode_motion(const std::string& name, float frame_rate, size_t frames,
                                                    size_t joints, std::span<const uint8_t> translations,
                                                    std::span<const uint8_t> rotations) const {
  if (translations.size() != frames * sizeof(glm::vec3) || rotations.size() != frames * joints * sizeof(glm::quat))
    return fail(fmt::format("broken gesture database: example '{}': motion BLOBs do not match {} frames of {} joints",
                            name, frames, joints));
  Motion motion;
  motion.name = name;
  motion.frame_rate = frame_rate;
  motion.joint_count = joints;
  motion.root_translations = from_blob<glm::vec3>(translations);
  motion.rotations = from_blob<glm::quat>(rotations);
  return motion;
}

Status GestureDatabase::Impl::check_topology(const Skeleton& skeleton, const ClusterRow& cluster,
                                             const std::string& label) const {
  auto reference = read_skeleton(cluster.skeleton_id);
  if (!reference) return reference.error();
  if (!same_topology(*reference, skeleton))
    return fail(fmt::format("{}: its skeleton ({} joints) does not match cluster '{}' ({} joints: names and parents must be equal)",
                            label, skeleton.size(), cluster.name, reference->size()));
  return {};
}

Status GestureDatabase::Impl::check_compatible(const ExampleInput& input, const ClusterRow& cluster,
                                               const std::string& label) const {
  if (cluster.gesture != input.gesture)
    return fail(fmt::format("{}: cluster '{}' holds '{}' gestures, not '{}'", label, cluster.name, cluster.gesture, input.gesture));
  if (cluster.arm != arm_name(input.arm))
    return fail(fmt::format("{}: cluster '{}' is for the {} arm, not the {}", label, cluster.name, cluster.arm, arm_name(input.arm)));
  return check_topology(*input.skeleton, cluster, label);
}

Result<ExampleInfo> GestureDatabase::Impl::analyse(const ExampleInput& input, const PointingOptions& pointing,
                                                   const std::string& label) const {
  auto rig = make_pointer_rig(*input.skeleton, input.arm, pointing);
  if (!rig) return fail(fmt::format("{}: {}", label, rig.error().message));
  const Motion& motion = *input.motion;
  ExampleInfo info;
  if (input.stroke_time_s) {
    info.stroke_time_s = *input.stroke_time_s;
    if (!(info.stroke_time_s > 0.0 && info.stroke_time_s < motion.duration()))
      return fail(fmt::format("{} refused: its stroke at {:.3f} s is not strictly inside the motion (0 to {:.3f} s)",
                              label, info.stroke_time_s, motion.duration()));
  } else {
    auto stroke = detect_stroke(*input.skeleton, motion, *rig, input.stroke);
    if (!stroke) return fail(fmt::format("{} refused: {}", label, stroke.error().message));
    info.stroke_time_s = stroke->stroke_time_s;
  }
  info.name = input.name;
  info.frame_count = motion.frame_count();
  info.frame_rate = motion.frame_rate;
  info.duration_s = motion.duration();
  info.stroke = pointing_at(*input.skeleton, *rig, motion, info.stroke_time_s);
  info.demonstrations = 1;
  return info;
}

Result<int64_t> GestureDatabase::Impl::insert_cluster(const ExampleInput& input, int64_t skeleton_id,
                                                      const PointingOptions& pointing) {
  auto insert = sql::Statement::prepare(
      db,
      "INSERT INTO clusters (name, gesture, arm, skeleton_id, frame_rate, frame_count, stroke_frame, pointing) "
      "VALUES (?1, ?2, ?3, ?4, ?5, 0, 0, ?6)");
  if (!insert) return sql_fail("storing the cluster", insert.error().message);
  insert->bind(1, input.cluster).bind(2, input.gesture).bind(3, std::string_view(arm_name(input.arm)));
  insert->bind(4, skeleton_id).bind(5, double(input.motion->frame_rate)).bind(6, pointing_to_json(pointing));
  if (auto s = insert->run(); !s) return sql_fail("storing the cluster", s.message());
  return sqlite3_last_insert_rowid(db.get());
}

Result<int64_t> GestureDatabase::Impl::insert_example(int64_t cluster_id, int64_t skeleton_id, const ExampleInfo& info,
                                                      const Motion& motion) {
  auto insert = sql::Statement::prepare(db, kInsertExample);
  if (!insert) return sql_fail("storing the example", insert.error().message);
  insert->bind(1, cluster_id);
  bind_example(*insert, skeleton_id, info, motion);
  if (auto s = insert->run(); !s) return sql_fail("storing the example", s.message());
  return sqlite3_last_insert_rowid(db.get());
}

Status GestureDatabase::Impl::update_example(int64_t example_id, int64_t skeleton_id, const ExampleInfo& info,
                                             const Motion& motion) {
  auto update = sql::Statement::prepare(db, kUpdateExample);
  if (!update) return sql_fail("storing the example", update.error().message);
  update->bind(1, example_id);
  bind_example(*update, skeleton_id, info, motion);
  if (auto s = update->run(); !s) return sql_fail("storing the example", s.message());
  return {};
}

}  // namespace dx

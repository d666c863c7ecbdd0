// Gesture database schema 2: migration of version 1 files, known strokes, refine (weights,
// time alignment, convergence), replace, per-cluster settings, and two writers (busy timeout).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <random>

#include <nlohmann/json.hpp>

#include "deixis/anim/fk.hpp"
#include "gesture/database_test_util.hpp"

namespace dx {
namespace {

using test::Demonstrations;
using test::RawSql;

// Schema version 1 as it shipped (before demonstrations, settings and the journal).
constexpr const char* kVersion1Schema = R"sql(
CREATE TABLE skeletons (id INTEGER PRIMARY KEY, name TEXT NOT NULL, joint_count INTEGER NOT NULL,
  joint_names TEXT NOT NULL, parents BLOB NOT NULL, rest BLOB NOT NULL);
CREATE TABLE clusters (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, gesture TEXT NOT NULL,
  arm TEXT NOT NULL CHECK (arm IN ('right', 'left')), skeleton_id INTEGER NOT NULL REFERENCES skeletons(id),
  frame_rate REAL NOT NULL, frame_count INTEGER NOT NULL, stroke_frame INTEGER NOT NULL, pointing TEXT NOT NULL);
CREATE TABLE examples (id INTEGER PRIMARY KEY, cluster_id INTEGER NOT NULL REFERENCES clusters(id),
  name TEXT NOT NULL, skeleton_id INTEGER NOT NULL REFERENCES skeletons(id), frame_rate REAL NOT NULL,
  frame_count INTEGER NOT NULL, joint_count INTEGER NOT NULL, root_translations BLOB NOT NULL,
  rotations BLOB NOT NULL, stroke_time_s REAL NOT NULL,
  wrist_x REAL NOT NULL, wrist_y REAL NOT NULL, wrist_z REAL NOT NULL,
  wrist_qx REAL NOT NULL, wrist_qy REAL NOT NULL, wrist_qz REAL NOT NULL, wrist_qw REAL NOT NULL,
  tip_x REAL NOT NULL, tip_y REAL NOT NULL, tip_z REAL NOT NULL,
  dir_x REAL NOT NULL, dir_y REAL NOT NULL, dir_z REAL NOT NULL, UNIQUE (cluster_id, name));
PRAGMA user_version = 1;
)sql";

constexpr const char* kVersion1Columns[] = {
    "skeletons", "id, name, joint_count, joint_names, parents, rest",
    "clusters", "id, name, gesture, arm, skeleton_id, frame_rate, frame_count, stroke_frame, pointing",
    "examples", "id, cluster_id, name, skeleton_id, frame_rate, frame_count, joint_count, root_translations, rotations, "
                "stroke_time_s, wrist_x, wrist_y, wrist_z, wrist_qx, wrist_qy, wrist_qz, wrist_qw, tip_x, tip_y, tip_z, "
                "dir_x, dir_y, dir_z"};

// A version 1 file with the content of `source` (a current database), made with the version
// 1 schema SQL.
void write_version1_copy(const std::string& source, const std::string& path) {
  RawSql raw(path);
  ASSERT_EQ(raw.exec(kVersion1Schema), "");
  ASSERT_EQ(raw.exec("ATTACH DATABASE '" + source + "' AS src"), "");
  for (int i = 0; i < 6; i += 2)
    ASSERT_EQ(raw.exec(fmt::format("INSERT INTO {0} ({1}) SELECT {1} FROM src.{0}", kVersion1Columns[i], kVersion1Columns[i + 1])), "");
  ASSERT_EQ(raw.exec("DETACH DATABASE src"), "");
}

std::string fresh_db(const std::string& test) { return (test::temp_dir(test) / "g.db").string(); }

TEST(GestureDatabaseV2, Version1FilesAreReadAndMigrated) {
  Demonstrations demos;
  const std::string current = fresh_db("v2_migrate");
  const std::string old = (test::temp_dir("v2_migrate_v1") / "v1.db").string();
  std::string expected;
  {
    auto db = GestureDatabase::open(current, DbOpenMode::kCreate);
    ASSERT_TRUE(db) << db.error().message;
    for (size_t i = 0; i < 3; ++i) ASSERT_TRUE(db->add_example(demos.input(i)));
    expected = test::loaded_state(*db);
  }
  write_version1_copy(current, old);
  ASSERT_EQ(RawSql(old).integer("PRAGMA user_version"), 1);

  {  // Read-only: read as it is, left at version 1.
    auto db = GestureDatabase::open(old, DbOpenMode::kReadOnly);
    ASSERT_TRUE(db) << db.error().message;
    EXPECT_EQ(test::loaded_state(*db), expected);
    auto history = db->recent_changes();
    ASSERT_TRUE(history);
    EXPECT_TRUE(history->empty());
  }
  EXPECT_EQ(RawSql(old).integer("PRAGMA user_version"), 1) << "a read-only open must not migrate";

  {  // Read-write: migrated in place, same content, and writable with the new features.
    auto db = GestureDatabase::open(old, DbOpenMode::kReadWrite);
    ASSERT_TRUE(db) << db.error().message;
    EXPECT_EQ(test::loaded_state(*db), expected);
    ASSERT_TRUE(db->set_cluster_settings("point", R"({"window": 7})"));
    auto refined = db->refine_example("point", "ex0", demos.skeleton, demos.motions[1], demos.strokes[1]);
    ASSERT_TRUE(refined) << refined.error().message;
    EXPECT_EQ(refined->demonstrations, 2);
  }
  RawSql raw(old);
  EXPECT_EQ(raw.integer("PRAGMA user_version"), 2);
  EXPECT_EQ(raw.text("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(raw.integer("SELECT count(*) FROM examples WHERE demonstrations = 1"), 2);
  EXPECT_EQ(raw.integer("SELECT count(*) FROM journal"), 2);
  // The migrated tables have the same columns, in the same order, as freshly created ones.
  RawSql fresh(current);
  for (const char* table : {"skeletons", "clusters", "examples", "journal", "journal_examples"})
    EXPECT_EQ(raw.column(fmt::format("SELECT name FROM pragma_table_info('{}')", table)),
              fresh.column(fmt::format("SELECT name FROM pragma_table_info('{}')", table)))
        << table;
}

TEST(GestureDatabaseV2, BrokenVersion1IsStillRefused) {
  const std::string path = fresh_db("v2_broken_v1");
  {
    RawSql raw(path);
    ASSERT_EQ(raw.exec(kVersion1Schema), "");
    ASSERT_EQ(raw.exec("ALTER TABLE examples DROP COLUMN dir_z"), "");
  }
  for (auto mode : {DbOpenMode::kReadOnly, DbOpenMode::kReadWrite}) {
    auto db = GestureDatabase::open(path, mode);
    ASSERT_FALSE(db);
    EXPECT_NE(db.error().message.find("'dir_z'"), std::string::npos) << db.error().message;
  }
  EXPECT_EQ(RawSql(path).integer("PRAGMA user_version"), 1) << "a broken file is not migrated";
}

TEST(GestureDatabaseV2, KnownStrokeSkipsDetection) {
  Demonstrations demos;
  auto db = GestureDatabase::open(fresh_db("v2_known_stroke"), DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  // A motion that never moves has no stroke to detect; a given stroke is taken as it is.
  Motion still = demos.motions[0];
  for (size_t f = 1; f < still.frame_count(); ++f)
    std::copy(still.frame_rotations(0).begin(), still.frame_rotations(0).end(), still.frame_rotations(f).begin());
  ExampleInput in = demos.input(0, "still");
  in.motion = &still;
  auto detected = db->add_example(in);
  ASSERT_FALSE(detected);
  EXPECT_NE(detected.error().message.find("no movement"), std::string::npos) << detected.error().message;

  in.stroke_time_s = 1.0;
  auto given = db->add_example(in);
  ASSERT_TRUE(given) << given.error().message;
  EXPECT_EQ(given->stroke_time_s, 1.0);

  // A moving one: the given stroke wins over the detected one (0.9 s), metadata at it.
  ExampleInput moving = demos.input(0);
  moving.stroke_time_s = 1.1;
  auto info = db->add_example(moving);
  ASSERT_TRUE(info) << info.error().message;
  EXPECT_EQ(info->stroke_time_s, 1.1);
  auto rig = make_pointer_rig(demos.skeleton, Arm::kRight);
  ASSERT_TRUE(rig);
  const PointingFrame at = pointing_at(demos.skeleton, *rig, demos.motions[0], 1.1);
  EXPECT_LT(glm::length(at.wrist_position - info->stroke.wrist_position), 1e-6f);

  for (double bad : {0.0, -0.5, demos.motions[1].duration(), 10.0, std::nan("")}) {
    ExampleInput wrong = demos.input(1);
    wrong.stroke_time_s = bad;
    auto refused = db->add_example(wrong);
    ASSERT_FALSE(refused) << bad;
    EXPECT_NE(refused.error().message.find("not strictly inside"), std::string::npos) << refused.error().message;
  }
  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters);
  EXPECT_EQ(clusters->front().examples.size(), 2u);
}

// Geodesic angle between two rotations, degrees: 4 asin(|a -+ b| / 2) in double, exact for
// small angles too (acos of a float dot near 1 is not).
double angle_deg(const glm::quat& a, const glm::quat& b) {
  const glm::dquat x = glm::normalize(glm::dquat(a)), y = glm::normalize(glm::dquat(b));
  const glm::dquat d = glm::dot(x, y) < 0.0 ? x + y : x - y;
  const double chord = std::sqrt(glm::dot(d, d));
  return glm::degrees(4.0 * std::asin(std::min(1.0, chord / 2.0)));
}

TEST(GestureDatabaseV2, RefineWeightsByDemonstrations) {
  Demonstrations demos;
  auto db = GestureDatabase::open(fresh_db("v2_refine_weights"), DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  // Candidates with the example's exact timing, so alignment is the identity and each frame
  // is a plain weighted average: A, then B at 1/2, then C at 1/3.
  test::GestureSpec spec;
  std::vector<Motion> motions;
  for (float forward : {10.0f, 50.0f, 80.0f}) {
    spec.forward_deg = forward;
    motions.push_back(test::make_gesture_motion(demos.skeleton, spec));
  }
  for (auto& t : motions[1].root_translations) t.x += 0.2f;
  for (auto& q : motions[2].rotations) q = -q;  // the same rotations on the other hemisphere
  ExampleInput in = demos.input(0, "ex");
  in.motion = &motions[0];
  in.stroke_time_s = spec.stroke;
  ASSERT_TRUE(db->add_example(in));

  Motion previous = motions[0];
  for (int step = 1; step <= 2; ++step) {
    auto info = db->refine_example("point", "ex", demos.skeleton, motions[step], spec.stroke);
    ASSERT_TRUE(info) << info.error().message;
    EXPECT_EQ(info->demonstrations, step + 1);
    EXPECT_EQ(info->stroke_time_s, spec.stroke) << "the example keeps its timing";
    auto cluster = db->load_cluster("point");
    ASSERT_TRUE(cluster);
    const Motion& merged = cluster->examples.front().source;
    ASSERT_EQ(merged.frame_count(), previous.frame_count());
    const float w = 1.0f / float(step + 1);
    // On the geodesic from the previous state to the candidate, at fraction w.
    for (size_t i = 0; i < merged.rotations.size(); ++i) {
      const double whole = angle_deg(previous.rotations[i], motions[step].rotations[i]);
      EXPECT_NEAR(angle_deg(previous.rotations[i], merged.rotations[i]), w * whole, 0.01) << i;
      EXPECT_NEAR(angle_deg(merged.rotations[i], motions[step].rotations[i]), (1.0 - w) * whole, 0.01) << i;
    }
    for (size_t f = 0; f < merged.frame_count(); ++f) {
      const glm::vec3 expected = previous.root_translations[f] + w * (motions[step].root_translations[f] - previous.root_translations[f]);
      EXPECT_LT(glm::length(merged.root_translations[f] - expected), 1e-5f);
    }
    // The stored stroke metadata is the FK of the merged motion at the stroke.
    auto rig = make_pointer_rig(cluster->examples.front().skeleton, Arm::kRight);
    ASSERT_TRUE(rig);
    const PointingFrame at = pointing_at(cluster->examples.front().skeleton, *rig, merged, spec.stroke);
    EXPECT_LT(glm::length(at.direction - cluster->examples.front().stroke.direction), 1e-5f);
    previous = merged;
  }
}

TEST(GestureDatabaseV2, RefineTimeAlignsTheCandidate) {
  Demonstrations demos;
  auto db = GestureDatabase::open(fresh_db("v2_refine_align"), DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  // B is A played slower: 4/3 before the stroke, 5/4 after it. Aligned to A's timing it is A,
  // so the merge must give A back; a frame-by-frame average without alignment would not.
  test::GestureSpec a;
  a.rise_start = 0.4;
  a.stroke = 0.9;
  a.return_end = 2.5;
  a.frames = 80;
  test::GestureSpec b = a;
  b.rise_start = a.rise_start * 4.0 / 3.0;
  b.stroke = a.stroke * 4.0 / 3.0;
  b.return_end = b.stroke + (a.return_end - a.stroke) * 1.25;
  b.frames = 1 + int(std::lround((b.stroke + (79.0 / 30.0 - a.stroke) * 1.25) * 30.0));
  const Motion ma = test::make_gesture_motion(demos.skeleton, a);
  const Motion mb = test::make_gesture_motion(demos.skeleton, b);
  ExampleInput in = demos.input(0, "ex");
  in.motion = &ma;
  in.stroke_time_s = a.stroke;
  ASSERT_TRUE(db->add_example(in));
  auto before = db->list_clusters();
  ASSERT_TRUE(before);

  EXPECT_GT(test::max_rotation_difference_deg(mb, ma), 5.0f) << "B really differs from A frame by frame";

  auto info = db->refine_example("point", "ex", demos.skeleton, mb, b.stroke);
  ASSERT_TRUE(info) << info.error().message;
  auto cluster = db->load_cluster("point");
  ASSERT_TRUE(cluster);
  const Motion& merged = cluster->examples.front().source;
  EXPECT_EQ(merged.frame_count(), ma.frame_count());
  EXPECT_EQ(merged.frame_rate, ma.frame_rate);
  EXPECT_LT(test::max_rotation_difference_deg(merged, ma), 0.5f);
  // The cluster's timing follows its examples (unchanged here: the example keeps its timing).
  auto after = db->list_clusters();
  ASSERT_TRUE(after);
  EXPECT_EQ(after->front().frame_count, before->front().frame_count);
  EXPECT_EQ(after->front().stroke_time_s, before->front().stroke_time_s);
}

TEST(GestureDatabaseV2, RepeatedRefinementsConverge) {
  Demonstrations demos;
  auto db = GestureDatabase::open(fresh_db("v2_converge"), DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db->add_example(demos.input(0, "ex")));  // swings forward 20 degrees
  // Demonstrations towards one place (60 degrees), each with its own timing and a little
  // scatter in direction.
  test::GestureSpec target;
  target.forward_deg = 60.0f;
  const Motion ideal = test::make_gesture_motion(demos.skeleton, target);
  auto rig = make_pointer_rig(demos.skeleton, Arm::kRight);
  ASSERT_TRUE(rig);
  const glm::vec3 goal = pointing_at(demos.skeleton, *rig, ideal, target.stroke).direction;
  auto error_deg = [&] {
    auto clusters = db->list_clusters();
    const glm::vec3 d = clusters->front().examples.front().stroke.direction;
    return glm::degrees(std::acos(std::clamp(glm::dot(d, goal), -1.0f, 1.0f)));
  };
  const float initial = error_deg();
  EXPECT_GT(initial, 15.0f);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> scatter(-2.0f, 2.0f);
  std::uniform_real_distribution<double> timing(-0.15, 0.15);
  std::vector<float> errors;
  for (int k = 1; k <= 15; ++k) {
    test::GestureSpec spec = target;
    spec.forward_deg += scatter(rng);
    spec.stroke += timing(rng);
    spec.frames = 85 + k % 4;
    spec.return_end = (spec.frames - 6) / 30.0;
    const Motion m = test::make_gesture_motion(demos.skeleton, spec);
    auto info = db->refine_example("point", "ex", demos.skeleton, m, spec.stroke);
    ASSERT_TRUE(info) << info.error().message;
    EXPECT_EQ(info->demonstrations, k + 1);
    errors.push_back(error_deg());
  }
  // The running mean of 1 + k demonstrations: the first one's share falls as 1 / (k + 1).
  EXPECT_LT(errors[3], initial * 0.35f);
  EXPECT_LT(errors.back(), initial * 0.12f);
  EXPECT_LT(errors.back(), errors[3]);
}

TEST(GestureDatabaseV2, RefineErrorsChangeNothing) {
  Demonstrations demos;
  const std::string path = fresh_db("v2_refine_errors");
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db->add_example(demos.input(0)));
  const std::string before = test::content_fingerprint(path);
  const Motion& m = demos.motions[1];
  auto no_cluster = db->refine_example("nope", "ex0", demos.skeleton, m, 1.2);
  ASSERT_FALSE(no_cluster);
  EXPECT_NE(no_cluster.error().message.find("no cluster 'nope'"), std::string::npos) << no_cluster.error().message;
  auto no_example = db->refine_example("point", "ex9", demos.skeleton, m, 1.2);
  ASSERT_FALSE(no_example);
  EXPECT_NE(no_example.error().message.find("no example 'ex9'"), std::string::npos) << no_example.error().message;
  auto bad_stroke = db->refine_example("point", "ex0", demos.skeleton, m, m.duration());
  ASSERT_FALSE(bad_stroke);
  EXPECT_NE(bad_stroke.error().message.find("candidate's stroke"), std::string::npos) << bad_stroke.error().message;
  const Skeleton other = test::make_arm_skeleton(/*fingers=*/false);
  const Motion other_motion = test::make_gesture_motion(other, test::GestureSpec{});
  auto mismatch = db->refine_example("point", "ex0", other, other_motion, 1.3);
  ASSERT_FALSE(mismatch);
  EXPECT_NE(mismatch.error().message.find("does not match"), std::string::npos) << mismatch.error().message;
  EXPECT_EQ(test::content_fingerprint(path), before);
}

TEST(GestureDatabaseV2, ReplaceKeepsPlaceAndName) {
  Demonstrations demos;
  const std::string path = fresh_db("v2_replace");
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  for (size_t i = 0; i < 3; ++i) ASSERT_TRUE(db->add_example(demos.input(i)));
  ASSERT_TRUE(db->refine_example("point", "ex1", demos.skeleton, demos.motions[1], demos.strokes[1]));

  // ex1 becomes the third motion on a skeleton with other rest offsets (same joints).
  Skeleton longer = demos.skeleton;
  for (auto& t : longer.rest_local) t.translation *= 1.1f;
  ExampleInput in = demos.input(2);
  in.name.clear();  // keep the name
  in.skeleton = &longer;
  in.skeleton_name = "longer";
  auto info = db->replace_example("ex1", in);
  ASSERT_TRUE(info) << info.error().message;
  EXPECT_EQ(info->name, "ex1");
  EXPECT_EQ(info->demonstrations, 1);
  EXPECT_NEAR(info->stroke_time_s, demos.strokes[2], 1.0 / 30.0);
  auto cluster = db->load_cluster("point");
  ASSERT_TRUE(cluster);
  ASSERT_EQ(cluster->examples.size(), 3u);
  const GestureExample& replaced = cluster->examples[1];
  EXPECT_EQ(replaced.name, "ex1");
  EXPECT_EQ(replaced.source.rotations, demos.motions[2].rotations);
  EXPECT_EQ(replaced.skeleton.rest_local[5].translation, longer.rest_local[5].translation);
  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters);
  const auto& examples = clusters->front().examples;
  const double mean = (examples[0].stroke_time_s + examples[1].stroke_time_s + examples[2].stroke_time_s) / 3.0;
  EXPECT_NEAR(clusters->front().stroke_time_s, std::lround(mean * 30.0) / 30.0, 1e-9) << "timing updated";
  EXPECT_EQ(RawSql(path).integer("SELECT count(*) FROM skeletons"), 2);

  // Renamed when the new name is free; refused when it is taken; unknown examples named.
  ExampleInput renamed = demos.input(0, "fresh");
  auto r = db->replace_example("ex1", renamed);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->name, "fresh");
  EXPECT_EQ(RawSql(path).integer("SELECT count(*) FROM skeletons"), 1) << "the unused skeleton goes";
  auto taken = db->replace_example("fresh", demos.input(0, "ex0"));
  ASSERT_FALSE(taken);
  EXPECT_NE(taken.error().message.find("already has an example 'ex0'"), std::string::npos) << taken.error().message;
  auto unknown = db->replace_example("ex7", demos.input(0));
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("no example 'ex7'"), std::string::npos) << unknown.error().message;
  auto names = db->list_clusters();
  ASSERT_TRUE(names);
  EXPECT_EQ(names->front().examples[1].name, "fresh");
}

TEST(GestureDatabaseV2, ClusterSettingsRoundTrip) {
  Demonstrations demos;
  const std::string path = fresh_db("v2_settings");
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db->add_example(demos.input(0)));
  auto initial = db->cluster_settings("point");
  ASSERT_TRUE(initial) << initial.error().message;
  EXPECT_EQ(*initial, "{}");
  const std::string settings = R"({"segmentation": {"window": 7, "min_rest_s": 0.25}, "auto": "refine"})";
  ASSERT_TRUE(db->set_cluster_settings("point", settings));
  ASSERT_TRUE(db->add_example(demos.input(1)));  // other changes keep them
  ASSERT_TRUE(db->refine_example("point", "ex0", demos.skeleton, demos.motions[0], demos.strokes[0]));
  auto reopened = GestureDatabase::open(path, DbOpenMode::kReadOnly);
  ASSERT_TRUE(reopened);
  auto stored = reopened->cluster_settings("point");
  ASSERT_TRUE(stored);
  EXPECT_EQ(nlohmann::ordered_json::parse(*stored), nlohmann::ordered_json::parse(settings));
  EXPECT_EQ(stored->find("segmentation"), 2u) << "key order kept: " << *stored;

  auto missing = db->cluster_settings("nope");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no cluster 'nope'"), std::string::npos) << missing.error().message;
  auto set_missing = db->set_cluster_settings("nope", "{}");
  ASSERT_FALSE(set_missing);
  EXPECT_NE(set_missing.message().find("'nope'"), std::string::npos) << set_missing.message();
  for (const char* bad : {"{\"window\": ", "[1, 2]", "7", ""}) {
    auto refused = db->set_cluster_settings("point", bad);
    ASSERT_FALSE(refused) << bad;
    EXPECT_NE(refused.message().find("settings of cluster 'point'"), std::string::npos) << refused.message();
    EXPECT_EQ(refused.message().find('\n'), std::string::npos) << refused.message();
  }
  EXPECT_EQ(nlohmann::ordered_json::parse(*db->cluster_settings("point")), nlohmann::ordered_json::parse(settings));
}

// A second process that takes the write lock and holds it until told to let go.
struct LockHolder {
  pid_t pid = -1;
  int release_fd = -1;
  bool start(const std::string& path) {
    int locked[2], release[2];
    if (pipe(locked) != 0 || pipe(release) != 0) return false;
    pid = fork();
    if (pid == 0) {
      close(locked[0]);
      close(release[1]);
      sqlite3* db = nullptr;
      sqlite3_open(path.c_str(), &db);
      const bool ok = sqlite3_exec(db, "BEGIN IMMEDIATE; UPDATE clusters SET frame_rate = frame_rate", nullptr, nullptr, nullptr) == SQLITE_OK;
      char byte = ok ? 'L' : 'E';
      if (write(locked[1], &byte, 1) != 1) _exit(2);
      if (read(release[0], &byte, 1) != 1) _exit(2);
      usleep(300 * 1000);  // the parent is waiting on the lock by now
      sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
      sqlite3_close(db);
      _exit(0);
    }
    close(locked[1]);
    close(release[0]);
    release_fd = release[1];
    char byte = 0;
    const bool ok = read(locked[0], &byte, 1) == 1 && byte == 'L';
    close(locked[0]);
    return ok;
  }
  void release() {
    if (release_fd >= 0 && write(release_fd, "x", 1) == 1) close(release_fd);
    release_fd = -1;
  }
  int wait() {
    int status = 0;
    if (pid > 0) waitpid(pid, &status, 0);
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  ~LockHolder() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      wait();
    }
  }
};

TEST(GestureDatabaseV2, SecondWriterWaitsThenFailsClearly) {
  Demonstrations demos;
  const std::string path = fresh_db("v2_busy");
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db->add_example(demos.input(0)));
  LockHolder holder;
  ASSERT_TRUE(holder.start(path)) << "the second process could not take the write lock";

  db->set_busy_timeout(std::chrono::milliseconds(200));
  auto refused = db->add_example(demos.input(1));
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("locked by another process"), std::string::npos) << refused.error().message;
  EXPECT_NE(refused.error().message.find(path), std::string::npos) << refused.error().message;
  EXPECT_FALSE(db->set_cluster_settings("point", "{}"));
  EXPECT_FALSE(db->undo_last_change());

  // With the default timeout the write waits for the other process and then goes through.
  db->set_busy_timeout(kGestureDbBusyTimeout);
  holder.release();
  auto waited = db->add_example(demos.input(1));
  ASSERT_TRUE(waited) << waited.error().message;
  EXPECT_EQ(holder.wait(), 0);
  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters);
  EXPECT_EQ(clusters->front().examples.size(), 2u) << "nothing lost";
  EXPECT_EQ(RawSql(path).text("PRAGMA integrity_check"), "ok");
}

}  // namespace
}  // namespace dx

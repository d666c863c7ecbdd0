// The gesture database: round trip, refusals, transactional writes (a forced failure between
// statements leaves nothing behind), schema version check, broken files.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>

#include "deixis/anim/fk.hpp"
#include "deixis/gesture/database.hpp"
#include "gesture/gesture_test_util.hpp"

namespace dx {
namespace {

using test::GestureSpec;

// Direct SQL on a file, bypassing GestureDatabase: to tamper with it and to count rows.
struct RawDb {
  sqlite3* db = nullptr;
  explicit RawDb(const std::string& path) { sqlite3_open(path.c_str(), &db); }
  ~RawDb() { sqlite3_close(db); }
  void exec(const std::string& sql) {
    char* message = nullptr;
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK) << (message ? message : "");
  }
  int64_t count(const std::string& table) {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db, ("SELECT count(*) FROM " + table).c_str(), -1, &stmt, nullptr);
    sqlite3_step(stmt);
    const int64_t n = sqlite3_column_int64(stmt, 0);
    sqlite3_finalize(stmt);
    return n;
  }
};

struct Fixture {
  Skeleton skeleton = test::make_arm_skeleton();
  std::vector<Motion> motions;
  std::vector<double> strokes = {0.9, 1.2, 1.5};
  Fixture() {
    for (size_t i = 0; i < strokes.size(); ++i) {
      GestureSpec spec;
      spec.name = "ex" + std::to_string(i);
      spec.stroke = strokes[i];
      spec.frames = 80 + 10 * int(i);
      spec.return_end = (spec.frames - 6) / 30.0;
      spec.forward_deg = 20.0f + 20.0f * float(i);
      motions.push_back(test::make_gesture_motion(skeleton, spec));
    }
  }
  ExampleInput input(size_t i, const std::string& cluster = "point") const {
    ExampleInput in;
    in.cluster = cluster;
    in.name = motions[i].name;
    in.skeleton_name = "test_arm";
    in.skeleton = &skeleton;
    in.motion = &motions[i];
    return in;
  }
};

TEST(GestureDatabase, RoundTrip) {
  const auto path = (test::temp_dir("db_round_trip") / "g.db").string();
  Fixture fx;
  std::vector<ExampleInfo> added;
  {
    auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
    ASSERT_TRUE(db) << db.error().message;
    for (size_t i = 0; i < fx.motions.size(); ++i) {
      auto info = db->add_example(fx.input(i));
      ASSERT_TRUE(info) << info.error().message;
      EXPECT_NEAR(info->stroke_time_s, fx.strokes[i], 1.0 / 30.0);
      added.push_back(*info);
    }
  }
  auto db = GestureDatabase::open(path, DbOpenMode::kReadOnly);
  ASSERT_TRUE(db) << db.error().message;
  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters) << clusters.error().message;
  ASSERT_EQ(clusters->size(), 1u);
  const ClusterInfo& info = clusters->front();
  EXPECT_EQ(info.name, "point");
  EXPECT_EQ(info.gesture, "point");
  EXPECT_EQ(info.arm, Arm::kRight);
  EXPECT_EQ(info.skeleton_name, "test_arm");
  EXPECT_EQ(info.joint_count, fx.skeleton.size());
  ASSERT_EQ(info.examples.size(), 3u);
  EXPECT_EQ(info.stroke_time_s, std::lround((added[0].stroke_time_s + added[1].stroke_time_s + added[2].stroke_time_s) / 3 * 30) / 30.0);

  auto cluster = db->load_cluster("point");
  ASSERT_TRUE(cluster) << cluster.error().message;
  EXPECT_EQ(cluster->skeleton.joint_names, fx.skeleton.joint_names);
  EXPECT_EQ(cluster->skeleton.parents, fx.skeleton.parents);
  auto rig = make_pointer_rig(cluster->skeleton, cluster->arm, cluster->pointing);
  ASSERT_TRUE(rig);
  EXPECT_TRUE(rig->uses_finger);
  for (size_t i = 0; i < 3; ++i) {
    const GestureExample& e = cluster->examples[i];
    EXPECT_EQ(e.name, fx.motions[i].name);
    EXPECT_EQ(info.examples[i].stroke_time_s, added[i].stroke_time_s);
    // Motion data comes back bit for bit.
    ASSERT_EQ(e.source.frame_count(), fx.motions[i].frame_count());
    EXPECT_EQ(0, std::memcmp(e.source.rotations.data(), fx.motions[i].rotations.data(),
                             fx.motions[i].rotations.size() * sizeof(glm::quat)));
    EXPECT_EQ(e.source.frame_rate, fx.motions[i].frame_rate);
    // Aligned to the common timing, and the stored metadata is the FK at the aligned stroke.
    ASSERT_EQ(e.motion.frame_count(), cluster->frame_count);
    const auto at_stroke = rig->evaluate(model_matrices(e.skeleton, e.motion.frame(cluster->stroke_frame)));
    EXPECT_LT(glm::length(at_stroke.wrist_position - e.stroke.wrist_position), 1e-5f);
    EXPECT_LT(glm::length(at_stroke.fingertip - e.stroke.fingertip), 1e-5f);
    EXPECT_LT(glm::length(at_stroke.direction - e.stroke.direction), 1e-5f);
    EXPECT_LT(1.0f - std::fabs(glm::dot(at_stroke.wrist_rotation, e.stroke.wrist_rotation)), 1e-6f);
  }
  // Examples on one skeleton share one skeleton row.
  RawDb raw(path);
  EXPECT_EQ(raw.count("skeletons"), 1);
}

TEST(GestureDatabase, RefusesBadExamplesAndKeepsTheRest) {
  const auto path = (test::temp_dir("db_refuse") / "g.db").string();
  Fixture fx;
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db) << db.error().message;
  ASSERT_TRUE(db->add_example(fx.input(0)));

  // No stroke: the arm does not move.
  Motion still = fx.motions[0];
  still.name = "still";
  for (size_t f = 0; f < still.frame_count(); ++f)
    std::copy(fx.motions[0].frame_rotations(0).begin(), fx.motions[0].frame_rotations(0).end(), still.frame_rotations(f).begin());
  ExampleInput in = fx.input(0);
  in.name = "still";
  in.motion = &still;
  auto refused = db->add_example(in);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("refused"), std::string::npos) << refused.error().message;
  EXPECT_NE(refused.error().message.find("no movement"), std::string::npos) << refused.error().message;
  EXPECT_NE(refused.error().message.find(path), std::string::npos);

  auto duplicate = db->add_example(fx.input(0));
  ASSERT_FALSE(duplicate);
  EXPECT_NE(duplicate.error().message.find("already"), std::string::npos) << duplicate.error().message;

  ExampleInput left = fx.input(1);
  left.arm = Arm::kLeft;
  auto wrong_arm = db->add_example(left);
  ASSERT_FALSE(wrong_arm);
  EXPECT_NE(wrong_arm.error().message.find("right arm"), std::string::npos) << wrong_arm.error().message;

  const Skeleton other = test::make_arm_skeleton(/*fingers=*/false);
  Motion other_motion = test::make_gesture_motion(other, GestureSpec{});
  ExampleInput mismatch = fx.input(1);
  mismatch.skeleton = &other;
  mismatch.motion = &other_motion;
  auto wrong_skeleton = db->add_example(mismatch);
  ASSERT_FALSE(wrong_skeleton);
  EXPECT_NE(wrong_skeleton.error().message.find("does not match"), std::string::npos) << wrong_skeleton.error().message;

  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters);
  ASSERT_EQ(clusters->size(), 1u);
  EXPECT_EQ(clusters->front().examples.size(), 1u);
}

TEST(GestureDatabase, ForcedFailureMidWriteLeavesNothing) {
  const auto path = (test::temp_dir("db_transaction") / "g.db").string();
  Fixture fx;
  { ASSERT_TRUE(GestureDatabase::open(path, DbOpenMode::kCreate)); }
  // The cluster timing update is the last statement of add_example, after the skeleton,
  // cluster and example rows are written: make it fail.
  {
    RawDb raw(path);
    raw.exec("CREATE TRIGGER fail_timing BEFORE UPDATE ON clusters BEGIN SELECT RAISE(ABORT, 'forced failure'); END");
  }
  {
    auto db = GestureDatabase::open(path, DbOpenMode::kReadWrite);
    ASSERT_TRUE(db) << db.error().message;
    auto failed = db->add_example(fx.input(0));
    ASSERT_FALSE(failed);
    EXPECT_NE(failed.error().message.find("forced failure"), std::string::npos) << failed.error().message;
  }
  {
    RawDb raw(path);
    EXPECT_EQ(raw.count("clusters"), 0);
    EXPECT_EQ(raw.count("examples"), 0);
    EXPECT_EQ(raw.count("skeletons"), 0);
    raw.exec("DROP TRIGGER fail_timing");
  }
  // An existing cluster: the failing second example leaves the first one as it was.
  auto db = GestureDatabase::open(path, DbOpenMode::kReadWrite);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db->add_example(fx.input(0)));
  auto before = db->list_clusters();
  ASSERT_TRUE(before);
  {
    RawDb raw(path);
    raw.exec("CREATE TRIGGER fail_timing BEFORE UPDATE ON clusters BEGIN SELECT RAISE(ABORT, 'forced failure'); END");
  }
  ASSERT_FALSE(db->add_example(fx.input(1)));
  auto after = db->list_clusters();
  ASSERT_TRUE(after);
  ASSERT_EQ(after->front().examples.size(), 1u);
  EXPECT_EQ(after->front().frame_count, before->front().frame_count);
  EXPECT_EQ(after->front().stroke_time_s, before->front().stroke_time_s);
}

TEST(GestureDatabase, RemoveExampleAndCluster) {
  const auto path = (test::temp_dir("db_remove") / "g.db").string();
  Fixture fx;
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  for (size_t i = 0; i < 3; ++i) ASSERT_TRUE(db->add_example(fx.input(i)));
  ASSERT_TRUE(db->add_example(fx.input(0, "other")));
  auto one = db->list_clusters();
  ASSERT_TRUE(one);
  ASSERT_TRUE(db->remove_example("point", "ex2"));
  EXPECT_FALSE(db->remove_example("point", "ex2"));
  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters);
  ASSERT_EQ(clusters->size(), 2u);
  const ClusterInfo& point = clusters->at(1);  // sorted by name: other, point
  ASSERT_EQ(point.name, "point");
  EXPECT_EQ(point.examples.size(), 2u);
  // Timing follows the remaining examples: mean of ex0 and ex1 only.
  const double mean = (point.examples[0].stroke_time_s + point.examples[1].stroke_time_s) / 2.0;
  EXPECT_NEAR(point.stroke_time_s, std::lround(mean * 30.0) / 30.0, 1e-9);
  ASSERT_TRUE(db->remove_cluster("point"));
  EXPECT_FALSE(db->load_cluster("point"));
  EXPECT_TRUE(db->load_cluster("other"));
  ASSERT_TRUE(db->remove_example("other", "ex0"));  // the last example takes its cluster along
  auto empty = db->list_clusters();
  ASSERT_TRUE(empty);
  EXPECT_TRUE(empty->empty());
  RawDb raw(path);
  EXPECT_EQ(raw.count("skeletons"), 0);
}

TEST(GestureDatabase, NewerSchemaIsRefused) {
  const auto path = (test::temp_dir("db_newer") / "g.db").string();
  { ASSERT_TRUE(GestureDatabase::open(path, DbOpenMode::kCreate)); }
  {
    RawDb raw(path);
    raw.exec("PRAGMA user_version = " + std::to_string(kGestureSchemaVersion + 1));
  }
  for (auto mode : {DbOpenMode::kReadOnly, DbOpenMode::kReadWrite, DbOpenMode::kCreate}) {
    auto db = GestureDatabase::open(path, mode);
    ASSERT_FALSE(db);
    EXPECT_NE(db.error().message.find(path), std::string::npos) << db.error().message;
    EXPECT_NE(db.error().message.find("newer"), std::string::npos) << db.error().message;
  }
}

TEST(GestureDatabase, BrokenFilesGiveClearErrors) {
  const auto dir = test::temp_dir("db_broken");
  const auto garbage = (dir / "garbage.db").string();
  {
    std::ofstream out(garbage, std::ios::binary);
    for (int i = 0; i < 200; ++i) out << "this is not a database, just text " << i << "\n";
  }
  auto g = GestureDatabase::open(garbage, DbOpenMode::kReadOnly);
  ASSERT_FALSE(g);
  EXPECT_NE(g.error().message.find(garbage), std::string::npos) << g.error().message;
  EXPECT_NE(g.error().message.find("not a gesture database"), std::string::npos) << g.error().message;
  EXPECT_EQ(g.error().message.find('\n'), std::string::npos);

  const auto foreign = (dir / "foreign.db").string();
  { RawDb raw(foreign); raw.exec("CREATE TABLE songs (title TEXT)"); }
  auto f = GestureDatabase::open(foreign, DbOpenMode::kReadWrite);
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().message.find("not a gesture database"), std::string::npos) << f.error().message;

  const auto missing_table = (dir / "missing_table.db").string();
  { ASSERT_TRUE(GestureDatabase::open(missing_table, DbOpenMode::kCreate)); }
  { RawDb raw(missing_table); raw.exec("DROP TABLE examples"); }
  auto m = GestureDatabase::open(missing_table, DbOpenMode::kReadOnly);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("no table 'examples'"), std::string::npos) << m.error().message;

  const auto missing_column = (dir / "missing_column.db").string();
  { ASSERT_TRUE(GestureDatabase::open(missing_column, DbOpenMode::kCreate)); }
  { RawDb raw(missing_column); raw.exec("ALTER TABLE examples DROP COLUMN tip_x"); }
  auto c = GestureDatabase::open(missing_column, DbOpenMode::kReadOnly);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("'tip_x'"), std::string::npos) << c.error().message;

  const auto absent = (dir / "absent.db").string();
  auto a = GestureDatabase::open(absent, DbOpenMode::kReadOnly);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message.find("no such"), std::string::npos) << a.error().message;
  EXPECT_FALSE(std::filesystem::exists(absent)) << "a read-only open must not create the file";

  auto in_missing_dir = GestureDatabase::open((dir / "no" / "such" / "dir.db").string(), DbOpenMode::kCreate);
  ASSERT_FALSE(in_missing_dir);
  EXPECT_NE(in_missing_dir.error().message.find("dir.db"), std::string::npos);
}

TEST(GestureDatabase, CorruptMotionBlobIsReported) {
  const auto path = (test::temp_dir("db_blob") / "g.db").string();
  Fixture fx;
  {
    auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
    ASSERT_TRUE(db);
    ASSERT_TRUE(db->add_example(fx.input(0)));
  }
  { RawDb raw(path); raw.exec("UPDATE examples SET rotations = x'00010203'"); }
  auto db = GestureDatabase::open(path, DbOpenMode::kReadOnly);
  ASSERT_TRUE(db);
  auto cluster = db->load_cluster("point");
  ASSERT_FALSE(cluster);
  EXPECT_NE(cluster.error().message.find("ex0"), std::string::npos) << cluster.error().message;
  EXPECT_NE(cluster.error().message.find("broken"), std::string::npos) << cluster.error().message;
}

}  // namespace
}  // namespace dx

// content/gestures/default.db: the default point cluster covers the workspace, and
// regenerating it with make_gestures gives the same bytes.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "deixis/gesture/database.hpp"
#include "gesture/gesture_test_util.hpp"

namespace dx {
namespace {

const std::string kDefaultDb = std::string(DEIXIS_SOURCE_DIR) + "/content/gestures/default.db";

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(DefaultGestures, PointClusterCoversTheWorkspace) {
  auto db = GestureDatabase::open(kDefaultDb, DbOpenMode::kReadOnly);
  ASSERT_TRUE(db) << db.error().message;
  auto cluster = db->load_cluster("point");
  ASSERT_TRUE(cluster) << cluster.error().message;
  EXPECT_EQ(cluster->gesture, "point");
  EXPECT_EQ(cluster->arm, Arm::kRight);
  ASSERT_GE(cluster->examples.size(), 20u);
  auto rig = make_pointer_rig(cluster->skeleton, cluster->arm, cluster->pointing);
  ASSERT_TRUE(rig);
  EXPECT_TRUE(rig->uses_finger) << "the trainer has index fingers";
  // Pointing directions at the stroke: to the character's right (-X) and left (+X), up and
  // down, and in front; fingertips near (close to the body) and far.
  int right = 0, left = 0, centre = 0, up = 0, down = 0, level = 0;
  for (const auto& e : cluster->examples) {
    const glm::vec3 d = e.stroke.direction;
    EXPECT_NEAR(glm::length(d), 1.0f, 1e-3f) << e.name;
    EXPECT_GT(d.z, 0.0f) << e.name << " points forwards";
    right += d.x < -0.35f;
    left += d.x > 0.35f;
    centre += std::fabs(d.x) < 0.25f;
    up += d.y > 0.3f;
    down += d.y < -0.3f;
    level += std::fabs(d.y) < 0.2f;
    // A whole motion: rest, rise, stroke, return. The stroke is well inside it.
    EXPECT_GT(e.source_stroke_time_s, 0.5) << e.name;
    EXPECT_LT(e.source_stroke_time_s, e.source.duration() - 0.8) << e.name;
    EXPECT_GE(e.source.frame_count(), 60u) << e.name;
  }
  EXPECT_GE(right, 3);
  EXPECT_GE(left, 3);
  EXPECT_GE(centre, 3);
  EXPECT_GE(up, 3);
  EXPECT_GE(down, 3);
  EXPECT_GE(level, 3);
  // The examples differ in speed: stroke times spread over at least 0.3 s.
  double lo = 1e9, hi = 0.0;
  for (const auto& e : cluster->examples) {
    lo = std::min(lo, e.source_stroke_time_s);
    hi = std::max(hi, e.source_stroke_time_s);
  }
  EXPECT_GT(hi - lo, 0.3);
}

// Undo in a demonstration session must not remove the shipped examples.
TEST(DefaultGestures, ShipsWithNothingToUndo) {
  auto db = GestureDatabase::open(kDefaultDb, DbOpenMode::kReadOnly);
  ASSERT_TRUE(db) << db.error().message;
  auto changes = db->recent_changes();
  ASSERT_TRUE(changes) << changes.error().message;
  EXPECT_TRUE(changes->empty()) << changes->size() << " journal entries, the newest: " << changes->front();
}

TEST(DefaultGestures, RegeneratesByteForByte) {
  const std::string tool = std::string(DEIXIS_BIN_DIR) + "/make_gestures";
  if (!std::filesystem::exists(tool)) GTEST_SKIP() << "make_gestures is not built in " << DEIXIS_BIN_DIR;
  const auto out = (test::temp_dir("default_db") / "default.db").string();
  const std::string command = tool + " --character " + DEIXIS_SOURCE_DIR + "/content/characters/trainer.glb --out " + out + " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const std::string regenerated = read_bytes(out);
  const std::string committed = read_bytes(kDefaultDb);
  ASSERT_FALSE(committed.empty());
  EXPECT_EQ(regenerated.size(), committed.size());
  EXPECT_TRUE(regenerated == committed)
      << "content/gestures/default.db is stale: run `cmake --build build --target regenerate_gestures`";
}

}  // namespace
}  // namespace dx

// The gesture database's change journal: undo of every kind of change back to the exact
// previous content, the journal's bound, undo across connections, a failing undo.
#include <gtest/gtest.h>

#include <functional>

#include "gesture/database_test_util.hpp"

namespace dx {
namespace {

using test::Demonstrations;
using test::RawSql;

// The state a reader sees and the data tables row by row (the journal itself left out).
struct Snapshot {
  std::string loaded;
  std::string rows;
  bool operator==(const Snapshot&) const = default;
};
Snapshot snapshot(const GestureDatabase& db) {
  return {test::loaded_state(db), test::content_fingerprint(db.path(), /*data_only=*/true)};
}

TEST(GestureDatabaseUndo, EveryKindOfChangeUndoesExactly) {
  Demonstrations demos;
  const std::string path = (test::temp_dir("undo_kinds") / "g.db").string();
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  Skeleton longer = demos.skeleton;
  for (auto& t : longer.rest_local) t.translation *= 1.2f;
  ExampleInput replacement = demos.input(2, "ex0b");
  replacement.skeleton = &longer;
  replacement.skeleton_name = "longer";

  // Each change with the description undo must give back.
  struct Step {
    std::function<bool()> change;
    std::string undo_message;
  };
  std::vector<Step> steps = {
      {[&] { return bool(db->add_example(demos.input(0))); }, "undid add of 'ex0' in cluster 'point'"},
      {[&] { return bool(db->add_example(demos.input(1))); }, "undid add of 'ex1' in cluster 'point'"},
      {[&] { return bool(db->set_cluster_settings("point", R"({"window": 9})")); }, "undid settings of cluster 'point'"},
      {[&] { return bool(db->refine_example("point", "ex1", demos.skeleton, demos.motions[2], demos.strokes[2])); },
       "undid refine of 'ex1' in cluster 'point'"},
      {[&] { return bool(db->replace_example("ex0", replacement)); },
       "undid replace of 'ex0' (now 'ex0b') in cluster 'point'"},
      {[&] { return bool(db->add_example(demos.input(2, "", "other"))); }, "undid add of 'ex2' in cluster 'other'"},
      {[&] { return bool(db->remove_example("point", "ex1")); }, "undid remove of 'ex1' in cluster 'point'"},
      {[&] { return bool(db->remove_cluster("other")); }, "undid remove of cluster 'other'"},
      {[&] { return bool(db->remove_example("point", "ex0b")); }, "undid remove of 'ex0b' in cluster 'point'"},
  };
  std::vector<Snapshot> before;
  for (const Step& step : steps) {
    before.push_back(snapshot(*db));
    ASSERT_TRUE(step.change()) << step.undo_message;
    EXPECT_NE(snapshot(*db), before.back()) << step.undo_message << ": the change changed something";
  }
  auto empty = db->list_clusters();
  ASSERT_TRUE(empty);
  EXPECT_TRUE(empty->empty()) << "the last removal took the last cluster";
  auto history = db->recent_changes();
  ASSERT_TRUE(history);
  ASSERT_EQ(history->size(), steps.size());
  EXPECT_EQ(history->front(), "remove of 'ex0b' in cluster 'point'");

  for (size_t i = steps.size(); i-- > 0;) {
    auto undone = db->undo_last_change();
    ASSERT_TRUE(undone) << undone.error().message;
    EXPECT_EQ(*undone, steps[i].undo_message);
    const Snapshot now = snapshot(*db);
    EXPECT_EQ(now.loaded, before[i].loaded) << steps[i].undo_message;
    EXPECT_EQ(now.rows, before[i].rows) << steps[i].undo_message;
    EXPECT_EQ(RawSql(path).text("PRAGMA foreign_key_check"), "") << steps[i].undo_message;
  }
  auto nothing = db->undo_last_change();
  ASSERT_FALSE(nothing);
  EXPECT_NE(nothing.error().message.find("nothing to undo"), std::string::npos) << nothing.error().message;
  EXPECT_NE(nothing.error().message.find(path), std::string::npos);
  RawSql raw(path);
  for (const char* table : {"journal", "journal_skeletons", "journal_clusters", "journal_examples", "skeletons"})
    EXPECT_EQ(raw.integer(fmt::format("SELECT count(*) FROM {}", table)), 0) << table;
}

TEST(GestureDatabaseUndo, JournalKeepsTheLastChanges) {
  Demonstrations demos;
  const std::string path = (test::temp_dir("undo_bound") / "g.db").string();
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db->add_example(demos.input(0)));
  const int changes = kGestureJournalLength + 8;
  for (int i = 1; i <= changes; ++i) {
    ASSERT_TRUE(db->set_cluster_settings("point", fmt::format(R"({{"step": {}}})", i)));
    ASSERT_TRUE(db->refine_example("point", "ex0", demos.skeleton, demos.motions[i % 3], demos.strokes[i % 3]));
  }
  RawSql raw(path);
  EXPECT_EQ(raw.integer("SELECT count(*) FROM journal"), kGestureJournalLength);
  EXPECT_EQ(raw.integer("SELECT count(*) FROM journal_examples"), kGestureJournalLength / 2) << "one copy per refine";
  EXPECT_EQ(raw.integer("SELECT count(*) FROM journal_clusters"), kGestureJournalLength);
  auto history = db->recent_changes();
  ASSERT_TRUE(history);
  EXPECT_EQ(history->size(), size_t(kGestureJournalLength));
  for (int i = 0; i < kGestureJournalLength; ++i) ASSERT_TRUE(db->undo_last_change()) << i;
  EXPECT_FALSE(db->undo_last_change());
  // Back to where the oldest kept change started: settings of step 24, 24 + 1 demonstrations.
  const int kept_steps = kGestureJournalLength / 2;
  auto settings = db->cluster_settings("point");
  ASSERT_TRUE(settings);
  EXPECT_EQ(*settings, fmt::format(R"({{"step":{}}})", changes - kept_steps));
  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters);
  EXPECT_EQ(clusters->front().examples.front().demonstrations, 1 + changes - kept_steps);
}

TEST(GestureDatabaseUndo, AnotherConnectionUndoesTheLastChange) {
  Demonstrations demos;
  const std::string path = (test::temp_dir("undo_shared") / "g.db").string();
  auto app = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(app);
  ASSERT_TRUE(app->add_example(demos.input(0)));
  const Snapshot before = snapshot(*app);
  ASSERT_TRUE(app->add_example(demos.input(1)));
  auto command = GestureDatabase::open(path, DbOpenMode::kReadWrite);
  ASSERT_TRUE(command);
  auto undone = command->undo_last_change();
  ASSERT_TRUE(undone) << undone.error().message;
  EXPECT_EQ(*undone, "undid add of 'ex1' in cluster 'point'");
  EXPECT_EQ(snapshot(*app), before) << "the first connection sees the undo at once";
}

TEST(GestureDatabaseUndo, FailedUndoKeepsStateAndJournal) {
  Demonstrations demos;
  const std::string path = (test::temp_dir("undo_fail") / "g.db").string();
  auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db->add_example(demos.input(0)));
  ASSERT_TRUE(db->refine_example("point", "ex0", demos.skeleton, demos.motions[1], demos.strokes[1]));
  const std::string before = test::content_fingerprint(path);
  // The journal entry is deleted last: make that fail after every restoring statement ran.
  ASSERT_EQ(RawSql(path).exec("CREATE TRIGGER keep BEFORE DELETE ON journal BEGIN SELECT RAISE(ABORT, 'forced failure'); END"), "");
  const std::string with_trigger = test::content_fingerprint(path);
  auto failed = db->undo_last_change();
  ASSERT_FALSE(failed);
  EXPECT_NE(failed.error().message.find("forced failure"), std::string::npos) << failed.error().message;
  EXPECT_EQ(test::content_fingerprint(path), with_trigger);
  ASSERT_EQ(RawSql(path).exec("DROP TRIGGER keep"), "");
  EXPECT_EQ(test::content_fingerprint(path), before);
  auto undone = db->undo_last_change();
  ASSERT_TRUE(undone) << undone.error().message;
  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters);
  EXPECT_EQ(clusters->front().examples.front().demonstrations, 1);
}

}  // namespace
}  // namespace dx

// The gesture database under faults (issue 13): a child process storing changes is killed
// with SIGKILL at random points, and a store that runs out of file size fails cleanly. After
// each fault the file passes PRAGMA integrity_check, keeps schema version 2, and holds exactly
// the state before or after the interrupted change.
//
// DEIXIS_DB_KILL_ROUNDS sets the number of kills (default 100; the issue's long run is 1000).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <random>
#include <thread>

#include "gesture/database_test_util.hpp"

namespace dx {
namespace {

using test::Demonstrations;
using test::RawSql;

// One change of the kill test: chosen by the parent from the round and the current state,
// made by the child (and, for the expected result, by the parent on a copy).
struct Change {
  enum Kind { kAdd, kAddKnownStroke, kRefine, kSettings, kReplace, kRemove, kUndo, kRemoveCluster } kind = kAdd;
  std::string example;  // the example it works on, or the name it adds
  size_t motion = 0;    // which demonstration it stores
  int round = 0;
};

Change choose_change(int round, const GestureDatabase& db) {
  Change change;
  change.round = round;
  change.motion = size_t(round) % 3;
  change.example = fmt::format("k{}", round);
  auto clusters = db.list_clusters();
  std::vector<std::string> names;
  if (clusters && !clusters->empty())
    for (const auto& e : clusters->front().examples) names.push_back(e.name);
  const size_t n = names.size();
  auto history = db.recent_changes();
  const bool can_undo = history && !history->empty();
  switch (round % 8) {
    case 0: change.kind = n < 6 ? Change::kAdd : Change::kRemove; break;
    case 1: change.kind = Change::kRefine; break;
    case 2: change.kind = Change::kSettings; break;
    case 3: change.kind = Change::kReplace; break;
    case 4: change.kind = n < 6 ? Change::kAddKnownStroke : Change::kRemove; break;
    case 5: change.kind = n >= 2 ? Change::kRemove : Change::kAdd; break;
    case 6: change.kind = can_undo ? Change::kUndo : Change::kAdd; break;
    default: change.kind = round % 24 == 7 ? Change::kRemoveCluster : Change::kRefine; break;
  }
  if (n == 0 && change.kind != Change::kUndo) change.kind = Change::kAdd;
  if (n > 0 && (change.kind == Change::kRefine || change.kind == Change::kReplace || change.kind == Change::kRemove))
    change.example = names[size_t(round) % n];
  return change;
}

Status make_change(GestureDatabase& db, const Change& change, const Demonstrations& demos) {
  const size_t m = change.motion;
  switch (change.kind) {
    case Change::kAdd:
    case Change::kAddKnownStroke: {
      ExampleInput input = demos.input(m, change.example);
      if (change.kind == Change::kAddKnownStroke) input.stroke_time_s = demos.strokes[m];
      if (auto r = db.add_example(input); !r) return r.error();
      return {};
    }
    case Change::kRefine:
      if (auto r = db.refine_example("point", change.example, demos.skeleton, demos.motions[m], demos.strokes[m]); !r)
        return r.error();
      return {};
    case Change::kSettings: return db.set_cluster_settings("point", fmt::format(R"({{"round": {}}})", change.round));
    case Change::kReplace: {
      ExampleInput input = demos.input(m);
      input.name.clear();
      if (auto r = db.replace_example(change.example, input); !r) return r.error();
      return {};
    }
    case Change::kRemove: return db.remove_example("point", change.example);
    case Change::kUndo:
      if (auto r = db.undo_last_change(); !r) return r.error();
      return {};
    case Change::kRemoveCluster: return db.remove_cluster("point");
  }
  return Error{"unknown change"};
}

int kill_rounds() {
  const char* text = std::getenv("DEIXIS_DB_KILL_ROUNDS");
  const int rounds = text ? std::atoi(text) : 0;
  return rounds > 0 ? rounds : 100;
}

// The kill test's folder: on tmpfs when there is one. A SIGKILL loses no page cache, so what it
// tests (SQLite's journal against a process dying) is the same there, without a disk's fsyncs
// slowing every round down; elsewhere the build folder.
std::filesystem::path kill_test_dir() {
  const std::filesystem::path shm = "/dev/shm";
  std::error_code error;
  if (!std::filesystem::is_directory(shm, error)) return test::temp_dir("db_kill");
  const auto dir = shm / fmt::format("deixis_db_kill_{}", getpid());
  std::filesystem::remove_all(dir, error);
  std::filesystem::create_directories(dir, error);
  return error ? test::temp_dir("db_kill") : dir;
}

TEST(GestureDatabaseFaults, KilledWriterLeavesTheStateBeforeOrAfter) {
  Demonstrations demos;
  const auto dir = kill_test_dir();
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code error;
      if (dir.string().rfind("/dev/shm/", 0) == 0) std::filesystem::remove_all(dir, error);
    }
  } cleanup{dir};
  const std::string path = (dir / "g.db").string();
  const std::string expected_path = (dir / "expected.db").string();
  {
    auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
    ASSERT_TRUE(db);
    ASSERT_TRUE(db->add_example(demos.input(0)));
    ASSERT_TRUE(db->add_example(demos.input(1)));
  }
  const int rounds = kill_rounds();
  int before_count = 0, after_count = 0, finished = 0, in_transaction = 0;
  std::mt19937 rng(20261216);
  std::string before = test::content_fingerprint(path);
  for (int round = 0; round < rounds; ++round) {
    Change change;
    {
      auto db = GestureDatabase::open(path, DbOpenMode::kReadOnly);
      ASSERT_TRUE(db) << db.error().message;
      change = choose_change(round, *db);
    }
    // The expected result: the same change on a copy, timed to aim the kill.
    std::filesystem::copy_file(path, expected_path, std::filesystem::copy_options::overwrite_existing);
    double change_us = 0.0;
    {
      auto copy = GestureDatabase::open(expected_path, DbOpenMode::kReadWrite);
      ASSERT_TRUE(copy) << copy.error().message;
      const auto start = std::chrono::steady_clock::now();
      auto made = make_change(*copy, change, demos);
      change_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
      ASSERT_TRUE(made) << "round " << round << ": " << made.message();
    }
    const std::string after = test::content_fingerprint(expected_path);
    ASSERT_NE(before, after) << "round " << round << ": the change changes the file";

    const auto delay = std::chrono::microseconds(
        int64_t(std::uniform_real_distribution<double>(0.0, 1.3 * change_us)(rng)));
    // The child says when it has the database open, so the kill lands in the change itself.
    int ready[2];
    ASSERT_EQ(pipe(ready), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(ready[0]);
      auto db = GestureDatabase::open(path, DbOpenMode::kReadWrite);
      if (!db || write(ready[1], "r", 1) != 1) _exit(1);
      _exit(make_change(*db, change, demos) ? 0 : 1);
    }
    close(ready[1]);
    char byte = 0;
    const bool opened = read(ready[0], &byte, 1) == 1;
    close(ready[0]);
    ASSERT_TRUE(opened) << "round " << round << ": the child could not open the database";
    std::this_thread::sleep_for(delay);
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    if (WIFEXITED(status)) {
      ASSERT_EQ(WEXITSTATUS(status), 0) << "round " << round << ": the child's change failed";
      ++finished;
    }
    // A journal left behind: the kill landed inside a write transaction.
    in_transaction += std::filesystem::exists(path + "-journal");

    // A reader first (as `deixis db list` after a crash), then the raw checks.
    {
      auto db = GestureDatabase::open(path, DbOpenMode::kReadOnly);
      ASSERT_TRUE(db) << "round " << round << ": " << db.error().message;
      const std::string loaded = test::loaded_state(*db);
      ASSERT_EQ(loaded.find("error:"), std::string::npos) << "round " << round << ": " << loaded.substr(0, 200);
    }
    {
      RawSql raw(path);
      ASSERT_EQ(raw.text("PRAGMA integrity_check"), "ok") << "round " << round;
      ASSERT_EQ(raw.integer("PRAGMA user_version"), 2) << "round " << round;
    }
    std::string now = test::content_fingerprint(path);
    if (WIFEXITED(status)) {
      ASSERT_TRUE(now == after) << "round " << round << ": a finished change is in the file";
    }
    if (now == before) {
      ++before_count;
    } else {
      ASSERT_TRUE(now == after) << "round " << round << " (change " << int(change.kind)
                                << "): the file holds neither the state before nor the state after the change";
      ++after_count;
    }
    before = std::move(now);
  }
  const int killed = rounds - finished;
  std::printf("[ kill test ] %d rounds: %d killed mid-change (%d inside the write transaction; %d left the state "
              "before, %d after), %d finished first\n",
              rounds, killed, in_transaction, before_count, after_count - finished, finished);
  RecordProperty("rounds", rounds);
  RecordProperty("killed", killed);
  RecordProperty("inside_transaction", in_transaction);
  RecordProperty("state_before", before_count);
  RecordProperty("state_after", after_count);
  EXPECT_GT(before_count, 0) << "no kill left the state before: aim the kills earlier";
  EXPECT_GT(killed, rounds / 4);
  EXPECT_GT(in_transaction, 0) << "no kill landed inside a write transaction";
}

TEST(GestureDatabaseFaults, FileSizeLimitDuringStoreFailsCleanly) {
  Demonstrations demos;
  const std::string path = (test::temp_dir("db_fsize") / "g.db").string();
  {
    auto db = GestureDatabase::open(path, DbOpenMode::kCreate);
    ASSERT_TRUE(db);
    ASSERT_TRUE(db->add_example(demos.input(0)));
  }
  const std::string before = test::content_fingerprint(path);
  // A long demonstration (600 frames) cannot fit in the size the file may grow to.
  test::GestureSpec spec;
  spec.frames = 600;
  spec.return_end = 19.0;
  spec.stroke = 8.0;
  spec.rise_start = 1.0;
  const Motion big = test::make_gesture_motion(demos.skeleton, spec);
  const auto limit = rlim_t(std::filesystem::file_size(path) + 8192);

  int message_pipe[2];
  ASSERT_EQ(pipe(message_pipe), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(message_pipe[0]);
    signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead of killing
    const rlimit size_limit{limit, limit};
    setrlimit(RLIMIT_FSIZE, &size_limit);
    std::string message = "stored";
    if (auto db = GestureDatabase::open(path, DbOpenMode::kReadWrite); !db) {
      message = "open: " + db.error().message;
    } else {
      ExampleInput input = demos.input(0, "big");
      input.motion = &big;
      if (auto r = db->add_example(input); !r) message = r.error().message;
    }
    const bool written = write(message_pipe[1], message.data(), message.size()) == ssize_t(message.size());
    _exit(written ? 0 : 1);
  }
  close(message_pipe[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = read(message_pipe[0], buffer, sizeof buffer)) > 0;) message.append(buffer, size_t(n));
  close(message_pipe[0]);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << message;

  EXPECT_NE(message, "stored") << "the store should not fit in " << limit << " bytes";
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("disk"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  auto db = GestureDatabase::open(path, DbOpenMode::kReadOnly);
  ASSERT_TRUE(db) << db.error().message;
  auto clusters = db->list_clusters();
  ASSERT_TRUE(clusters);
  EXPECT_EQ(clusters->front().examples.size(), 1u);
  RawSql raw(path);
  EXPECT_EQ(raw.text("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(test::content_fingerprint(path), before) << "the old content, unchanged";
}

}  // namespace
}  // namespace dx

// `deixis demonstrate` end to end, as a script would run it: the simulated vest plays a
// demonstration (an example of the shipped database, exported as BVH), the runtime's vest
// systems map it onto the trainer, the segmenter cuts it, and scripted remote buttons (the
// simulated vest's buttons=) or commands change the database. The database is checked with
// the gesture library after every step.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "deixis/gesture/database.hpp"
#include "support/bvh_clip.hpp"
#include "support/command.hpp"
#include "support/plugins.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;
using test::run_deixis;

// One folder per process: ctest runs each test in its own process, in parallel.
const fs::path kDir = fs::temp_directory_path() / ("deixis_demonstrate_cli_test_" + std::to_string(getpid()));
const std::string kDefaultDb = std::string(DEIXIS_SOURCE_DIR) + "/content/gestures/default.db";
// The demonstration: pointing right, middle height, far (the shipped example), looped.
const std::string kClip = "point_right_middle_far";
// Examples covering the right side: removed, so a target there is out of coverage.
const char* const kRightExamples[] = {"point_right_high_near", "point_right_high_far",  "point_right_middle_near",
                                      "point_right_middle_far", "point_right_low_near", "point_right_low_far",
                                      "point_extra_01",        "point_extra_02",       "point_extra_04",
                                      "point_extra_05"};

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// The simulated vest playing the clip, looped: loop n's segment ends early in loop n + 1. Its
// T-pose lasts 4 s so that `run`'s calibration (requested at 0.5 s, taken after the vest's 3 s
// countdown) still sees it; then the clip's first pose for 3 s, the rest before the motion.
std::string vest_device(const std::string& buttons) {
  return "--device \"sim_device motion=" + (kDir / "clips" / (kClip + ".bvh")).string() +
         " clock=virtual loop=1 noise_deg=0.5 tpose_s=4 settle_s=3 buttons=" + buttons + "\"";
}

struct Example {
  std::string name;
  int demonstrations = 0;
};

std::vector<Example> examples_of(const fs::path& db) {
  auto opened = GestureDatabase::open(db.string(), DbOpenMode::kReadOnly);
  EXPECT_TRUE(opened) << opened.error().message;
  std::vector<Example> out;
  if (!opened) return out;
  auto clusters = opened->list_clusters();
  EXPECT_TRUE(clusters) << clusters.error().message;
  for (const ClusterInfo& c : clusters ? *clusters : std::vector<ClusterInfo>{})
    for (const ExampleInfo& e : c.examples) out.push_back({e.name, e.demonstrations});
  return out;
}

int demonstrations_of(const fs::path& db, const std::string& name) {
  for (const Example& e : examples_of(db))
    if (e.name == name) return e.demonstrations;
  return 0;
}

class DemonstrateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kDir);
    fs::create_directories(kDir);
    const auto exported = run_deixis("db export --db " + q(kDefaultDb) + " --cluster point --format bvh --out " +
                                     q(kDir / "clips"), true);
    ASSERT_EQ(exported.exit_code, 0) << exported.output;
    clip_duration_s_ = clip_duration();
  }

  static double clip_duration() { return test::bvh_duration_s(kDir / "clips" / (kClip + ".bvh")); }

  void SetUp() override {
    DEIXIS_REQUIRE_PLUGIN("sim_device");
    db_ = kDir / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".db");
    fs::remove(db_);
  }

  // Stream time in the middle of loop n (0-based) of the clip: loop n - 1's segment has
  // ended and loop n's has not.
  static double mid_loop(int n) { return kTPoseS + (n + 0.5) * clip_duration_s_; }

  nlohmann::json demonstrate(const std::string& args, int expect_exit = 0) const {
    const auto r = run_deixis("demonstrate --db " + q(db_) + " --cluster point --clock virtual --countdown 0 --json " + args);
    EXPECT_EQ(r.exit_code, expect_exit) << args << "\n" << r.output;
    return nlohmann::json::parse(r.output, nullptr, false);
  }

  static constexpr double kTPoseS = 4.0 + 3.0;  // the simulated vest's T-pose and settling before the motion
  static inline double clip_duration_s_ = 0;
  fs::path db_;
};

std::string at(double t, const char* what) { return std::to_string(t) + ":" + what; }

TEST_F(DemonstrateCli, PlusButtonCreatesAnExampleFromTheCandidate) {
  const std::string buttons = at(0.8, "a") + "," + at(mid_loop(1), "plus");
  const nlohmann::json out = demonstrate(vest_device(buttons) + " --seconds " + std::to_string(mid_loop(1) + 0.5));
  ASSERT_TRUE(out.is_object());
  EXPECT_EQ(out["examples_before"], 0);
  EXPECT_EQ(out["examples_after"], 1);
  ASSERT_GE(out["segments"].size(), 1u);
  bool created = false;
  for (const auto& s : out["segments"]) created |= s["action"] == "create" && s["example"] == "demo_001";
  EXPECT_TRUE(created) << out.dump(2);
  const auto examples = examples_of(db_);
  ASSERT_EQ(examples.size(), 1u);
  EXPECT_EQ(examples[0].name, "demo_001");
  EXPECT_EQ(examples[0].demonstrations, 1);
  // The remote saw the states: recording, candidate waiting, then a rumble for the change.
  const auto& feedback = out["feedback"];
  EXPECT_NE(std::find(feedback.begin(), feedback.end(), "leds 1 1 0 0"), feedback.end()) << feedback.dump();
  EXPECT_NE(std::find(feedback.begin(), feedback.end(), "rumble 0.2"), feedback.end()) << feedback.dump();
}

TEST_F(DemonstrateCli, RefineReplaceDeleteDiscardAndUndoStepByStep) {
  // 1. Create demo_001 from loop 0.
  demonstrate(vest_device(at(0.8, "a") + "," + at(mid_loop(1), "plus")) + " --seconds " + std::to_string(mid_loop(1) + 0.3));
  ASSERT_EQ(demonstrations_of(db_, "demo_001"), 1);
  // 2. Refine it with loop 0 of a new run (button One): two demonstrations.
  demonstrate(vest_device(at(0.8, "a") + "," + at(mid_loop(1), "one")) + " --seconds " + std::to_string(mid_loop(1) + 0.3));
  EXPECT_EQ(examples_of(db_).size(), 1u);
  EXPECT_EQ(demonstrations_of(db_, "demo_001"), 2);
  // 3. Replace it (button Two, the nearest): back to one demonstration, same name.
  demonstrate(vest_device(at(0.8, "a") + "," + at(mid_loop(1), "two")) + " --seconds " + std::to_string(mid_loop(1) + 0.3));
  EXPECT_EQ(examples_of(db_).size(), 1u);
  EXPECT_EQ(demonstrations_of(db_, "demo_001"), 1);
  // 4. Discard (Home) then Plus: nothing is stored.
  demonstrate(vest_device(at(0.8, "a") + "," + at(mid_loop(1), "home") + "," + at(mid_loop(1) + 0.2, "plus")) +
                  " --seconds " + std::to_string(mid_loop(1) + 0.5));  // Plus is refused: no candidate
  EXPECT_EQ(examples_of(db_).size(), 1u);
  // 5. Delete: select (Right), Minus once (armed, nothing deleted), Minus again (deleted).
  const nlohmann::json armed = demonstrate(vest_device(at(0.5, "right") + "," + at(0.7, "minus")) + " --seconds 1.2");
  EXPECT_EQ(examples_of(db_).size(), 1u) << armed.dump(2);
  demonstrate(vest_device(at(0.5, "right") + "," + at(0.7, "minus") + "," + at(0.9, "minus")) + " --seconds 1.2");
  EXPECT_EQ(examples_of(db_).size(), 0u);
  // 6. Undo (no button: the U key, here a scripted command) restores the deleted example.
  demonstrate(vest_device("none") + " --commands 0.5:undo --seconds 1");
  ASSERT_EQ(examples_of(db_).size(), 1u);
  EXPECT_EQ(examples_of(db_)[0].name, "demo_001");
}

TEST_F(DemonstrateCli, AutoCreateClosesAGapInCoverage) {
  fs::copy_file(kDefaultDb, db_);
  for (const char* name : kRightExamples) {
    const auto removed = run_deixis("db remove --db " + q(db_) + " --cluster point --example " + name, true);
    ASSERT_EQ(removed.exit_code, 0) << removed.output;
  }
  // A target to the trainer's right at shoulder height: only the removed examples covered it.
  const nlohmann::json out =
      demonstrate(vest_device("none") + " --auto create --target=-2,1.35,1.2 --seconds " + std::to_string(mid_loop(1)));
  ASSERT_TRUE(out.is_object());
  EXPECT_EQ(out["target"]["before"]["status"], "insufficient_examples") << out["target"].dump(2);
  EXPECT_GE(out["examples_after"].get<int>(), out["examples_before"].get<int>() + 1);
  EXPECT_EQ(out["target"]["after"]["status"], "ok") << out.dump(2);
}

TEST_F(DemonstrateCli, BadUsageAndFailuresHaveExitCodes) {
  auto r = run_deixis("demonstrate --cluster point " + vest_device("none"), true);
  EXPECT_EQ(r.exit_code, 2) << r.output;  // --db missing
  r = run_deixis("demonstrate --db " + q(db_) + " --cluster point --auto sometimes " + vest_device("none"), true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--auto 'sometimes'"), std::string::npos) << r.output;
  r = run_deixis("demonstrate --db " + q(db_) + " --cluster point --commands 1:explode " + vest_device("none"), true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("explode"), std::string::npos) << r.output;
  // A device that fails: an unknown plugin.
  r = run_deixis("demonstrate --db " + q(db_) + " --cluster point --clock virtual --seconds 1 --device no_such_plugin", true);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no_such_plugin"), std::string::npos) << r.output;
  // A database that cannot be written: a folder in its place.
  fs::create_directories(kDir / "a_folder.db");
  r = run_deixis("demonstrate --db " + q(kDir / "a_folder.db") + " --cluster point --seconds 1 " + vest_device("none"), true);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("a_folder.db"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace dx

namespace dx {
namespace {

// `deixis run --demonstrate` offscreen on a copy of the shipped database, the simulated vest
// pressing `buttons`, until `until_s` of stream time (10 frames a second): the report's
// "demonstration" object, or null after a failed expectation.
nlohmann::json run_demonstration(const fs::path& db, const std::string& buttons, double until_s, const fs::path& report) {
  fs::copy_file(kDefaultDb, db);
  const auto r = run_deixis("run --demonstrate --offscreen --clock virtual --input-hz 120 --frames " +
                            std::to_string(int(until_s * 10)) + " --frames-dir - --size 320x240 --calibrate-at 0.5 --db " +
                            q(db) + " " + vest_device(buttons) + " --report " + q(report), true);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  EXPECT_TRUE(j.is_object() && j.contains("demonstration")) << r.output;
  return j.is_object() && j.contains("demonstration") ? j["demonstration"] : nlohmann::json();
}

// The same session inside `deixis run --demonstrate` (offscreen, virtual time): the remote's
// A and Plus create an example in the database the pointing feature reads, and the run report
// carries the demonstration's state and segments.
TEST_F(DemonstrateCli, RunDemonstrateCreatesAnExampleAndReportsIt) {
  const nlohmann::json d = run_demonstration(db_, at(0.8, "a") + "," + at(mid_loop(1), "plus"), mid_loop(1) + 1.5,
                                             kDir / "run_report.json");
  ASSERT_FALSE(d.is_null());
  EXPECT_EQ(d["examples"], 25) << d.dump(2);
  bool created = false;
  for (const auto& s : d["segments"]) created |= s["action"] == "create";
  EXPECT_TRUE(created) << d.dump(2);
  EXPECT_EQ(examples_of(db_).size(), 25u);
}

// B plays the candidate on the character and, beside it, the synthesis towards the candidate's
// stroke direction. Plus first stores loop 0's candidate, so the cluster covers the direction
// of loop 1's (the same clip) and its synthesis is ok; the run ends while both still play.
TEST_F(DemonstrateCli, RunDemonstratePlaysTheCandidateBesideItsSynthesis) {
  const std::string buttons = at(0.8, "a") + "," + at(mid_loop(1), "plus") + "," + at(mid_loop(2), "b");
  const nlohmann::json d = run_demonstration(db_, buttons, mid_loop(2) + 0.6, kDir / "run_comparison_report.json");
  ASSERT_FALSE(d.is_null());
  ASSERT_TRUE(d.contains("comparison")) << "B made no comparison\n" << d.dump(2);
  EXPECT_EQ(d["comparison"]["status"], "ok") << d.dump(2);
  EXPECT_TRUE(d["comparison"]["playing"].get<bool>()) << d.dump(2);
  // The target lies on the candidate's finger ray, 2 m from the shoulder: to the trainer's
  // right (-X in the world, the trainer faces +Z), forward and at about shoulder height, as the
  // demonstrated clip points (a calibration taken with the arm hanging points it up and back).
  const auto& target = d["comparison"]["target"];
  EXPECT_LT(target[0].get<double>(), -0.5) << d.dump(2);
  EXPECT_GT(target[2].get<double>(), 0.5) << d.dump(2);
  EXPECT_NEAR(target[1].get<double>(), 1.35, 0.45) << d.dump(2);
  EXPECT_EQ(d["examples"], 25) << "Plus stored one example, B changes nothing";
}

}  // namespace
}  // namespace dx

// `deixis scenario sequence add|remove|list` and `scenario step add|remove`, run as a script
// would: the edits reach the file (read back with the loader and `sequence list --json`), and
// every bad argument is one clear line with the documented exit code, leaving the file byte for
// byte as it was.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "deixis/asset/scenario.hpp"
#include "support/command.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A room made by `scenario new` with a selectable valve, a lamp and a second camera.
class SequenceCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_path("deixis_sequence_cli_", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = (dir_ / "room.json").string();
    ASSERT_EQ(deixis("new " + file_).exit_code, 0);
    ASSERT_EQ(deixis("add " + file_ + " --name valve --shape cylinder --at 0.5,1.1,0.5").exit_code, 0);
    ASSERT_EQ(deixis("add " + file_ + " --name lamp --shape cone --at 0,2.7,1.3").exit_code, 0);
    auto s = load_scenario(file_);
    ASSERT_TRUE(s.ok()) << s.error().message;
    s->cameras.push_back({"side", {3.0f, 1.6f, 2.0f}, {0.0f, 1.2f, 0.0f}, 50.0f});
    ASSERT_TRUE(save_scenario(file_, *s).ok());
  }
  test::CommandResult deixis(const std::string& args) { return test::run_deixis("scenario " + args, true); }
  fs::path dir_;
  std::string file_;
};

TEST_F(SequenceCli, StepsOfEveryTypeReachTheFileInOrder) {
  ASSERT_EQ(deixis("sequence add " + file_ + " intro --caption \"The valve\"").exit_code, 0);
  for (const char* step : {"--point valve --hold-s 0.5", "--hold 1.5", "--wait-click --offscreen-s 0.25",
                                  "--look-at-camera 2", "--camera side", "--caption \"\""}) {
    auto added = deixis("step add " + file_ + " intro " + step);
    ASSERT_EQ(added.exit_code, 0) << step << "\n" << added.output;
  }
  auto first = deixis("step add " + file_ + " intro --point lamp --at 0 --json");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(nlohmann::json::parse(first.output)["index"], 0);

  auto loaded = load_scenario(file_);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const ScenarioSequence* q = loaded->sequence("intro");
  ASSERT_NE(q, nullptr);
  using T = SequenceStepType;
  const std::vector<SequenceStep> expected = {
      {T::kPoint, "lamp", "", "", 0.0f},       {T::kCaption, "", "The valve", "", 0.0f}, {T::kPoint, "valve", "", "", 0.5f},
      {T::kHold, "", "", "", 1.5f},            {T::kWaitClick, "", "", "", 0.25f},       {T::kLookAtCamera, "", "", "", 2.0f},
      {T::kCamera, "", "", "side", 0.0f},      {T::kCaption, "", "", "", 0.0f}};
  EXPECT_EQ(q->steps, expected);

  // Removing step 1 (the caption) shifts the rest; the listing says what the file holds.
  ASSERT_EQ(deixis("step remove " + file_ + " intro 1").exit_code, 0);
  auto listed = test::run_deixis("scenario sequence list " + file_ + " --json");
  ASSERT_EQ(listed.exit_code, 0) << listed.output;
  const nlohmann::json doc = nlohmann::json::parse(listed.output);
  ASSERT_EQ(doc["sequences"].size(), 1u);
  const nlohmann::json& steps = doc["sequences"][0]["steps"];
  ASSERT_EQ(steps.size(), 7u);
  EXPECT_EQ(steps[1], nlohmann::json({{"index", 1}, {"type", "point"}, {"object", "valve"}, {"hold_s", 0.5}}));
  EXPECT_EQ(steps[3], nlohmann::json({{"index", 3}, {"type", "wait_click"}, {"offscreen_s", 0.25}}));
  EXPECT_EQ(steps[4], nlohmann::json({{"index", 4}, {"type", "look_at_camera"}, {"seconds", 2.0}}));
  EXPECT_EQ(steps[5]["camera"], "side");

  // A second sequence, then the first removed: the listing and `list` agree.
  ASSERT_EQ(deixis("sequence add " + file_ + " short --hold 1").exit_code, 0);
  ASSERT_EQ(deixis("sequence remove " + file_ + " intro").exit_code, 0);
  auto objects = test::run_deixis("scenario list " + file_ + " --json");
  EXPECT_EQ(nlohmann::json::parse(objects.output)["sequences"], nlohmann::json({"short"})) << objects.output;
}

TEST_F(SequenceCli, EveryBadArgumentLeavesTheFileUntouched) {
  ASSERT_EQ(deixis("sequence add " + file_ + " tour --point valve").exit_code, 0);
  const std::string before = read_bytes(file_);
  struct Bad {
    std::string args;
    int exit_code;
    std::string message;
  };
  const Bad cases[] = {
      {"sequence add {} tour --hold 1", 1, "a sequence named 'tour' exists already"},
      {"sequence add {} empty", 2, "give exactly one step"},
      {"sequence remove {} tour nope", 1, "no sequence 'nope' (sequences: tour)"},
      {"sequence list {} nope", 1, "no sequence 'nope' (sequences: tour)"},
      {"step add {} nope --hold 1", 1, "no sequence 'nope' (sequences: tour)"},
      {"step add {} tour --point pump", 1, "/sequences/0/steps/1/object: no object \"pump\""},
      {"step add {} tour --point floor", 1, "/sequences/0/steps/1/object: \"floor\" is not selectable"},
      {"step add {} tour --camera top", 1, "/sequences/0/steps/1/camera: no camera \"top\""},
      {"step add {} tour --hold 0", 1, "/sequences/0/steps/1/seconds: must be more than 0"},
      {"step add {} tour --hold 601", 1, "/sequences/0/steps/1/seconds: expected a number in [0, 600]"},
      {"step add {} tour --look-at-camera -1", 1, "/sequences/0/steps/1/seconds"},
      {"step add {} tour --hold one", 2, "--hold 'one': expected a number of seconds"},
      {"step add {} tour --hold 1 --point valve", 2, "give exactly one step"},
      {"step add {} tour --hold-s 1 --hold 1", 2, "--hold-s is for --point steps"},
      {"step add {} tour --offscreen-s 1 --hold 1", 2, "--offscreen-s is for --wait-click steps"},
      {"step add {} tour --hold 1 --at 5", 1, "--at 5: sequence 'tour' has 1 steps (--at 0 to 1)"},
      {"step add {} tour --hold 1 --at -1", 2, "--at '-1': expected a step index"},
      {"step remove {} tour 3", 1, "sequence 'tour' has no step 3 (steps 0 to 0)"},
      {"step remove {} tour x", 2, "INDEX 'x': expected a step index"},
      {"step remove {} tour 0", 1, "step 0 is the last of sequence 'tour'"},
      {"remove {} valve", 1, "'valve' is pointed at by sequence 'tour' step 0"},
  };
  for (const Bad& c : cases) {
    std::string args = c.args;
    args.replace(args.find("{}"), 2, file_);
    auto result = deixis(args);
    EXPECT_EQ(result.exit_code, c.exit_code) << args << "\n" << result.output;
    EXPECT_NE(result.output.find(c.message), std::string::npos) << args << "\n" << result.output;
    EXPECT_EQ(result.output.find('\n'), result.output.size() - 1) << "one line: " << result.output;
    EXPECT_EQ(read_bytes(file_), before) << args << " changed the file";
  }
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << "left behind: " << entry.path();
}

}  // namespace
}  // namespace dx

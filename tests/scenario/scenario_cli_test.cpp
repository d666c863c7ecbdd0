// `deixis scenario new|list|add|set|remove|validate`, run as a script would: the edits reach the
// file and read back through `list --json` and the loader; every bad argument is a clear error
// with the documented exit code and leaves the file byte for byte as it was.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "deixis/asset/scenario.hpp"
#include "support/command.hpp"

namespace dx {
namespace {

namespace fs = std::filesystem;

const char* kBoxProp = "/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb";

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh folder per test, with a scenario made by `scenario new`.
class ScenarioCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_path("deixis_scenario_cli_", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = (dir_ / "room.json").string();
    auto made = deixis("new " + file_);
    ASSERT_EQ(made.exit_code, 0) << made.output;
  }
  test::CommandResult deixis(const std::string& args) { return test::run_deixis("scenario " + args, true); }
  nlohmann::json list() {
    auto listed = test::run_deixis("scenario list " + file_ + " --json");
    EXPECT_EQ(listed.exit_code, 0) << listed.output;
    return nlohmann::json::parse(listed.output, nullptr, false);
  }
  static nlohmann::json find(const nlohmann::json& listing, const std::string& name) {
    for (const auto& o : listing["objects"])
      if (o["name"] == name) return o;
    return nullptr;
  }
  // Copies the Khronos sample box into the scenario's folder (props must live inside it).
  bool copy_box_prop(const std::string& name) {
    if (!fs::exists(kBoxProp)) return false;
    fs::create_directories(dir_ / "props");
    fs::copy_file(kBoxProp, dir_ / "props" / name, fs::copy_options::overwrite_existing);
    return true;
  }
  fs::path dir_;
  std::string file_;
};

glm::vec3 vec(const nlohmann::json& j) { return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>()}; }

TEST_F(ScenarioCli, NewMakesALoadableRoomAndRefusesToOverwrite) {
  auto loaded = load_scenario(file_);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_TRUE(fs::exists(loaded->resolve(loaded->character.model))) << loaded->character.model;
  EXPECT_NE(loaded->camera("default"), nullptr);
  const std::string before = read_bytes(file_);
  auto again = deixis("new " + file_);
  EXPECT_EQ(again.exit_code, 1) << again.output;
  EXPECT_NE(again.output.find("exists already"), std::string::npos) << again.output;
  EXPECT_EQ(read_bytes(file_), before);
  auto valid = deixis("validate " + file_ + " --json");
  ASSERT_EQ(valid.exit_code, 0) << valid.output;
  EXPECT_NE(valid.output.find("\"ok\": true"), std::string::npos) << valid.output;
}

TEST_F(ScenarioCli, AddSetRemoveReachTheFileAndTheListing) {
  auto added = deixis("add " + file_ + " --name crate --shape box --size 0.5,0.4,0.3 --at -1,0.2,2 --yaw 30 --not-selectable");
  ASSERT_EQ(added.exit_code, 0) << added.output;
  auto pump = deixis("add " + file_ + " --name pump --shape cylinder --size 0.3,0.6,0.3 --at 1,0,2 --yaw 90 --selectable");
  ASSERT_EQ(pump.exit_code, 0) << pump.output;
  // The anchor is given in the object's space; list reports it in world space (yaw 90: +Z -> +X).
  auto set = deixis("set " + file_ + " pump --anchor 0,0.4,0.1");
  ASSERT_EQ(set.exit_code, 0) << set.output;

  nlohmann::json listing = list();
  ASSERT_FALSE(listing.is_discarded());
  ASSERT_TRUE(listing.contains("sequences") && listing["sequences"].is_array());
  const nlohmann::json p = find(listing, "pump");
  ASSERT_FALSE(p.is_null()) << listing.dump(2);
  // Exactly these keys, in this order (the printed text, not a sorted parse of it).
  auto listed = test::run_deixis("scenario list " + file_ + " --json");
  const auto ordered_listing = nlohmann::ordered_json::parse(listed.output, nullptr, false);
  std::vector<std::string> keys;
  for (const auto& o : ordered_listing["objects"])
    if (o["name"] == "pump")
      for (const auto& [key, value] : o.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"name", "shape", "position", "yaw_deg", "selectable", "anchor"})) << p.dump();
  EXPECT_EQ(p["shape"], "cylinder");
  EXPECT_EQ(p["position"], nlohmann::json::parse("[1, 0, 2]"));
  EXPECT_EQ(p["yaw_deg"], 90);
  EXPECT_TRUE(p["selectable"].get<bool>());
  EXPECT_LT(glm::length(vec(p["anchor"]) - glm::vec3(1.1f, 0.4f, 2.0f)), 1e-5f) << p.dump();
  EXPECT_FALSE(find(listing, "crate")["selectable"].get<bool>());
  EXPECT_EQ(find(listing, "crate")["yaw_deg"], 30);

  // Rename, scale and a world-space anchor; the loader reads back exactly that.
  ASSERT_EQ(deixis("set " + file_ + " crate --rename box --scale 2 --selectable --anchor-world -1,0.4,2").exit_code, 0);
  auto s = load_scenario(file_);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_EQ(s->object("crate"), nullptr);
  const ScenarioObject* box = s->object("box");
  ASSERT_NE(box, nullptr);
  EXPECT_EQ(box->transform.scale, glm::vec3(2.0f));
  EXPECT_TRUE(box->selectable);
  EXPECT_LT(glm::length(box->anchor_world() - glm::vec3(-1, 0.4f, 2)), 1e-5f);
  EXPECT_EQ(box->size, glm::vec3(0.5f, 0.4f, 0.3f));

  ASSERT_EQ(deixis("remove " + file_ + " box pump").exit_code, 0);
  listing = list();
  EXPECT_TRUE(find(listing, "box").is_null() && find(listing, "pump").is_null()) << listing.dump(2);
  EXPECT_FALSE(find(listing, "floor").is_null());
}

TEST_F(ScenarioCli, AGltfPropIsStoredRelativeToTheScenario) {
  if (!copy_box_prop("box.glb")) GTEST_SKIP() << kBoxProp << " is absent (Debian package assimp-testmodels)";
  auto added = deixis("add " + file_ + " --name pump --model " + (dir_ / "props/box.glb").string() + " --at 1,0,2 --yaw 90 --selectable --json");
  ASSERT_EQ(added.exit_code, 0) << added.output;
  const auto printed = nlohmann::json::parse(added.output.substr(added.output.find('{')), nullptr, false);
  EXPECT_EQ(printed.value("model", ""), "props/box.glb") << added.output;
  nlohmann::json listing = list();
  EXPECT_EQ(find(listing, "pump")["model"], "props/box.glb");
  EXPECT_FALSE(find(listing, "pump").contains("shape"));
  auto valid = deixis("validate " + file_);
  EXPECT_EQ(valid.exit_code, 0) << valid.output;
  // The same room loads from another working directory: the path is relative to the file.
  auto elsewhere = test::run_shell("cd / && env -u DEIXIS_PLUGIN_PATH " DEIXIS_BIN_DIR "/deixis scenario validate " + file_ + " 2>&1");
  EXPECT_EQ(elsewhere.exit_code, 0) << elsewhere.output;
}

struct BadArgument {
  const char* args;      // after "scenario", FILE substituted for {}
  int exit_code;
  const char* message;   // part of the error
  bool needs_prop = false;  // the Khronos sample box copied in
};

TEST_F(ScenarioCli, EveryBadArgumentLeavesTheFileUntouched) {
  ASSERT_EQ(deixis("add " + file_ + " --name valve --shape cylinder --size 0.4,0.05,0.4 --at 0.5,1.1,0.5").exit_code, 0);
  // A sequence that points at the valve, written by hand (the loader checks it).
  {
    auto s = load_scenario(file_);
    ASSERT_TRUE(s.ok());
    s->sequences.push_back({"tour", {{SequenceStepType::kPoint, "valve", "", "", 0}}});
    ASSERT_TRUE(save_scenario(file_, *s).ok());
  }
  const bool have_prop = copy_box_prop("box.glb");
  std::ofstream(dir_ / "broken.glb") << "glTF but not really";
  if (have_prop) fs::copy_file(kBoxProp, dir_.parent_path() / "deixis_scenario_cli_outside.glb", fs::copy_options::overwrite_existing);
  const std::string before = read_bytes(file_);
  const BadArgument cases[] = {
      {"set {} pump --at 1,0,2", 1, "no object 'pump' (objects: floor, valve)"},
      {"remove {} floor pump", 1, "no object 'pump' (objects: floor, valve)"},
      {"remove {} valve", 1, "'valve' is pointed at by sequence 'tour' step 0"},
      {"set {} valve --at 1,0", 2, "--at '1,0': expected 3 numbers separated by commas"},
      {"set {} valve --at 1,x,2", 2, "--at '1,x,2'"},
      {"set {} valve --at 1,2,3,4", 2, "--at '1,2,3,4'"},
      {"set {} valve --yaw ninety", 2, "--yaw 'ninety'"},
      {"set {} valve --scale 0", 1, "/objects/1/transform/scale/0: must not be 0"},
      {"set {} valve --size 0,1,1", 1, "/objects/1/size/0"},
      {"set {} valve --color 1,2,0", 1, "/objects/1/color/1"},
      {"set {} valve --anchor 1,nan,0", 2, "--anchor '1,nan,0'"},
      {"set {} valve --yaw 10 --rotation 0,10,0", 2, "--yaw or --rotation"},
      {"set {} valve --selectable --not-selectable", 2, "not both"},
      {"set {} valve --not-selectable", 1, "/sequences/0/steps/0/object: \"valve\" is not selectable"},
      {"set {} valve --rename floor", 1, "--rename floor: an object of that name exists already"},
      {"add {} --name valve --shape box", 1, "an object named 'valve' exists already"},
      {"add {} --name lamp --shape pyramid", 2, "--shape 'pyramid': expected box, sphere, cylinder or cone"},
      {"add {} --name lamp", 2, "give --model FILE or --shape NAME"},
      {"add {} --name lamp --model nowhere.glb", 1, "--model nowhere.glb: outside the scenario's content folder"},
      {"add {} --name lamp --model @DIR@/missing.glb", 1, "missing.glb: no such file"},
      {"add {} --name lamp --model @DIR@/broken.glb", 1, "broken.glb: cannot be loaded as a prop"},
      {"add {} --name lamp --model @DIR@/../deixis_scenario_cli_outside.glb", 1, "outside the scenario's content folder", true},
      {"add {} --name lamp --model @DIR@/props/box.glb --size 1,1,1", 2, "--size is for primitives", true},
  };
  for (const BadArgument& c : cases) {
    std::string args = c.args;
    args.replace(args.find("{}"), 2, file_);
    if (const size_t at = args.find("@DIR@"); at != std::string::npos) args.replace(at, 5, dir_.string());
    if (c.needs_prop && !have_prop) continue;  // said at the end
    auto result = deixis(args);
    EXPECT_EQ(result.exit_code, c.exit_code) << args << "\n" << result.output;
    EXPECT_NE(result.output.find(c.message), std::string::npos) << args << "\n" << result.output;
    EXPECT_EQ(result.output.find('\n'), result.output.size() - 1) << "one line: " << result.output;
    EXPECT_EQ(read_bytes(file_), before) << args << " changed the file";
  }
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << "left behind: " << entry.path();
  if (!have_prop) GTEST_SKIP() << "the prop cases need " << kBoxProp << " (assimp-testmodels); the others passed";
}

TEST_F(ScenarioCli, TheLoaderErrorOfABrokenFileIsPassedOn) {
  std::ofstream(file_, std::ios::trunc) << R"({"character": {"model": "t.glb"}, "cameras": [], "objects": []})";
  const std::string before = read_bytes(file_);
  for (const std::string& args : {"list " + file_, "validate " + file_, "set " + file_ + " a --at 1,1,1",
                                 "add " + file_ + " --name a --shape box"}) {
    auto result = deixis(args);
    EXPECT_EQ(result.exit_code, 1) << args << "\n" << result.output;
    EXPECT_NE(result.output.find("room.json: /cameras: expected a non-empty list"), std::string::npos) << result.output;
  }
  EXPECT_EQ(read_bytes(file_), before);
  auto usage = deixis("list");
  EXPECT_EQ(usage.exit_code, 2) << usage.output;
}

}  // namespace
}  // namespace dx

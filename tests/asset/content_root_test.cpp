// Paths inside content files stay inside their content folder: relative, no way out through
// '..' or a link, and the marker file widens the folder to the one that holds it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "deixis/asset/content_root.hpp"
#include "deixis/asset/scenario.hpp"

namespace {

namespace fs = std::filesystem;

// tmp/<unique>/content/{scenarios/room.json, characters/a.glb}, and a secret beside content/.
struct ContentTree {
  fs::path top, content, scenario;
  ContentTree() {
    std::string pattern = (fs::temp_directory_path() / "deixis_content_root_XXXXXX").string();
    top = ::mkdtemp(pattern.data());
    content = top / "content";
    fs::create_directories(content / "scenarios");
    fs::create_directories(content / "characters");
    scenario = content / "scenarios" / "room.json";
    std::ofstream(scenario) << "{}";
    std::ofstream(content / "characters" / "a.glb") << "glb";
    std::ofstream(top / "secret.glb") << "secret";
  }
  ~ContentTree() {
    std::error_code ignored;
    fs::remove_all(top, ignored);
  }
  void mark() { std::ofstream(content / dx::kContentRootMarker) << "marker"; }
};

TEST(ContentRoot, WithoutAMarkerTheScenariosOwnFolder) {
  ContentTree tree;
  EXPECT_EQ(dx::content_root_of(tree.scenario.string()), fs::canonical(tree.content / "scenarios").string());
  EXPECT_TRUE(dx::check_content_path(tree.scenario.string(), "/objects/0/mesh", "props/pump.glb"));
  const dx::Status out = dx::check_content_path(tree.scenario.string(), "/character/model", "../characters/a.glb");
  ASSERT_FALSE(out);
  EXPECT_NE(out.message().find("/character/model"), std::string::npos) << out.message();
  EXPECT_NE(out.message().find("leaves the content folder"), std::string::npos) << out.message();
}

TEST(ContentRoot, TheMarkerWidensTheFolderButNotBeyondIt) {
  ContentTree tree;
  tree.mark();
  EXPECT_EQ(dx::content_root_of(tree.scenario.string()), fs::canonical(tree.content).string());
  EXPECT_TRUE(dx::check_content_path(tree.scenario.string(), "/character/model", "../characters/a.glb"));
  EXPECT_FALSE(dx::check_content_path(tree.scenario.string(), "/character/model", "../../secret.glb"));
  EXPECT_FALSE(dx::check_content_path(tree.scenario.string(), "/character/model", "../characters/../../secret.glb"));
}

TEST(ContentRoot, AnAbsolutePathCountsWhereItLeads) {
  ContentTree tree;
  tree.mark();
  const std::string inside = (tree.content / "characters" / "a.glb").string();
  EXPECT_TRUE(dx::check_content_path(tree.scenario.string(), "/character/model", inside));
  const std::string outside = (tree.top / "secret.glb").string();
  const dx::Status status = dx::check_content_path(tree.scenario.string(), "/character/model", outside);
  ASSERT_FALSE(status);
  EXPECT_NE(status.message().find("leaves the content folder"), std::string::npos) << status.message();
  EXPECT_FALSE(dx::check_content_path(tree.scenario.string(), "/character/model", "/etc/passwd"));
}

TEST(ContentRoot, ALinkOutOfTheFolderIsRefused) {
  ContentTree tree;
  tree.mark();
  fs::create_symlink(tree.top / "secret.glb", tree.content / "characters" / "link.glb");
  EXPECT_FALSE(dx::check_content_path(tree.scenario.string(), "/character/model", "../characters/link.glb"));
}

TEST(ContentRoot, DeixisOwnContentIsAllowedFromAnywhere) {
  ContentTree tree;
  const fs::path trainer = fs::canonical(std::string(DEIXIS_SOURCE_DIR) + "/content/characters/trainer.glb");
  const fs::path folder = fs::canonical(tree.scenario.parent_path());
  const std::string relative = trainer.lexically_relative(folder).generic_string();
  EXPECT_TRUE(dx::check_content_path(tree.scenario.string(), "/character/model", relative)) << relative;
  EXPECT_EQ(dx::shipped_content_root(), fs::canonical(std::string(DEIXIS_SOURCE_DIR) + "/content").string());
}

// The loader applies the rule to every path a scenario names, with its JSON path.
TEST(ContentRoot, LoadingAScenarioThatLeavesItsFolderFails) {
  ContentTree tree;
  tree.mark();
  dx::Scenario scenario;
  scenario.character.model = "../characters/a.glb";
  scenario.cameras.push_back(dx::ScenarioCamera{"default"});
  dx::ScenarioObject prop;
  prop.name = "prop";
  prop.shape = dx::ScenarioShape::kMesh;
  prop.mesh = "../../secret.glb";
  scenario.objects.push_back(prop);
  std::ofstream(tree.scenario) << dx::scenario_to_json(scenario);
  auto loaded = dx::load_scenario(tree.scenario.string());
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message.find("/objects/0/mesh: '../../secret.glb' leaves the content folder"), std::string::npos)
      << loaded.error().message;

  scenario.objects[0].mesh = "../characters/a.glb";
  std::ofstream(tree.scenario) << dx::scenario_to_json(scenario);
  auto fixed = dx::load_scenario(tree.scenario.string());
  EXPECT_TRUE(fixed) << fixed.error().message;
}

TEST(ContentRoot, TheShippedContentFolderIsMarked) {
  const std::string scenario = std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json";
  EXPECT_EQ(dx::content_root_of(scenario), fs::canonical(std::string(DEIXIS_SOURCE_DIR) + "/content").string());
}

}  // namespace

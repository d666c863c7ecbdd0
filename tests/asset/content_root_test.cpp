// Paths inside content files stay inside their content folder: relative, no way out through
// '..' or a link, and the marker file widens the folder to the one that holds it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "deixis/asset/content_root.hpp"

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

TEST(ContentRoot, AbsolutePathsAreRefused) {
  ContentTree tree;
  tree.mark();
  const std::string inside = (tree.content / "characters" / "a.glb").string();
  const dx::Status status = dx::check_content_path(tree.scenario.string(), "/character/model", inside);
  ASSERT_FALSE(status);
  EXPECT_NE(status.message().find("absolute"), std::string::npos) << status.message();
}

TEST(ContentRoot, ALinkOutOfTheFolderIsRefused) {
  ContentTree tree;
  tree.mark();
  fs::create_symlink(tree.top / "secret.glb", tree.content / "characters" / "link.glb");
  EXPECT_FALSE(dx::check_content_path(tree.scenario.string(), "/character/model", "../characters/link.glb"));
}

TEST(ContentRoot, TheShippedContentFolderIsMarked) {
  const std::string scenario = std::string(DEIXIS_SOURCE_DIR) + "/content/scenarios/default.json";
  EXPECT_EQ(dx::content_root_of(scenario), fs::canonical(std::string(DEIXIS_SOURCE_DIR) + "/content").string());
}

}  // namespace

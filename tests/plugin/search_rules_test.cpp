// Where plugins may come from: only the configured search path (never the current folder, no
// relative DEIXIS_PLUGIN_PATH entries), always by absolute path, and never a file that anyone
// on the machine could have replaced.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deixis/plugin/plugin_host.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kGoodPlugin = std::string(DEIXIS_PLUGIN_FIXTURE_DIR) + "/fixture_good_animation.so";

struct CollectingHost {
  std::vector<std::string> lines;
  dx::PluginHost host;
  explicit CollectingHost(dx::PluginHostOptions options) : host(with_collector(std::move(options))) {}
  dx::PluginHostOptions with_collector(dx::PluginHostOptions options) {
    options.on_error = [this](const std::string& line) { lines.push_back(line); };
    return options;
  }
  bool warned(const std::string& part) const {
    for (const auto& line : lines) {
      if (line.find(part) != std::string::npos) return true;
    }
    return false;
  }
};

// A private folder (mode 0700) holding a copy of the good fixture plugin.
struct PluginCopy {
  fs::path folder;
  fs::path file;
  PluginCopy() {
    std::string pattern = (fs::temp_directory_path() / "deixis_search_rules_XXXXXX").string();
    folder = ::mkdtemp(pattern.data());
    file = folder / "fixture_good_animation.so";
    fs::copy_file(kGoodPlugin, file);
    fs::permissions(file, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  }
  ~PluginCopy() {
    std::error_code ignored;
    fs::remove_all(folder, ignored);
  }
};

struct ScopedEnv {
  explicit ScopedEnv(const char* value) { setenv("DEIXIS_PLUGIN_PATH", value, 1); }
  ~ScopedEnv() { unsetenv("DEIXIS_PLUGIN_PATH"); }
};

TEST(PluginSearchRules, RelativeEnvironmentEntriesAreIgnoredWithAWarning) {
  ScopedEnv env("/abs/one:plugins:../elsewhere:./here:/abs/two");
  dx::PluginHostOptions options = dx::PluginHostOptions::from("/opt/deixis/bin", {});
  CollectingHost test(options);
  EXPECT_EQ(test.host.search_paths(),
            (std::vector<std::string>{"/abs/one", "/abs/two", "/opt/deixis/bin/plugins"}));
  EXPECT_EQ(test.host.ignored_environment_entries(),
            (std::vector<std::string>{"plugins", "../elsewhere", "./here"}));
  (void)test.host.load_all();
  EXPECT_TRUE(test.warned("plugin path ../elsewhere (DEIXIS_PLUGIN_PATH): ignored, not an absolute folder"))
      << (test.lines.empty() ? "no warning" : test.lines[0]);
}

TEST(PluginSearchRules, NeverTheCurrentFolder) {
  dx::PluginHostOptions options;
  options.use_environment = false;
  options.executable_dir = "";  // unknown, e.g. /proc/self/exe unreadable
  CollectingHost test(options);
  EXPECT_TRUE(test.host.search_paths().empty());

  // Even when the current folder holds a plugins/ folder with a loadable plugin.
  PluginCopy copy;
  fs::create_directory(copy.folder / "plugins");
  fs::copy_file(copy.file, copy.folder / "plugins" / "fixture_good_animation.so");
  const fs::path previous = fs::current_path();
  fs::current_path(copy.folder);
  (void)test.host.load_all();
  fs::current_path(previous);
  EXPECT_EQ(test.host.find_operation("fixture.scale"), nullptr) << "a plugin was loaded from ./plugins";
}

TEST(PluginSearchRules, ARelativeFileIsLoadedByItsAbsolutePath) {
  PluginCopy copy;
  const fs::path previous = fs::current_path();
  fs::current_path(copy.folder);
  dx::PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  CollectingHost test(options);
  const dx::PluginRecord& record = test.host.load("fixture_good_animation.so");
  fs::current_path(previous);
  EXPECT_EQ(record.status, dx::PluginStatus::Ok) << record.reason;
  EXPECT_TRUE(fs::path(record.path).is_absolute()) << record.path;
  EXPECT_EQ(fs::path(record.path), fs::canonical(copy.file));
}

dx::PluginRecord load_copy(const fs::path& file, std::vector<std::string>* lines) {
  dx::PluginHostOptions options;
  options.use_environment = false;
  options.use_default_dir = false;
  CollectingHost test(options);
  dx::PluginRecord record = test.host.load(file.string());
  *lines = test.lines;
  return record;
}

TEST(PluginSearchRules, AWorldWritableFileIsRefused) {
  PluginCopy copy;
  fs::permissions(copy.file, fs::perms::others_write, fs::perm_options::add);
  std::vector<std::string> lines;
  const dx::PluginRecord refused = load_copy(copy.file, &lines);
  EXPECT_EQ(refused.status, dx::PluginStatus::Failed);
  EXPECT_NE(refused.reason.find("world-writable"), std::string::npos) << refused.reason;
  ASSERT_EQ(lines.size(), 1u) << "one warning line";
  EXPECT_NE(lines[0].find(copy.file.string()), std::string::npos) << lines[0];

  fs::permissions(copy.file, fs::perms::others_write, fs::perm_options::remove);
  EXPECT_EQ(load_copy(copy.file, &lines).status, dx::PluginStatus::Ok) << "the same file, no longer writable";
}

TEST(PluginSearchRules, AWorldWritableFolderIsRefusedUnlessSticky) {
  PluginCopy copy;
  fs::permissions(copy.folder, fs::perms::others_all, fs::perm_options::add);
  std::vector<std::string> lines;
  const dx::PluginRecord refused = load_copy(copy.file, &lines);
  EXPECT_EQ(refused.status, dx::PluginStatus::Failed);
  EXPECT_NE(refused.reason.find("folder is world-writable"), std::string::npos) << refused.reason;

  // Like /tmp: with the sticky bit only the owner may replace the file.
  fs::permissions(copy.folder, fs::perms::sticky_bit, fs::perm_options::add);
  EXPECT_EQ(load_copy(copy.file, &lines).status, dx::PluginStatus::Ok);
  fs::permissions(copy.folder, fs::perms::others_all | fs::perms::sticky_bit, fs::perm_options::remove);
}

}  // namespace

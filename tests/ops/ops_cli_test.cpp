// The deixis binary and the plugin operations, run as a user would.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include "support/command.hpp"

namespace {

namespace fs = std::filesystem;

using dx::test::CommandResult;
using dx::test::run_command;

const fs::path kDeixis = fs::path(DEIXIS_BIN_DIR) / "deixis";

// The deixis binary in a folder of its own, so its built-in plugin folder (<dir>/plugins) is
// empty: a hard link (the executable's folder is the link's), a copy when linking fails. One
// folder per test: ctest runs the tests at once, and each replaces its link before running it.
fs::path lone_deixis() {
  const fs::path dir = fs::path(DEIXIS_TEST_BINARY_DIR) /
                       (std::string("ops_lone_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir / "empty");
  const fs::path lone = dir / "deixis";
  std::error_code error;
  fs::remove(lone, error);
  fs::create_hard_link(kDeixis, lone, error);
  if (error) fs::copy_file(kDeixis, lone, fs::copy_options::overwrite_existing);
  return lone;
}

std::string lone_run(const fs::path& lone, const std::string& plugin_path, const std::string& args) {
  return "env -u DEIXIS_PLUGIN_PATH " + lone.string() + " --plugin-path " + plugin_path + " " + args;
}

TEST(MissingOperation, EachCommandSaysWhichOperationAndWhereItLooked) {
  const fs::path lone = lone_deixis();
  const std::string empty = (lone.parent_path() / "empty").string();
  const std::string searched = "(searched: " + empty + ", " + (lone.parent_path() / "plugins").string() + ")";
  struct Case {
    const char* args;
    const char* command;
    const char* operation;
  };
  for (const Case& c : {Case{"point --at 0.5,1.4,2", "point", "blend.inverse"},
                        Case{"eval point --targets 3", "eval point", "blend.inverse"},
                        Case{"eval loo --db content/gestures/default.db --cluster point", "eval loo", "blend.loo"}}) {
    const CommandResult r = run_command(lone_run(lone, empty, c.args));
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output, std::string("deixis: ") + c.command + " needs the operation '" + c.operation +
                            "'; no plugin on the search path provides it " + searched + "\n")
        << c.args;
  }
}

TEST(MissingOperation, BlendInverseWithoutTheIkPluginNamesIkArm) {
  const fs::path plugin = fs::path(DEIXIS_PLUGIN_DIR) / "inverse_blending.so";
  if (!fs::exists(plugin)) GTEST_SKIP() << "plugins not built (" << plugin << ")";
  const fs::path lone = lone_deixis();
  // Only blend.inverse: the arm IK is ik.arm (plugin ik) for the default as for --ik limits.
  const CommandResult plain = run_command(lone_run(lone, plugin.string(), "point --at -0.5,1.4,2 --arm right"));
  EXPECT_EQ(plain.exit_code, 1) << plain.output;
  EXPECT_NE(plain.output.find("blend.inverse needs the operation 'ik.arm'"), std::string::npos) << plain.output;
  const CommandResult r = run_command(lone_run(lone, plugin.string(), "point --at -0.5,1.4,2 --arm right --ik limits"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("needs the operation 'ik.arm'"), std::string::npos) << r.output;
  // The left arm mirrors the right-handed cluster: motion.mirror.
  const CommandResult m = run_command(lone_run(lone, plugin.string(), "point --at 0.5,1.4,2 --arm left"));
  EXPECT_EQ(m.exit_code, 1) << m.output;
  EXPECT_NE(m.output.find("point needs the operation 'motion.mirror'"), std::string::npos) << m.output;
}

// Names the plugins use for their internals (plugins/inverse_blending: dx::blend::; plugins/ik:
// ArmIkJob, ArmLimits, extract_swivel, apply_arm_ik, measure_arm_limits; plugins/mirror:
// mirror_motion(s), pair_joints, JointPairing, MirrorOptions, check_mirror_symmetry).
const std::regex kPluginSymbols(
    R"((^|[^:\w])dx::(blend::|ArmIkJob|ArmIkOutput|ArmLimits|extract_swivel|apply_arm_ik|measure_arm_limits|mirror_motion|pair_joints|JointPairing|MirrorOptions|check_mirror_symmetry))");

TEST(NoPluginCode, NmFindsNoPluginSymbolInTheDeixisBinary) {
  const CommandResult nm = run_command("nm -C " + kDeixis.string());
  ASSERT_EQ(nm.exit_code, 0) << "nm -C " << kDeixis << " failed: " << nm.output.substr(0, 500);
  // The check can see names: the host-side clients are there.
  ASSERT_NE(nm.output.find("dx::ops::BlendClient::solve"), std::string::npos) << "nm output has no dx::ops symbols";
  std::istringstream lines(nm.output);
  std::string line, found;
  int count = 0;
  while (std::getline(lines, line))
    if (std::regex_search(line, kPluginSymbols) && ++count <= 5) found += line + "\n";
  EXPECT_EQ(count, 0) << "plugin symbols in " << kDeixis << ":\n" << found;
}

TEST(NoPluginCode, ThePatternWouldCatchPluginSymbols) {
  EXPECT_TRUE(std::regex_search("0000 T dx::blend::solve(dx::blend::PreparedCluster const&)", kPluginSymbols));
  EXPECT_TRUE(std::regex_search("0000 T dx::ArmIkJob::Run() const", kPluginSymbols));
  EXPECT_TRUE(std::regex_search("0000 T dx::mirror_motions(dx::Skeleton const&)", kPluginSymbols));
  EXPECT_FALSE(std::regex_search("0000 T dx::ops::mirror_motions(dx::PluginHost const&)", kPluginSymbols));
}

}  // namespace

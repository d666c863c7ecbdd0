#pragma once
// Running shell command lines from tests (the deixis binary, as a user would) and naming
// scratch files for them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace dx::test {

struct CommandResult {
  int exit_code = -1;  // the command's exit status; -1 when it could not be started or did not exit
  std::string output;  // what it wrote (see run_command and run_shell for which streams)
};

// Runs `command_line` through /bin/sh (popen) exactly as given and captures its stdout only;
// stderr goes wherever the command line sends it (the test's own stderr when it does not say).
inline CommandResult run_shell(const std::string& command_line) {
  CommandResult result;
  FILE* pipe = popen(command_line.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// Runs `command` through /bin/sh and captures its stdout and stderr together (" 2>&1" is
// appended), with its exit status.
inline CommandResult run_command(const std::string& command) { return run_shell(command + " 2>&1"); }

// Runs `deixis <args>` (the built binary in DEIXIS_BIN_DIR) with DEIXIS_PLUGIN_PATH cleared, so
// only the arguments decide which plugin folders it searches; captures stdout, and stderr too
// when `merge_stderr` (else stderr is discarded).
inline CommandResult run_deixis(const std::string& args, bool merge_stderr = false) {
  return run_shell(std::string("env -u DEIXIS_PLUGIN_PATH ") + DEIXIS_BIN_DIR "/deixis " + args +
                   (merge_stderr ? " 2>&1" : " 2>/dev/null"));
}

// A path in the system temporary folder: <temp>/<prefix><name>. Each test file passes its own
// prefix ("deixis_run_cli_test_") so parallel test executables do not share files. Nothing is
// created or removed.
inline std::filesystem::path temp_path(const std::string& prefix, const std::string& name) {
  return std::filesystem::temp_directory_path() / (prefix + name);
}

// temp_path with the running test's name too: <temp>/<prefix><Test>_<name>, for helpers that
// several tests of a file call with the same name (ctest runs those tests at once).
inline std::filesystem::path test_temp_path(const std::string& prefix, const std::string& name) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  return temp_path(prefix, (test != nullptr ? std::string(test->name()) + "_" : std::string()) + name);
}

}  // namespace dx::test

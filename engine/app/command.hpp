#pragma once
// Subcommands of the `deixis` executable register themselves: each file in commands/
// defines a setup function and registers it with DEIXIS_COMMAND. Exit codes: 0 ok,
// 1 failed, 2 bad usage (CLI11 parse errors and kExitUsage).
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace dx::app {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

// Options every command can read, set by global flags.
struct GlobalOptions {
  std::vector<std::string> plugin_paths;  // --plugin-path, extra plugin folders
  std::string log_level = "warn";
};

struct AppContext {
  GlobalOptions options;
  int exit_code = kExitOk;
  std::string executable_dir;  // folder of the running deixis binary
};

// A command's setup adds its CLI11 subcommand to `root` and sets its callback. Callbacks
// store their exit code in context.exit_code. Exceptions escaping a callback are reported
// as failures (exit 1) by main.
using CommandSetup = std::function<void(CLI::App& root, AppContext& context)>;

struct CommandRegistration {
  const char* name;
  CommandSetup setup;
};
std::vector<CommandRegistration>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(const char* name, CommandSetup setup) {
    command_registry().push_back({name, std::move(setup)});
  }
};

#define DEIXIS_COMMAND(id, setup_fn) \
  static ::dx::app::CommandRegistrar deixis_command_##id##_registrar(#id, setup_fn)

// Resolves a content path such as "content/scenarios/default.json": as given when it exists
// relative to the working directory, else relative to the source tree the binary was built
// from, else unchanged (so the error names the path the user gave).
std::string resolve_content_path(const std::string& path);

// Prints an error line "deixis: <message>" to stderr.
void print_error(const std::string& message);

}  // namespace dx::app

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <spdlog/spdlog.h>

#include "deixis/app/command.hpp"

namespace dx::app {

std::vector<CommandRegistration>& command_registry() {
  static std::vector<CommandRegistration> registry;
  return registry;
}

std::string resolve_content_path(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path)) return path;
  const fs::path in_source = fs::path(DEIXIS_SOURCE_DIR) / path;
  if (fs::exists(in_source)) return in_source.string();
  return path;
}

void print_error(const std::string& message) { std::fprintf(stderr, "deixis: %s\n", message.c_str()); }

static std::string executable_dir() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::string(".") : self.parent_path().string();
}

}  // namespace dx::app

int main(int argc, char** argv) {
  using namespace dx::app;
  // lavapipe allocates and frees large vertex buffers on every draw. With glibc's default
  // thresholds each is a fresh mmap that page-faults again, which cost more than the drawing
  // itself (4x on the trainer); keep such blocks in the heap instead.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  AppContext context;
  context.executable_dir = executable_dir();

  CLI::App root{"Deixis: virtual trainers that point at things, with demonstrated gestures."};
  root.name("deixis");
  root.set_version_flag("--version", std::string(DEIXIS_VERSION));
  root.require_subcommand(1);
  root.fallthrough();  // global options (--plugin-path, --log-level) also work after the subcommand
  root.add_option("--plugin-path", context.options.plugin_paths,
                  "Extra folder to search for plugins (also DEIXIS_PLUGIN_PATH, colon-separated)");
  root.add_option("--log-level", context.options.log_level, "debug, info, warn or error")
      ->capture_default_str();
  root.parse_complete_callback([&] {
    spdlog::set_level(spdlog::level::from_str(context.options.log_level));
  });

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return std::string_view(a.name) < b.name; });
  for (auto& command : registry) command.setup(root, context);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = root.exit(error);
    return code == 0 ? kExitOk : kExitUsage;
  } catch (const std::exception& error) {
    print_error(error.what());
    return kExitFailed;
  }
  return context.exit_code;
}

#include "deixis/ops/operation.hpp"

#include <filesystem>

#include <spdlog/spdlog.h>

namespace dx::ops {

std::unique_ptr<PluginHost> open_plugins(const std::string& executable_dir, const std::vector<std::string>& extra_paths) {
  auto host = std::make_unique<PluginHost>(PluginHostOptions::from(executable_dir, extra_paths));
  if (Status s = host->load_all(); !s) spdlog::warn("plugins: {}", s.message());
  return host;
}

std::string current_executable_dir() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::string() : self.parent_path().string();
}

Result<const dx_operation_desc*> require_operation(const PluginHost& host, std::string_view command, std::string_view name) {
  if (const dx_operation_desc* op = host.find_operation(name)) return op;
  std::string searched;
  for (const std::string& path : host.search_paths()) searched += (searched.empty() ? "" : ", ") + path;
  return make_error("{} needs the operation '{}'; no plugin on the search path provides it (searched: {})", command, name,
                    searched.empty() ? "nothing" : searched);
}

Status invoke(const PluginHost& host, std::string_view command, std::string_view name, const void* args, void* results) {
  if (auto op = require_operation(host, command, name); !op) return op.error();
  return host.invoke(name, args, results);
}

}  // namespace dx::ops

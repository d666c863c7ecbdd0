#pragma once
// Finding the operations a command needs, with one clear error when no plugin provides one:
//   auto host = dx::ops::open_plugins(context.executable_dir, context.options.plugin_paths);
//   if (auto op = dx::ops::require_operation(*host, "point", "blend.inverse"); !op) fail(op.error());
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/core/error.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::ops {

// A host with every plugin of the search path loaded. A folder that cannot be read is a
// warning (the missing-operation error lists what was searched).
std::unique_ptr<PluginHost> open_plugins(const std::string& executable_dir, const std::vector<std::string>& extra_paths);

// The folder of the running executable (/proc/self/exe), "" when unknown.
std::string current_executable_dir();

// The operation, or the error "<command> needs the operation '<name>'; no plugin on the
// search path provides it (searched: <path>, <path>)".
Result<const dx_operation_desc*> require_operation(const PluginHost& host, std::string_view command, std::string_view name);

// require_operation, then PluginHost::invoke.
Status invoke(const PluginHost& host, std::string_view command, std::string_view name, const void* args, void* results);

}  // namespace dx::ops

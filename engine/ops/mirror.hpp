#pragma once
// Mirroring through the operation "motion.mirror" (plugins/mirror, docs/mirroring.md).
#include <span>
#include <string_view>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::ops {

// Every motion mirrored to the other side (method DX_MIRROR_AUTO). `command` names the caller
// in the error when no plugin provides motion.mirror.
Result<std::vector<Motion>> mirror_motions(const PluginHost& host, std::string_view command, const Skeleton& skeleton,
                                           std::span<const Motion> motions);

}  // namespace dx::ops

#include "deixis/ops/mirror.hpp"

#include "deixis/ops/operation.hpp"
#include "deixis/ops/views.hpp"

namespace dx::ops {

Result<std::vector<Motion>> mirror_motions(const PluginHost& host, std::string_view command, const Skeleton& skeleton,
                                           std::span<const Motion> motions) {
  if (auto op = require_operation(host, command, "motion.mirror"); !op) return op.error();
  const SkeletonData skeleton_data(skeleton);
  std::vector<Motion> out;
  for (const Motion& motion : motions) {
    const MotionData data(motion);
    MotionBuffer buffer(motion.frame_count(), skeleton.size());
    dx_mirror_args args{};
    args.struct_size = sizeof(args);
    args.skeleton = skeleton_data.view();
    args.motion = data.view();
    args.method = DX_MIRROR_AUTO;
    dx_mirror_result result{};
    result.struct_size = sizeof(result);
    result.out = &buffer.buffer();
    if (Status s = host.invoke("motion.mirror", &args, &result); !s) return s.error();
    out.push_back(buffer.to_motion(motion.name + "_mirror"));
  }
  return out;
}

}  // namespace dx::ops

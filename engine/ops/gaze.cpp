#include "deixis/ops/gaze.hpp"

#include <algorithm>

#include "deixis/ops/operation.hpp"
#include "deixis/ops/views.hpp"

namespace dx::ops {

Result<LookOutcome> look_at_point(const PluginHost& host, std::string_view command, const Skeleton& skeleton,
                                  const Pose& pose, const LookRequest& request) {
  if (auto op = require_operation(host, command, "gaze.look"); !op) return op.error();
  Motion standing;  // the pose as a one-frame motion (the ABI's view of a pose)
  standing.frame_rate = request.frame_rate;
  standing.resize(1, skeleton.size());
  standing.root_translations[0] = pose.root_translation;
  std::copy(pose.local_rotations.begin(), pose.local_rotations.end(), standing.frame_rotations(0).begin());
  const SkeletonData skeleton_data(skeleton);
  const MotionData pose_data(standing);
  MotionBuffer buffer(request.frames, skeleton.size());
  dx_gaze_look_args args{};
  args.struct_size = sizeof(args);
  args.skeleton = skeleton_data.view();
  args.pose = pose_data.view();
  args.point = to_dx(request.point);
  args.head = request.head;
  args.frame_count = uint32_t(request.frames);
  args.frame_rate = request.frame_rate;
  args.fade_s = request.fade_s;
  dx_gaze_look_results results{};
  results.struct_size = sizeof(results);
  results.motion = buffer.buffer();
  if (Status s = host.invoke("gaze.look", &args, &results); !s) return s.error();
  buffer.buffer() = results.motion;  // frame_count and frame_rate as written
  LookOutcome outcome;
  outcome.motion = buffer.to_motion("look_at_point");
  outcome.error_deg = results.error_deg;
  outcome.limited = results.limited != 0;
  outcome.correction_deg = results.correction_deg;
  return outcome;
}

}  // namespace dx::ops

#pragma once
// Looking at a point while standing, through the operation "gaze.look" (plugins/inverse_blending;
// a training sequence's look_at_camera step): the plugin turns the head, neck and eyes, the
// host only marshals the pose and reads the motion back.
#include <string_view>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/plugin/plugin_host.hpp"

namespace dx::ops {

struct LookRequest {
  glm::vec3 point{0.0f};   // model space, skeleton units
  size_t frames = 1;       // of the result
  float frame_rate = 30.0f;
  float fade_s = -1.0f;    // each way; < 0: the plugin's default
  int head = -1;           // -1: found by the plugin from the joint names
};

struct LookOutcome {
  Motion motion;           // `frames` frames: the pose, the gaze faded in, held, faded out
  float error_deg = 0.0f;  // head forward to the point while held
  bool limited = false;    // the neck's limits stopped the head short
  float correction_deg = 0.0f;
};

// `command` names the caller in the error when no plugin provides gaze.look.
Result<LookOutcome> look_at_point(const PluginHost& host, std::string_view command, const Skeleton& skeleton,
                                  const Pose& pose, const LookRequest& request);

}  // namespace dx::ops

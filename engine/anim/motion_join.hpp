#pragma once
// Joining separate captures into one continuous stream, as a performer would play them in one
// session: each clip is framed by a hold of its own first pose (before) and last pose (after),
// the rest-like poses a capture starts and ends in, and consecutive clips are linked by a
// smooth transition from one clip's last pose to the next one's first (shortest-path slerp of
// every joint and a linear root move, both eased by a minimum-jerk profile, so the speed is
// zero at both ends and the transition makes no jolt).
//
//   stream = [hold first_0][clip_0][hold last_0] [transition] [hold first_1][clip_1][hold last_1] ...
//
// The demonstration tests (tests/demo) make their stream this way; `deixis convert --join`
// writes it as a BVH.
#include <span>
#include <string>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"

namespace dx {

struct MotionJoinOptions {
  double rest_s = 1.0;        // hold of the first pose before each clip and of the last pose after it
  double transition_s = 1.0;  // blend between one clip's last pose and the next clip's first pose
  float frame_rate = 0.0f;    // of the stream; 0: the first clip's rate
  // Each clip's root starts where the previous clip's root ended, on the floor (x and z; the
  // height stays the clip's), so the performer does not jump back between captures.
  bool continue_root = true;
};

// Where one clip plays in the stream (seconds of the joined motion).
struct JoinedClip {
  std::string name;
  double start_s = 0.0;  // the clip's first frame
  double end_s = 0.0;    // its last frame
};

struct JoinedMotion {
  Motion motion;                  // named "joined"
  std::vector<JoinedClip> clips;  // in order
};

// Every clip must be valid on `skeleton`. Hold and transition durations are rounded to whole
// frames of the stream so each clip starts on a frame (at the clips' own rate the clips are
// copied exactly). Errors name the clip or the option.
Result<JoinedMotion> join_motions(const Skeleton& skeleton, std::span<const Motion> clips,
                                  const MotionJoinOptions& options = {});

// The pose between `from` (u = 0) and `to` (u = 1) on the minimum-jerk profile.
Pose eased_blend(const Pose& from, const Pose& to, double u);

}  // namespace dx

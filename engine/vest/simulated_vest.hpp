#pragma once
// A simulated vest: what sensors strapped on a performer would read while the performer plays
// a motion. The ground truth for the vest pipeline (sim_device motion=FILE, deixis eval vest).
//
// Per site i (joint j, frame preset P_i) at stream time t:
//   reading_i(t) = from_character(P_i, N_i(t) * B_i(t) * H * G_j(t - latency) * M_i)
//   G_j   the joint's model rotation: FK of the timeline's pose on the motion's own skeleton
//   H     the performer's heading, a rotation of heading_deg about +Y
//   M_i   a fixed mounting rotation of mount_deg about a per-sensor random axis
//   B_i   gyro bias drift: a rotation of bias_deg_per_s * t about a per-sensor random axis
//   N_i   white noise: a rotation vector with independent normal components of sigma
//         noise_deg / sqrt(3) each, so the noise angle has an RMS of noise_deg
// Timeline: the rest pose (T-pose) for tpose_s, then each extra pose of `poses` for pose_s,
// then the motion's first frame for settle_s, then the motion, looped or holding its last
// frame. Everything random is a pure function of (seed, site, frame): a stream is the same for
// a seed however it is read.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/core/math.hpp"
#include "deixis/vest/mapping.hpp"
#include "deixis/vest/vest_file.hpp"

namespace dx::vest {

struct SimulatedVestOptions {
  double noise_deg = 0.0;        // RMS angle of the white noise per sample
  double bias_deg_per_s = 0.0;   // drift rate per sensor
  double mount_deg = 0.0;        // mounting error per sensor
  double heading_deg = 0.0;      // the performer's facing, about +Y
  double latency_ms = 0.0;       // readings show the pose this long ago
  double rate_hz = 120.0;
  uint64_t seed = 1;
  double tpose_s = 2.0;                 // rest pose first, for calibration
  std::vector<std::string> extra_poses; // after the T-pose: "arms_down"
  double pose_s = 2.0;                  // duration of each extra pose
  double settle_s = 0.0;                // then the motion's first frame held this long (rest before a demonstration)
  bool loop = false;                    // after the motion: loop it (true) or hold its last frame
};

// The phase of the timeline at a time.
enum class SimPhase { TPose, ExtraPose, Motion };

struct SimulatedFrame {
  double time_s = 0;
  SimPhase phase = SimPhase::TPose;
  int pose_index = -1;                   // into extra_poses during ExtraPose
  std::vector<glm::quat> readings;       // per site, in the site's frame preset
  std::vector<glm::quat> truth_model;    // per site: the joint's true model rotation G_j(t), no heading
};

// The vest used when none is given: the paper's five sites (content/vests/paper.json) in y_up.
VestFile default_sim_vest();

class SimulatedVest {
 public:
  // Errors name the motion, a site whose role the skeleton lacks, or an unknown pose.
  static Result<SimulatedVest> create(Skeleton skeleton, Motion motion, const VestFile& vest,
                                      const SimulatedVestOptions& options);
  // Loads a .bvh, .glb or .gltf (its first animation).
  static Result<SimulatedVest> load(const std::string& motion_path, const VestFile& vest,
                                    const SimulatedVestOptions& options);

  SimulatedFrame frame(uint64_t index) const { return sample(double(index) / options_.rate_hz, index); }
  // At stream time t; `index` keys the noise draws (the frame number).
  SimulatedFrame sample(double t, uint64_t index) const;
  double motion_start_s() const;                          // when the motion begins (after settling)
  double poses_end_s() const;                             // end of the calibration poses
  double duration_s() const;                              // end of the motion's first pass
  uint64_t frame_count() const;                           // frames up to duration_s, inclusive
  // The local pose of the character at stream time t (no heading, no latency).
  std::vector<glm::quat> local_pose(double t, glm::vec3* root_translation = nullptr) const;
  // Glove flexion in [0, 1] per finger joint of the right hand (thumb, index, middle, ring,
  // little; proximal, intermediate, distal), when the skeleton has finger joints.
  bool has_fingers() const { return !finger_joints_.empty(); }
  std::vector<float> glove(double t) const;

  const Skeleton& skeleton() const { return skeleton_; }
  const Motion& motion() const { return motion_; }
  const VestFile& vest() const { return vest_; }
  const std::vector<SiteBinding>& sites() const { return sites_; }
  const std::vector<glm::quat>& rest_model() const { return rest_model_; }
  const SimulatedVestOptions& options() const { return options_; }
  const std::vector<glm::quat>& mounting() const { return mounting_; }

 private:
  Skeleton skeleton_;
  Motion motion_;
  VestFile vest_;
  SimulatedVestOptions options_;
  std::vector<SiteBinding> sites_;
  std::vector<glm::quat> rest_model_;
  std::vector<std::vector<glm::quat>> extra_pose_locals_;  // per extra pose
  std::vector<glm::quat> mounting_;
  std::vector<glm::vec3> drift_axis_;
  std::vector<int> finger_joints_;  // -1 where a finger joint is missing
};

// Parses the simulated vest's keys from "key=value ..." (the sim_device keys that shape the
// readings: noise_deg bias_deg_per_s mount_deg heading_deg latency_ms rate seed tpose_s poses
// loop); an unknown key or a bad value is an error naming it.
Status parse_sim_option(std::string_view key, std::string_view value, SimulatedVestOptions& options);
Result<SimulatedVestOptions> parse_sim_options(std::string_view text);

// Averaged readings over [from_s, to_s) of the stream (mean_readings() of its frames): what a
// calibration holding still reads.
std::vector<SiteReading> averaged_readings(const SimulatedVest& sim, double from_s, double to_s);

}  // namespace dx::vest

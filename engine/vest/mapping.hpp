#pragma once
// The vest drives a humanoid: T-pose calibration, heading and mounting resets, and the
// mapping of sensor readings onto joint rotations. Each is a small job with documented
// inputs and outputs, Validate() and Run() (ozz-animation style); spans are not owned.
//
// Per site i (joint j, sensor frame preset P_i), with c = to_character(P_i, reading):
//   calibration (performer in T-pose):  ref_i = c_i
//   world delta since calibration:      d_i = c_i * ref_i^-1          (the paper's q_Zup, in character axes)
//   performer heading at calibration:   H   (a rotation about +Y; identity when facing North)
//   joint global rotation:              G_j = H^-1 * d_i * H * rest_model_j
//   joint local rotation:               L_j = G_parent^-1 * G_j        (parents first, from FK)
// The sensor's mounting on the limb cancels in d_i. Derivations and figures: docs/vest.md.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"
#include "deixis/core/math.hpp"
#include "deixis/vest/frame_preset.hpp"
#include "deixis/vest/vest_file.hpp"

namespace dx::vest {

// A vest site bound to a joint of one character.
struct SiteBinding {
  std::string site;
  int joint = -1;
  FramePreset frame;
};

// What one site's sensor reads now, in its own frame.
struct SiteReading {
  glm::quat sensor{1, 0, 0, 0};
  bool valid = false;
};

struct Calibration {
  std::vector<glm::quat> reference;  // per site, ref_i in character axes
  glm::quat heading{1, 0, 0, 0};     // H: the performer's facing at calibration
  int heading_site = -1;             // index into the sites; -1 for North
  HeadingMode mode = HeadingMode::North;
  bool calibrated = false;
  bool mounting = false;              // refined by MountingCalibrationJob
};

// Binds every site of `vest` to the joint of its role. Errors name the site and the role the
// skeleton lacks, or a frame preset that does not exist.
Result<std::vector<SiteBinding>> bind_vest(const VestFile& vest, const Skeleton& skeleton,
                                          std::span<const std::string> channel_frames);

// Each site's reading while the performer holds a pose, from several samples of the hold
// (samples[k][i]: site i at sample k): per site the chordal mean (blend_rotations, equal
// weights) of its valid samples; invalid where a site has none. Calibrating on this rather
// than on one sample keeps the sensors' noise out of the references: one sample's noise would
// stay in every mapped frame as a constant offset (docs/vest.md, "Calibrating"). Used by the
// runtime's countdown (its last calibration_window_s) and by averaged_readings().
std::vector<SiteReading> mean_readings(std::span<const std::vector<SiteReading>> samples);

// T-pose (the character's rest pose) calibration.
struct CalibrationJob {
  std::span<const SiteBinding> sites;
  std::span<const SiteReading> readings;  // one per site
  HeadingMode mode = HeadingMode::North;
  int heading_site = -1;                 // needed unless mode is North
  Calibration* output = nullptr;

  // Errors name the first site whose sensor is silent: nothing is half-applied.
  Status Validate() const;
  Status Run() const;
};

// The heading reset from a second, known pose (SlimeVR's mounting reset): the performer
// moves from the calibration pose into `pose`, whose rotation for each site in the
// character's frame is `expected`; the heading H is re-estimated from every site whose
// rotation axis is not vertical, so a mounting error of the heading sensor no longer tilts
// the result. A pose whose rotations are all about the vertical (arms forward from a T-pose)
// carries no heading information and is refused with that reason.
struct MountingCalibrationJob {
  std::span<const SiteBinding> sites;
  std::span<const SiteReading> readings;   // in the second pose
  std::span<const glm::quat> expected;     // per site, the pose's rotation from the calibration pose
  Calibration* calibration = nullptr;      // in: T-pose calibration; out: H refined

  Status Validate() const;
  Status Run() const;
};

// The known rotations of a named second pose, per site, from the character's rest pose:
// "arms_down" (arms hanging at the sides; from a T-pose a rotation about the forward axis).
Result<std::vector<glm::quat>> second_pose_rotations(std::string_view pose, std::span<const SiteBinding> sites,
                                                     const Skeleton& skeleton);

// Readings -> local joint rotations. Joints of sites overwrite `local_rotations`; the
// unsensed joints between a sensed site and its nearest sensed ancestor (or the skeleton's
// root) that lead to no other sensed site (hips, neck, shoulder/clavicle) take a share of the
// site's rotation since calibration (docs/vest.md), so the chain bends instead of kinking.
// Sites with invalid readings keep their joints.
struct MappingJob {
  const Skeleton* skeleton = nullptr;
  std::span<const glm::quat> rest_model;  // rest rotations in model space (FK of the rest pose)
  std::span<const SiteBinding> sites;
  std::span<const SiteReading> readings;
  const Calibration* calibration = nullptr;
  std::span<const float> chain_shares;    // per joint (chain_shares()); empty: 0.3 each
  std::span<glm::quat> local_rotations;   // in: the pose so far; out: driven joints replaced

  Status Validate() const;
  Status Run() const;
};

// Model-space rotations of a pose (parents first).
std::vector<glm::quat> model_rotations(const Skeleton& skeleton, std::span<const glm::quat> local);
// The pose the performer calibrates in, on `skeleton`: its rest pose with each upper arm and
// forearm (both sides, by humanoid role) turned to point straight out sideways, left +X and
// right -X (the characters' convention: facing +Z); the hands keep their rest relative to the
// forearm (their fingers' direction is anatomy, not pose). A T-posed performer
// then maps onto the character's T-pose, also when its rest is an A-pose; a T-pose rest (the
// trainer's) is returned as it is. Local rotations, parents first.
std::vector<glm::quat> tpose_local_rotations(const Skeleton& skeleton);
// The rotation about +Y that q's forward (+Z) points along, projected on the floor.
glm::quat yaw_of(const glm::quat& q);
// The share of its site's rotation an unsensed joint of this role takes: hips 1 (the pelvis
// turns with the lowest torso sensor), shoulder (clavicle) 0 (it stays with the chest), neck
// 0.4, any other 0.3; shares add up along a chain (at most 1), the site itself is exact.
// chain_shares() also gives 0 to the joints above the hips (containers, no body part).
float chain_share(std::string_view role);
std::vector<float> chain_shares(const Skeleton& skeleton);  // per joint, through its humanoid role

}  // namespace dx::vest

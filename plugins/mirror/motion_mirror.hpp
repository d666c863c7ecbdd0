#pragma once
// Mirroring a motion to the other side of the body (about the sagittal YZ plane: X, the
// character's left, becomes -X). Library deixis_mirror; include as "motion_mirror.hpp".
// docs/mirroring.md explains the two methods.
//
//   dx::Result<dx::Motion> right = dx::mirror_motion(skeleton, left_handed_motion, {});
//
// Left and right joints are swapped. On a skeleton whose joint frames are mirror images
// (checked: rest translations mirror), each rotation is mirrored by negating its x and w components and the root
// translation's x is negated, as in the seed paper. Otherwise the model-space rotation
// offset of every joint from its rest pose is mirrored and rebuilt on the other joint's rest
// frame; when the rest pose is not itself a mirror image (mocap rests, BVH), the reflection
// relating each joint's frame to its partner's is fitted once so its children land on the
// reflected positions. FK positions of the result are the reflected positions whenever the two
// sides have equal bones, and the twists the positions leave free follow the parents'.
#include <span>
#include <string>
#include <vector>

#include "deixis/anim/motion.hpp"
#include "deixis/anim/skeleton.hpp"
#include "deixis/core/error.hpp"

namespace dx {

// mirror[i]: the joint paired with joint i (i itself for a joint on the mid-line).
struct JointPairing {
  std::vector<int> mirror;
  size_t pair_count = 0;    // number of left/right pairs
  std::string method;       // "humanoid+names" (roles, then name patterns) or "names"
};

// Pairs joints by humanoid role first (map_humanoid: leftUpperArm <-> rightUpperArm, ...), then,
// for the joints no role covers, by name: Left<->Right, left<->right, LEFT<->RIGHT anywhere in
// the name; the side letter L<->R (l<->r) as a prefix or suffix set off by '_', '.', '-', ' ' or
// ':'; a capital L/R after a lower-case letter or digit that ends the name or a token
// ("UpperArmL", "ShoulderL_1"). Fails when the parent of a paired joint's partner is not the
// partner of its parent (naming both joints).
Result<JointPairing> pair_joints(const Skeleton& skeleton);

// How far a skeleton is from mirror symmetry under a pairing.
struct MirrorSymmetry {
  bool frames_symmetric = false;     // rest (local) translations mirror, t_m = M t_j: the swap
                                     //   formula is exact (rest rotations do not matter)
  bool positions_symmetric = false;  // rest model-space positions mirror: the general path is exact
  float max_rotation_error_deg = 0.0f;  // worst rest-rotation pair mismatch (informative: the
                                        //   rest pose maps onto itself only when this is ~0)
  float max_position_error = 0.0f;      // worst rest model-position mismatch, skeleton units
  int worst_joint = -1;                 // the joint with the worst position mismatch
  bool offsets_congruent = false;       // each joint's child offsets match its partner's up to
                                        //   a rotation or reflection (equal bone lengths)
  float max_offset_mismatch = 0.0f;     // worst length / distance difference, skeleton units
  int worst_offset_joint = -1;
};
// position_tolerance is relative to the skeleton's extent (its rest bounding-box diagonal);
// rotation_tolerance_deg is kept for callers and no longer decides anything.
MirrorSymmetry check_mirror_symmetry(const Skeleton& skeleton, const JointPairing& pairing,
                                     float rotation_tolerance_deg = 0.01f,
                                     float position_tolerance = 1e-3f);

enum class MirrorMethod {
  kAuto,       // kSwap when the frames are symmetric, else kRestDelta
  kSwap,       // swap + negate x and w (fails on a skeleton without symmetric frames unless
               //   allow_asymmetric_rest: then the best choice for nearly mirrored frames)
  kRestDelta,  // mirror model-space offsets from the rest pose, corrected joint by joint when
               //   the rest pose itself is not a mirror image (any skeleton with equal sides)
};

struct MirrorOptions {
  MirrorMethod method = MirrorMethod::kAuto;
  const JointPairing* pairing = nullptr;  // null: pair_joints(skeleton)
  float rotation_tolerance_deg = 0.01f;   // see check_mirror_symmetry
  float position_tolerance = 1e-3f;
  // A skeleton whose two sides differ (bone lengths, child offsets) cannot be mirrored exactly.
  // false: fail naming the worst joint; true: mirror anyway (bone directions best fit,
  // positions only approximately).
  bool allow_asymmetric_rest = false;
};

// The mirrored motion (same skeleton, same frame count and rate; name gets a "_mirror" suffix).
// `used` (optional) receives the method actually used (kSwap or kRestDelta).
Result<Motion> mirror_motion(const Skeleton& skeleton, const Motion& motion,
                             const MirrorOptions& options = {}, MirrorMethod* used = nullptr);
// A whole cluster: every motion mirrored with one pairing and one method.
Result<std::vector<Motion>> mirror_motions(const Skeleton& skeleton, std::span<const Motion> motions,
                                           const MirrorOptions& options = {});

// The reflection of one rotation about the YZ plane, M R M with M = diag(-1, 1, 1): the paper's
// "negate x and w", (-x, y, z, -w), returned as its equal (x, -y, -z, w) so that w keeps its sign.
inline glm::quat mirror_rotation(const glm::quat& q) { return glm::quat(q.w, q.x, -q.y, -q.z); }
inline glm::vec3 mirror_vector(const glm::vec3& v) { return {-v.x, v.y, v.z}; }

}  // namespace dx

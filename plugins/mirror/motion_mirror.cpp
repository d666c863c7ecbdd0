#include "motion_mirror.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <optional>

#include "deixis/anim/fk.hpp"
#include "deixis/core/quat.hpp"

namespace dx {
namespace {

bool is_separator(char c) { return c == '_' || c == '.' || c == '-' || c == ' ' || c == ':'; }

// Names the other side's joint could have, by the conventions in the header.
std::vector<std::string> mirrored_names(const std::string& name) {
  std::vector<std::string> out;
  static const std::array<std::pair<const char*, const char*>, 6> words = {{
      {"Left", "Right"}, {"Right", "Left"}, {"left", "right"}, {"right", "left"}, {"LEFT", "RIGHT"}, {"RIGHT", "LEFT"},
  }};
  for (const auto& [from, to] : words) {
    const size_t at = name.find(from);
    if (at != std::string::npos) out.push_back(name.substr(0, at) + to + name.substr(at + std::char_traits<char>::length(from)));
  }
  auto swap_letter = [](char c) -> char {
    switch (c) {
      case 'L': return 'R';
      case 'R': return 'L';
      case 'l': return 'r';
      case 'r': return 'l';
      default: return 0;
    }
  };
  const size_t n = name.size();
  if (n >= 2 && swap_letter(name[n - 1]) && is_separator(name[n - 2])) {  // Hand_L, hand.l
    std::string s = name;
    s[n - 1] = swap_letter(name[n - 1]);
    out.push_back(s);
  }
  if (n >= 2 && swap_letter(name[0]) && is_separator(name[1])) {  // L_Hand
    std::string s = name;
    s[0] = swap_letter(name[0]);
    out.push_back(s);
  }
  if (n >= 2 && (name[n - 1] == 'L' || name[n - 1] == 'R') &&
      (std::islower(static_cast<unsigned char>(name[n - 2])) || std::isdigit(static_cast<unsigned char>(name[n - 2])))) {
    std::string s = name;  // UpperArmL, Index2R
    s[n - 1] = swap_letter(name[n - 1]);
    out.push_back(s);
  }
  return out;
}

std::vector<glm::vec3> rest_positions(const Skeleton& skeleton) {
  const std::vector<glm::mat4> model = model_matrices(skeleton, Pose::rest(skeleton));
  std::vector<glm::vec3> out(model.size());
  for (size_t j = 0; j < model.size(); ++j) out[j] = position_of(model[j]);
  return out;
}

// Model-space rotations of every joint from local rotations (rotation only; translations do
// not affect them).
void model_rotations(const Skeleton& skeleton, std::span<const glm::quat> local, std::span<glm::quat> out) {
  for (size_t j = 0; j < skeleton.size(); ++j) {
    const int p = skeleton.parents[j];
    out[j] = p == Skeleton::kNoParent ? local[j] : out[p] * local[j];
  }
}

}  // namespace

Result<JointPairing> pair_joints(const Skeleton& skeleton) {
  if (Status s = skeleton.validate(); !s) return make_error("mirror: {}", s.message());
  JointPairing pairing;
  pairing.method = "names";
  const int n = int(skeleton.size());
  pairing.mirror.resize(n);
  for (int j = 0; j < n; ++j) {
    pairing.mirror[j] = j;
    for (const std::string& candidate : mirrored_names(skeleton.joint_names[j])) {
      if (std::optional<int> other = skeleton.find(candidate); other && *other != j) {
        pairing.mirror[j] = *other;
        break;
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    const int m = pairing.mirror[j];
    if (pairing.mirror[m] != j)
      return make_error("mirror: joint '{}' pairs with '{}', which pairs with '{}'", skeleton.joint_names[j],
                        skeleton.joint_names[m], skeleton.joint_names[pairing.mirror[m]]);
    const int p = skeleton.parents[j], pm = skeleton.parents[m];
    const int expected = p == Skeleton::kNoParent ? Skeleton::kNoParent : pairing.mirror[p];
    if (pm != expected)
      return make_error("mirror: joints '{}' and '{}' are paired but their parents are not mirror images",
                        skeleton.joint_names[j], skeleton.joint_names[m]);
    if (m > j) ++pairing.pair_count;
  }
  return pairing;
}

MirrorSymmetry check_mirror_symmetry(const Skeleton& skeleton, const JointPairing& pairing,
                                     float rotation_tolerance_deg, float position_tolerance) {
  MirrorSymmetry out;
  const std::vector<glm::vec3> positions = rest_positions(skeleton);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const float extent = std::max(glm::length(hi - lo), 1e-12f);
  float translation_error = 0.0f;
  for (size_t j = 0; j < skeleton.size(); ++j) {
    const int m = pairing.mirror[j];
    const Transform& a = skeleton.rest_local[j];
    const Transform& b = skeleton.rest_local[m];
    out.max_rotation_error_deg =
        std::max(out.max_rotation_error_deg, rotation_distance_deg(mirror_rotation(a.rotation), b.rotation));
    translation_error = std::max(translation_error, glm::length(mirror_vector(a.translation) - b.translation));
    const float position_error = glm::length(mirror_vector(positions[j]) - positions[m]);
    if (position_error > out.max_position_error || out.worst_joint < 0) {
      out.max_position_error = position_error;
      out.worst_joint = int(j);
    }
  }
  const float tolerance = position_tolerance * extent;
  out.positions_symmetric = out.max_position_error <= tolerance;
  out.frames_symmetric = out.positions_symmetric && translation_error <= tolerance &&
                         out.max_rotation_error_deg <= rotation_tolerance_deg;
  return out;
}

namespace {

struct MirrorPlan {
  const JointPairing* pairing;
  MirrorMethod method;
  std::vector<glm::quat> rest_model;  // kRestDelta: rest model rotations
};

Result<MirrorPlan> plan_mirror(const Skeleton& skeleton, const MirrorOptions& options, JointPairing* own_pairing) {
  MirrorPlan plan;
  plan.pairing = options.pairing;
  if (!plan.pairing) {
    Result<JointPairing> pairing = pair_joints(skeleton);
    if (!pairing) return pairing.error();
    *own_pairing = std::move(*pairing);
    plan.pairing = own_pairing;
  }
  if (plan.pairing->mirror.size() != skeleton.size())
    return make_error("mirror: the pairing has {} joints, the skeleton {}", plan.pairing->mirror.size(), skeleton.size());
  const MirrorSymmetry symmetry =
      check_mirror_symmetry(skeleton, *plan.pairing, options.rotation_tolerance_deg, options.position_tolerance);
  const std::string worst = symmetry.worst_joint >= 0 ? skeleton.joint_names[symmetry.worst_joint] : "?";
  plan.method = options.method;
  if (plan.method == MirrorMethod::kAuto)
    plan.method = symmetry.frames_symmetric ? MirrorMethod::kSwap : MirrorMethod::kRestDelta;
  if (plan.method == MirrorMethod::kSwap && !symmetry.frames_symmetric)
    return make_error("mirror: the skeleton's rest frames are not mirror images (rotations off by up to {:.3g} deg, "
                      "joint '{}' off by {:.3g}): use the rest-delta method",
                      symmetry.max_rotation_error_deg, worst, symmetry.max_position_error);
  if (plan.method == MirrorMethod::kRestDelta) {
    if (!symmetry.positions_symmetric && !options.allow_asymmetric_rest)
      return make_error("mirror: the skeleton's rest positions are not mirror images (joint '{}' off by {:.3g}); "
                        "set allow_asymmetric_rest to mirror bone directions only",
                        worst, symmetry.max_position_error);
    std::vector<glm::quat> rest(skeleton.size());
    for (size_t j = 0; j < rest.size(); ++j) rest[j] = skeleton.rest_local[j].rotation;
    plan.rest_model.resize(skeleton.size());
    model_rotations(skeleton, rest, plan.rest_model);
  }
  return plan;
}

// Mirrors one motion with a ready plan.
Motion run_plan(const Skeleton& skeleton, const Motion& motion, const MirrorPlan& plan) {
  const size_t n = skeleton.size();
  const std::vector<int>& mirror = plan.pairing->mirror;
  Motion out;
  out.name = motion.name + "_mirror";
  out.frame_rate = motion.frame_rate;
  out.resize(motion.frame_count(), n);
  std::vector<glm::quat> model(n), mirrored_model(n);
  for (size_t f = 0; f < motion.frame_count(); ++f) {
    out.root_translations[f] = mirror_vector(motion.root_translations[f]);
    std::span<const glm::quat> in = motion.frame_rotations(f);
    std::span<glm::quat> dst = out.frame_rotations(f);
    if (plan.method == MirrorMethod::kSwap) {
      for (size_t j = 0; j < n; ++j) dst[mirror[j]] = mirror_rotation(in[j]);
      continue;
    }
    // Rest delta: D_j = G_j * G_rest_j^-1 (model space), mirrored D' = M D M, rebuilt on the
    // paired joint's rest frame, G'_m = D' * G_rest_m, then back to local rotations.
    model_rotations(skeleton, in, model);
    for (size_t j = 0; j < n; ++j) {
      const glm::quat delta = model[j] * glm::inverse(plan.rest_model[j]);
      mirrored_model[mirror[j]] = glm::normalize(mirror_rotation(delta) * plan.rest_model[mirror[j]]);
    }
    for (size_t j = 0; j < n; ++j) {
      const int p = skeleton.parents[j];
      glm::quat local = p == Skeleton::kNoParent ? mirrored_model[j] : glm::inverse(mirrored_model[p]) * mirrored_model[j];
      local = glm::normalize(local);
      // Keep each joint's track in one hemisphere so samplers and blends see no sign flips.
      const glm::quat previous = f > 0 ? out.frame_rotations(f - 1)[j] : glm::quat(1, 0, 0, 0);
      dst[j] = glm::dot(local, previous) < 0.0f ? -local : local;
    }
  }
  return out;
}

}  // namespace

Result<Motion> mirror_motion(const Skeleton& skeleton, const Motion& motion, const MirrorOptions& options,
                             MirrorMethod* used) {
  if (Status s = motion.validate(skeleton); !s) return make_error("mirror: motion '{}': {}", motion.name, s.message());
  JointPairing own;
  Result<MirrorPlan> plan = plan_mirror(skeleton, options, &own);
  if (!plan) return plan.error();
  if (used) *used = plan->method;
  return run_plan(skeleton, motion, *plan);
}

Result<std::vector<Motion>> mirror_motions(const Skeleton& skeleton, std::span<const Motion> motions,
                                           const MirrorOptions& options) {
  for (const Motion& motion : motions)
    if (Status s = motion.validate(skeleton); !s) return make_error("mirror: motion '{}': {}", motion.name, s.message());
  JointPairing own;
  Result<MirrorPlan> plan = plan_mirror(skeleton, options, &own);
  if (!plan) return plan.error();
  std::vector<Motion> out;
  out.reserve(motions.size());
  for (const Motion& motion : motions) out.push_back(run_plan(skeleton, motion, *plan));
  return out;
}

}  // namespace dx

#include "motion_mirror.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <optional>

#include <Eigen/Dense>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/humanoid.hpp"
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
  // A capital side letter after a lower-case letter or digit, ending the name or a token:
  // UpperArmL, Index2R, ShoulderL_1, Middle2L_end.
  for (size_t i = n; i-- > 1;) {
    if (name[i] != 'L' && name[i] != 'R') continue;
    const unsigned char before = static_cast<unsigned char>(name[i - 1]);
    if (!std::islower(before) && !std::isdigit(before)) continue;
    if (i + 1 < n && !is_separator(name[i + 1])) continue;
    std::string s = name;
    s[i] = swap_letter(name[i]);
    out.push_back(s);
    break;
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
  const int n = int(skeleton.size());
  pairing.mirror.assign(n, -1);
  // Humanoid roles first (leftHand <-> rightHand, ...), then name patterns for the joints the
  // roles do not cover (fingers, helpers, mesh nodes).
  bool by_roles = false;
  if (Result<HumanoidMapping> mapping = map_humanoid(skeleton); mapping.ok()) {
    for (const auto& [role, joint] : mapping->roles) {
      const std::optional<int> other = mapping->joint(humanoid_mirror_role(role));
      if (!other || *other == joint || joint < 0 || joint >= n || *other < 0 || *other >= n) continue;
      if (pairing.mirror[joint] != -1 || pairing.mirror[*other] != -1) continue;
      pairing.mirror[joint] = *other;
      pairing.mirror[*other] = joint;
      by_roles = true;
    }
  }
  pairing.method = by_roles ? "humanoid+names" : "names";
  for (int j = 0; j < n; ++j) {
    if (pairing.mirror[j] != -1) continue;
    pairing.mirror[j] = j;
    for (const std::string& candidate : mirrored_names(skeleton.joint_names[j])) {
      const std::optional<int> other = skeleton.find(candidate);
      if (!other || *other == j) continue;
      if (pairing.mirror[*other] != -1 && pairing.mirror[*other] != *other) continue;  // taken
      pairing.mirror[j] = *other;
      pairing.mirror[*other] = j;
      break;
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
  // Congruence of each joint's child offsets with its partner's (lengths and pairwise
  // distances): what the per-frame correction needs to give exactly mirrored positions.
  for (size_t m = 0; m < skeleton.size(); ++m) {
    const int j = pairing.mirror[m];
    const std::vector<int> kids = skeleton.children(int(m));
    for (size_t a = 0; a < kids.size(); ++a) {
      const glm::vec3 ta = skeleton.rest_local[kids[a]].translation;
      const glm::vec3 sa = skeleton.rest_local[pairing.mirror[kids[a]]].translation;
      float mismatch = std::fabs(glm::length(ta) - glm::length(sa));
      for (size_t b = 0; b < a; ++b) {
        const glm::vec3 tb = skeleton.rest_local[kids[b]].translation;
        const glm::vec3 sb = skeleton.rest_local[pairing.mirror[kids[b]]].translation;
        mismatch = std::max(mismatch, std::fabs(glm::length(ta - tb) - glm::length(sa - sb)));
      }
      if (mismatch > out.max_offset_mismatch) {
        out.max_offset_mismatch = mismatch;
        out.worst_offset_joint = j;
      }
    }
  }
  const float tolerance = position_tolerance * extent;
  out.offsets_congruent = out.max_offset_mismatch <= tolerance;
  out.positions_symmetric = out.max_position_error <= tolerance;
  // FK positions depend on the motion's rotations and the rest translations only: mirrored
  // translations make the swap formula exact, whatever the rest rotations (a stored pose).
  (void)rotation_tolerance_deg;
  out.frames_symmetric = translation_error <= tolerance;
  return out;
}

namespace {

struct MirrorPlan {
  const JointPairing* pairing;
  MirrorMethod method;
  // kRestDelta: per joint j, with S_j the reflection (det -1) taking local coordinates of its
  // partner m = mirror[j] to j's own, the rotation M S_j; the mirrored model rotation is
  // G'_m = M G_j S_j = (M G_j M)(M S_j) = mirror_rotation(G_j) * turns[j] in every frame.
  std::vector<glm::quat> turns;
};

// The reflection (det -1) closest to `prior` that takes the offsets of m's children to those of
// the paired children of j: weighted orthogonal Procrustes (Kabsch) on the pairs (t_c', t_c),
// regularised towards the prior so that directions the children leave free (the twist of a
// one-child bone such as the neck, an end joint) keep it. Constant over the motion, so the twist
// of such a bone cannot jump between frames or takes.
glm::dmat3 fitted_reflection(const Skeleton& skeleton, const JointPairing& pairing, int j, const glm::dmat3& prior) {
  const int m = pairing.mirror[j];
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  double scale = 0.0;
  for (int child : skeleton.children(m)) {
    const glm::dvec3 a(skeleton.rest_local[child].translation);                  // in m's frame
    const glm::dvec3 b(skeleton.rest_local[pairing.mirror[child]].translation);  // in j's frame
    h += Eigen::Vector3d(a.x, a.y, a.z) * Eigen::Vector3d(b.x, b.y, b.z).transpose();
    scale = std::max(scale, glm::dot(a, a));
  }
  if (scale < 1e-18) return prior;  // no child off the joint: nothing constrains it
  const double weight = 1e-6 * scale;
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[axis] = 1.0;
    const glm::dvec3 pe = prior[axis];
    h += weight * e * Eigen::Vector3d(pe.x, pe.y, pe.z).transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() > 0.0 ? -1.0 : 1.0;  // a reflection
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  glm::dmat3 out;
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) out[c][row] = r(row, c);
  return out;
}

// S_j for every joint, parents first. The prior carries the parent's reflection through the rest
// rotations (S_p for the root's missing parent is M itself), which is the plain rest delta
// G_rest_j^-1 M G_rest_m; the fit then makes the children land on the reflected offsets when the
// rest pose is not a mirror image (Bandai's BVH rest has the bones along the joints' X axes).
std::vector<glm::dmat3> joint_reflections(const Skeleton& skeleton, const JointPairing& pairing) {
  const glm::dmat3 reflect_x(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
  std::vector<glm::dmat3> out(skeleton.size());
  for (size_t j = 0; j < skeleton.size(); ++j) {
    const int m = pairing.mirror[j];
    const int p = skeleton.parents[j];
    const glm::dmat3 parent = p == Skeleton::kNoParent ? reflect_x : out[size_t(p)];
    const glm::dmat3 rest_j = glm::mat3_cast(glm::dquat(skeleton.rest_local[j].rotation));
    const glm::dmat3 rest_m = glm::mat3_cast(glm::dquat(skeleton.rest_local[m].rotation));
    out[j] = fitted_reflection(skeleton, pairing, int(j), glm::transpose(rest_j) * parent * rest_m);
  }
  return out;
}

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
  if (plan.method == MirrorMethod::kSwap && !symmetry.frames_symmetric && !options.allow_asymmetric_rest)
    return make_error("mirror: the skeleton's rest frames are not mirror images (rotations off by up to {:.3g} deg, "
                      "joint '{}' off by {:.3g}): use the rest-delta method (or allow_asymmetric_rest)",
                      symmetry.max_rotation_error_deg, worst, symmetry.max_position_error);
  if (plan.method == MirrorMethod::kRestDelta) {
    const std::string worst_offset =
        symmetry.worst_offset_joint >= 0 ? skeleton.joint_names[symmetry.worst_offset_joint] : "?";
    if (!symmetry.offsets_congruent && !options.allow_asymmetric_rest)
      return make_error("mirror: the skeleton's two sides are not mirror images (bones below joint '{}' differ "
                        "by {:.3g}); set allow_asymmetric_rest to mirror bone directions only",
                        worst_offset, symmetry.max_offset_mismatch);
    const glm::dmat3 reflect_x(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
    for (const glm::dmat3& reflection : joint_reflections(skeleton, *plan.pairing))
      plan.turns.push_back(glm::normalize(glm::quat(glm::quat_cast(reflect_x * reflection))));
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
    // G'_m = M G_j S_j (see MirrorPlan::turns), then back to local rotations.
    model_rotations(skeleton, in, model);
    for (size_t j = 0; j < n; ++j) mirrored_model[mirror[j]] = glm::normalize(mirror_rotation(model[j]) * plan.turns[j]);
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

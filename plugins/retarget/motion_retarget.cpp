#include "motion_retarget.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>

#include "deixis/anim/fk.hpp"
#include "deixis/anim/humanoid.hpp"

namespace dx {
namespace {

using namespace std::string_view_literals;

constexpr std::array kFrameRoles = {"hips"sv,         "head"sv,          "leftUpperArm"sv,  "rightUpperArm"sv,
                                    "leftUpperLeg"sv, "rightUpperLeg"sv, "leftLowerLeg"sv,  "rightLowerLeg"sv,
                                    "leftFoot"sv,     "rightFoot"sv};

// One skeleton's rest pose in model space and its roles.
struct RestBody {
  const Skeleton* skeleton = nullptr;
  std::vector<glm::mat4> model;
  std::vector<glm::quat> rotation;      // model-space rest rotation per joint
  std::map<std::string, int> joint_of;  // role -> joint

  RestBody(const Skeleton& s, std::span<const RetargetRole> roles, bool source) : skeleton(&s) {
    model = model_matrices(s, Pose::rest(s));
    for (const glm::mat4& m : model) rotation.push_back(rotation_of(m));
    for (const RetargetRole& r : roles) joint_of[r.role] = source ? r.source : r.target;
  }
  glm::vec3 position(int joint) const { return glm::vec3(model[size_t(joint)][3]); }
  glm::vec3 at(std::string_view role) const { return position(joint_of.at(std::string(role))); }
  float leg_length() const {
    auto leg = [&](std::string_view side) {
      const std::string s(side);
      return glm::length(at(s + "LowerLeg") - at(s + "UpperLeg")) + glm::length(at(s + "Foot") - at(s + "LowerLeg"));
    };
    return 0.5f * (leg("left") + leg("right"));
  }
};

// The model axis (+-X, +-Y, +-Z) nearest to `v`, skipping those along `exclude`.
glm::vec3 snap_to_axis(const glm::vec3& v, const glm::vec3& exclude = glm::vec3(0.0f)) {
  glm::vec3 best(0.0f);
  float best_dot = -2.0f;
  for (int a = 0; a < 3; ++a)
    for (float sign : {1.0f, -1.0f}) {
      glm::vec3 axis(0.0f);
      axis[a] = sign;
      if (std::fabs(glm::dot(axis, exclude)) > 0.5f) continue;
      if (const float d = glm::dot(axis, v); d > best_dot) best_dot = d, best = axis;
    }
  return best;
}

// The character's own axes (left, up, forward) as the columns of a rotation: the frame in
// which both characters are compared. Snapped to model axes so that two characters facing
// the same way share it exactly (mocap rests lean a little; that lean is motion, not frame).
Result<glm::quat> body_frame(const RestBody& body, std::string_view which) {
  const glm::vec3 up_raw = body.at("head") - body.at("hips");
  const glm::vec3 left_raw = (body.at("leftUpperArm") - body.at("rightUpperArm")) +
                             (body.at("leftUpperLeg") - body.at("rightUpperLeg"));
  if (glm::length(up_raw) < 1e-6f || glm::length(left_raw) < 1e-6f)
    return make_error("{} skeleton: the rest pose has no height (hips at the head) or no width (left on right)", which);
  const glm::vec3 up = snap_to_axis(up_raw);
  const glm::vec3 left = snap_to_axis(left_raw, up);
  const glm::vec3 forward = glm::cross(left, up);
  return glm::normalize(glm::quat_cast(glm::mat3(left, up, forward)));
}

// The rotation taking unit `from` onto unit `to` by the shortest arc.
glm::quat arc(const glm::vec3& from, const glm::vec3& to) {
  const float d = glm::dot(from, to);
  if (d > 1.0f - 1e-7f) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  if (d < -1.0f + 1e-7f) {
    glm::vec3 axis = glm::cross(from, glm::vec3(1, 0, 0));
    if (glm::length(axis) < 1e-3f) axis = glm::cross(from, glm::vec3(0, 1, 0));
    return glm::angleAxis(kPi, glm::normalize(axis));
  }
  return glm::rotation(from, to);
}

// The rest direction of `role`'s bone on both sides (towards the first end role both map),
// source's turned into the target's model space; nothing at the end of a chain.
std::optional<std::pair<glm::vec3, glm::vec3>> bone_directions(const RestBody& source, const RestBody& target,
                                                              const std::string& role, const glm::quat& frame) {
  for (const std::string& end : humanoid_bone_end_roles(role)) {
    if (!source.joint_of.contains(end) || !target.joint_of.contains(end)) continue;
    const glm::vec3 s = frame * (source.at(end) - source.at(role));
    const glm::vec3 t = target.at(end) - target.at(role);
    if (glm::length(s) < 1e-6f || glm::length(t) < 1e-6f) continue;
    return std::pair{glm::normalize(s), glm::normalize(t)};
  }
  return std::nullopt;
}

Status check_roles(const Skeleton& source, const Skeleton& target, std::span<const RetargetRole> roles) {
  std::vector<bool> source_used(source.size()), target_used(target.size());
  std::map<std::string, int> seen;
  for (const RetargetRole& r : roles) {
    if (!is_humanoid_role(r.role)) return make_error("role '{}': not a VRM 1.0 humanBone name", r.role);
    if (!seen.emplace(r.role, 1).second) return make_error("role '{}' given twice", r.role);
    if (r.source < 0 || size_t(r.source) >= source.size())
      return make_error("role '{}': source joint {} out of range (0..{})", r.role, r.source, source.size() - 1);
    if (r.target < 0 || size_t(r.target) >= target.size())
      return make_error("role '{}': target joint {} out of range (0..{})", r.role, r.target, target.size() - 1);
    if (source_used[size_t(r.source)] || target_used[size_t(r.target)])
      return make_error("role '{}': its joint already has another role", r.role);
    source_used[size_t(r.source)] = target_used[size_t(r.target)] = true;
  }
  for (std::string_view role : kFrameRoles)
    if (!seen.contains(std::string(role))) return make_error("role '{}' is needed on both skeletons and missing", role);
  return {};
}

}  // namespace

std::span<const std::string_view> retarget_frame_roles() { return kFrameRoles; }

Result<RetargetPlan> plan_retarget(const Skeleton& source, const Skeleton& target, std::span<const RetargetRole> roles) {
  if (Status s = source.validate(); !s) return make_error("source skeleton: {}", s.message());
  if (Status s = target.validate(); !s) return make_error("target skeleton: {}", s.message());
  if (Status s = check_roles(source, target, roles); !s) return s.error();
  const RestBody src(source, roles, true), dst(target, roles, false);
  auto source_frame = body_frame(src, "source");
  if (!source_frame) return source_frame.error();
  auto target_frame = body_frame(dst, "target");
  if (!target_frame) return target_frame.error();

  RetargetPlan plan;
  plan.frame = glm::normalize(*target_frame * glm::inverse(*source_frame));
  plan.target_role.assign(target.size(), -1);
  std::map<int, const RetargetRole*> role_of_target;
  for (const RetargetRole& r : roles) role_of_target[r.target] = &r;
  // Rest alignment per target joint (target model space), parents first: a bone without an
  // end role (head, toes, fingertips) keeps the alignment of the bone it hangs off.
  std::vector<glm::quat> alignment(target.size(), glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  for (size_t j = 0; j < target.size(); ++j) {
    const int parent = target.parents[j];
    if (parent >= 0) alignment[j] = alignment[size_t(parent)];
    auto it = role_of_target.find(int(j));
    if (it == role_of_target.end()) continue;
    const RetargetRole& r = *it->second;
    if (auto dirs = bone_directions(src, dst, r.role, plan.frame)) alignment[j] = arc(dirs->second, dirs->first);
    // target model = frame * G_s * R_s^-1 * frame^-1 * alignment * R_t: the source's rotation from
    // its rest, seen in the target's model space, applied to the aligned target rest.
    RetargetPlan::Drive drive;
    drive.source = r.source;
    drive.post = glm::normalize(glm::inverse(src.rotation[size_t(r.source)]) * glm::inverse(plan.frame) * alignment[j] *
                                dst.rotation[j]);
    plan.target_role[j] = int(plan.drive.size());
    plan.drive.push_back(drive);
  }
  plan.source_hips = src.joint_of.at("hips");
  plan.target_hips = dst.joint_of.at("hips");
  plan.source_hips_rest = src.position(plan.source_hips);
  plan.target_hips_rest = dst.position(plan.target_hips);
  const float source_leg = src.leg_length();
  if (!(source_leg > 1e-6f)) return make_error("source skeleton: the legs have no length in the rest pose");
  plan.translation_scale = dst.leg_length() / source_leg;
  return plan;
}

Motion retarget_motion(const RetargetPlan& plan, const Skeleton& source, const Skeleton& target, const Motion& motion) {
  Motion out;
  out.name = motion.name;
  out.frame_rate = motion.frame_rate;
  out.resize(motion.frame_count(), target.size());
  std::vector<glm::mat4> source_model(source.size()), target_model(target.size());
  std::vector<glm::quat> target_rotation(target.size());  // model space
  for (size_t f = 0; f < motion.frame_count(); ++f) {
    LocalToModelJob source_fk{&source, motion.frame_rotations(f), motion.root_translations[f], nullptr, source_model};
    source_fk.Run();
    std::span<glm::quat> local = out.frame_rotations(f);
    for (size_t j = 0; j < target.size(); ++j) {
      const int parent = target.parents[j];
      const glm::quat parent_rotation = parent >= 0 ? target_rotation[size_t(parent)] : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
      const int d = plan.target_role[j];
      if (d < 0) {
        local[j] = target.rest_local[j].rotation;
        target_rotation[j] = parent_rotation * local[j];
        continue;
      }
      const RetargetPlan::Drive& drive = plan.drive[size_t(d)];
      target_rotation[j] = glm::normalize(plan.frame * rotation_of(source_model[size_t(drive.source)]) * drive.post);
      local[j] = glm::normalize(glm::inverse(parent_rotation) * target_rotation[j]);
    }
    // The hips' offset from rest, scaled; the root translation is whatever puts them there.
    const glm::vec3 source_hips = glm::vec3(source_model[size_t(plan.source_hips)][3]);
    const glm::vec3 wanted = plan.target_hips_rest + plan.frame * ((source_hips - plan.source_hips_rest) * plan.translation_scale);
    LocalToModelJob target_fk{&target, local, glm::vec3(0.0f), nullptr, target_model};
    target_fk.Run();
    out.root_translations[f] = wanted - glm::vec3(target_model[size_t(plan.target_hips)][3]);
  }
  return out;
}

}  // namespace dx

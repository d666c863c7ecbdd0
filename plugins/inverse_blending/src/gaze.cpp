// Gaze: the head, neck and eyes look at the target around the stroke.
#include <algorithm>
#include <array>
#include <cmath>

#include "deixis/anim/humanoid.hpp"
#include "deixis/core/math.hpp"
#include "deixis/core/quat.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

namespace {

const glm::vec3 kForward(0.0f, 0.0f, 1.0f);  // the character faces +Z in model space
const glm::quat kIdentity(1.0f, 0.0f, 0.0f, 0.0f);

bool is_ancestor(const Skeleton& skeleton, int ancestor, int joint) {
  for (int j = joint; j >= 0; j = skeleton.parents[size_t(j)])
    if (j == ancestor) return true;
  return false;
}

// A joint the gaze may turn: present and not carrying the pointing arm.
int usable(const Skeleton& skeleton, const ArmJoints& arm, int joint) {
  if (joint < 0 || size_t(joint) >= skeleton.size()) return -1;
  return is_ancestor(skeleton, joint, arm.upper_arm) ? -1 : joint;
}

float angle_deg(const glm::vec3& a, const glm::vec3& b) {
  return degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

// A rotation of at most max_deg in the direction of `q`.
glm::quat clamp_angle(const glm::quat& q, float max_deg) {
  const glm::quat c = canonical(q);
  const float angle = degrees(2.0f * std::acos(std::clamp(c.w, -1.0f, 1.0f)));
  return angle <= max_deg ? c : glm::slerp(kIdentity, c, max_deg / angle);
}

struct GazeFrame {
  std::vector<glm::quat> local;
  glm::vec3 root{0.0f};
  std::vector<glm::mat4> model;

  void fk(const Skeleton& skeleton) {
    LocalToModelJob job{&skeleton, local, root, nullptr, model};
    job.Run();
  }
  // Applies the model-space rotation `delta` at `joint` as a local delta; returns the delta.
  glm::quat turn(int joint, const glm::quat& delta) {
    const glm::quat r = rotation_of(model[size_t(joint)]);
    const glm::quat c = glm::normalize(glm::inverse(r) * delta * r);
    local[size_t(joint)] = glm::normalize(local[size_t(joint)] * c);
    return c;
  }
};

glm::vec3 gaze_origin(const GazeJoints& joints, std::span<const glm::mat4> model) {
  if (joints.left_eye >= 0 && joints.right_eye >= 0)
    return 0.5f * (position_of(model[size_t(joints.left_eye)]) + position_of(model[size_t(joints.right_eye)]));
  return position_of(model[size_t(joints.head)]);
}

// The direction towards `target` clamped to the limits, relative to the chest's rest facing.
glm::vec3 limited_direction(const GazeJoints& joints, std::span<const glm::mat4> model, const glm::vec3& target,
                            const GazeLimits& limits, bool* limited) {
  const glm::vec3 origin = gaze_origin(joints, model);
  const glm::quat chest = joints.chest >= 0 ? rotation_of(model[size_t(joints.chest)]) * glm::inverse(joints.chest_rest_rotation)
                                            : kIdentity;
  const glm::vec3 d = glm::inverse(chest) * glm::normalize(target - origin);
  const float yaw = degrees(std::atan2(d.x, d.z));
  const float pitch = degrees(std::asin(std::clamp(d.y, -1.0f, 1.0f)));
  const float yaw_c = std::clamp(yaw, -limits.yaw_deg, limits.yaw_deg);
  const float pitch_c = std::clamp(pitch, -limits.down_deg, limits.up_deg);
  *limited = *limited || yaw_c != yaw || pitch_c != pitch;
  const float y = radians(yaw_c), p = radians(pitch_c);
  return chest * glm::vec3(std::sin(y) * std::cos(p), std::sin(p), std::cos(y) * std::cos(p));
}

size_t frames_of(float seconds, float fps) { return size_t(std::lround(std::max(seconds, 0.0f) * fps)); }

}  // namespace

GazeJoints find_gaze_joints(const Skeleton& skeleton, const ArmJoints& arm) {
  GazeJoints g;
  auto mapping = map_humanoid(skeleton);
  auto role = [&](const char* name) { return mapping.ok() ? mapping->joint(name).value_or(-1) : -1; };
  g.head = usable(skeleton, arm, arm.head >= 0 ? arm.head : role("head"));
  if (g.head < 0) return g;
  const int neck = role("neck");
  g.neck = usable(skeleton, arm, neck >= 0 && is_ancestor(skeleton, neck, g.head) && neck != g.head
                                     ? neck
                                     : skeleton.parents[size_t(g.head)]);
  for (auto [side, out] : {std::pair{"leftEye", &g.left_eye}, std::pair{"rightEye", &g.right_eye}}) {
    const int eye = role(side);
    if (eye >= 0 && eye != g.head && is_ancestor(skeleton, g.head, eye)) *out = eye;
  }
  const std::vector<glm::mat4> rest = model_matrices(skeleton, Pose::rest(skeleton));
  auto forward_in = [&](int joint) { return glm::normalize(glm::inverse(rotation_of(rest[size_t(joint)])) * kForward); };
  g.head_forward_local = forward_in(g.head);
  if (g.left_eye >= 0) g.eye_forward_local[0] = forward_in(g.left_eye);
  if (g.right_eye >= 0) g.eye_forward_local[1] = forward_in(g.right_eye);
  g.chest = skeleton.parents[size_t(g.neck >= 0 ? g.neck : g.head)];
  if (g.chest >= 0) g.chest_rest_rotation = rotation_of(rest[size_t(g.chest)]);
  return g;
}

glm::vec3 head_forward(const GazeJoints& joints, std::span<const glm::mat4> model) {
  return glm::normalize(rotation_of(model[size_t(joints.head)]) * joints.head_forward_local);
}

bool GazeJob::Validate() const {
  if (!skeleton || !motion || !joints.has_head() || stroke_frame >= motion->frame_count()) return false;
  if (motion->joint_count != skeleton->size()) return false;
  for (int j : {joints.neck, joints.head, joints.left_eye, joints.right_eye})
    if (j >= 0 && size_t(j) >= skeleton->size()) return false;
  return std::isfinite(target.x) && std::isfinite(target.y) && std::isfinite(target.z);
}

bool GazeJob::Run() const {
  if (!Validate()) return false;
  GazeOutcome outcome;
  GazeFrame frame;
  const auto stroke = motion->frame_rotations(stroke_frame);
  frame.local.assign(stroke.begin(), stroke.end());
  frame.root = motion->root_translations[stroke_frame];
  frame.model.resize(skeleton->size());
  frame.fk(*skeleton);
  const glm::vec3 before = head_forward(joints, frame.model);

  // Neck first (its share of the turn), then the head onto the clamped direction, then the eyes.
  std::vector<int> turned;
  std::vector<glm::quat> corrections;
  const GazeLimits& limits = options.limits;
  if (joints.neck >= 0) {
    const glm::vec3 goal = limited_direction(joints, frame.model, target, limits, &outcome.limited);
    const glm::quat delta = glm::slerp(kIdentity, canonical(rotation_between(before, goal)), limits.neck_share);
    turned.push_back(joints.neck);
    corrections.push_back(frame.turn(joints.neck, delta));
    frame.fk(*skeleton);
  }
  const glm::vec3 goal = limited_direction(joints, frame.model, target, limits, &outcome.limited);
  turned.push_back(joints.head);
  corrections.push_back(frame.turn(joints.head, rotation_between(head_forward(joints, frame.model), goal)));
  frame.fk(*skeleton);
  const std::array<int, 2> eyes{joints.left_eye, joints.right_eye};
  for (size_t k = 0; k < eyes.size(); ++k) {
    if (eyes[k] < 0) continue;
    const glm::mat4& m = frame.model[size_t(eyes[k])];
    const glm::vec3 forward = rotation_of(m) * joints.eye_forward_local[k];
    const glm::quat delta = clamp_angle(rotation_between(forward, glm::normalize(target - position_of(m))), limits.eye_deg);
    turned.push_back(eyes[k]);
    corrections.push_back(frame.turn(eyes[k], delta));
  }
  frame.fk(*skeleton);
  const glm::vec3 after = head_forward(joints, frame.model);
  outcome.applied = true;
  outcome.correction_deg = angle_deg(before, after);
  outcome.error_deg = angle_deg(after, target - gaze_origin(joints, frame.model));

  const float fps = motion->frame_rate > 0.0f ? motion->frame_rate : 30.0f;
  const size_t last = motion->frame_count() - 1;
  CorrectionFadeJob fade;
  fade.joints = turned;
  fade.corrections = corrections;
  fade.stroke_frame = stroke_frame;
  fade.hold_before = std::min(frames_of(options.hold_before_s, fps), stroke_frame);
  fade.hold_after = std::min(frames_of(options.hold_after_s, fps), last - stroke_frame);
  fade.fade_in = std::min(frames_of(options.fade_in_s, fps), stroke_frame - fade.hold_before);
  fade.fade_out = std::min(frames_of(options.fade_out_s, fps), last - stroke_frame - fade.hold_after);
  fade.motion = motion;
  if (!fade.Run()) return false;
  if (out) *out = outcome;
  return true;
}

// The hold covers the middle of the motion; both fades fit in what is left on either side.
bool LookAtPointJob::Run() const {
  if (!motion || motion->frame_count() == 0 || !(fade_s >= 0.0f)) return false;
  const float fps = motion->frame_rate > 0.0f ? motion->frame_rate : 30.0f;
  const size_t middle = motion->frame_count() / 2, last = motion->frame_count() - 1;
  const float before_s = float(middle) / fps, after_s = float(last - middle) / fps;
  GazeJob gaze;
  gaze.skeleton = skeleton;
  gaze.joints = joints;
  gaze.target = point;
  gaze.stroke_frame = middle;
  gaze.options.limits = limits;
  gaze.options.fade_in_s = std::min(fade_s, before_s);
  gaze.options.fade_out_s = std::min(fade_s, after_s);
  gaze.options.hold_before_s = before_s - gaze.options.fade_in_s;
  gaze.options.hold_after_s = after_s - gaze.options.fade_out_s;
  gaze.motion = motion;
  gaze.out = out;
  return gaze.Run();
}

}  // namespace dx::blend

// Blending of time-aligned motions: per joint a weighted quaternion average, root translation
// interpolated.
#include <algorithm>
#include <array>
#include <vector>

#include "deixis/core/quat.hpp"
#include "deixis/inverse_blending/inverse_blending.hpp"

namespace dx::blend {

namespace {

// Scratch for one joint's rotations across examples; clusters are small, so the stack array
// covers the hot path and the vector only the unusual large cluster.
constexpr size_t kStackExamples = 64;

void blend_frame(std::span<const Motion* const> motions, std::span<const float> weights, size_t frame,
                 glm::vec3& out_root, std::span<glm::quat> out) {
  const size_t n = motions.size();
  const size_t joints = motions[0]->joint_count;
  std::array<glm::quat, kStackExamples> stack_rotations;
  std::array<float, kStackExamples> stack_weights;
  std::array<const glm::quat*, kStackExamples> stack_frames;
  std::vector<glm::quat> heap_rotations;
  std::vector<float> heap_weights;
  std::vector<const glm::quat*> heap_frames;
  std::span<glm::quat> rotations(stack_rotations.data(), std::min(n, kStackExamples));
  std::span<float> w(stack_weights.data(), std::min(n, kStackExamples));
  std::span<const glm::quat*> frames(stack_frames.data(), std::min(n, kStackExamples));
  if (n > kStackExamples) {
    heap_rotations.resize(n);
    heap_weights.resize(n);
    heap_frames.resize(n);
    rotations = heap_rotations;
    w = heap_weights;
    frames = heap_frames;
  }
  // Examples with zero weight are dropped up front: the stroke-only blend of a 20-example
  // cluster usually has a handful of active examples.
  size_t active = 0;
  float weight_sum = 0.0f;
  glm::vec3 root(0.0f);
  for (size_t i = 0; i < n; ++i) {
    if (!(weights[i] > 0.0f)) continue;
    const Motion& m = *motions[i];
    const size_t f = std::min(frame, m.frame_count() - 1);
    frames[active] = m.rotations.data() + f * joints;
    w[active] = weights[i];
    root += weights[i] * m.root_translations[f];
    weight_sum += weights[i];
    ++active;
  }
  if (active == 0) {
    // No weight at all: the first example unchanged (a defined result, never NaN).
    const size_t f = std::min(frame, motions[0]->frame_count() - 1);
    out_root = motions[0]->root_translations[f];
    const auto r = motions[0]->frame_rotations(f);
    std::copy(r.begin(), r.end(), out.begin());
    return;
  }
  out_root = root / weight_sum;
  const std::span<const float> active_weights(w.data(), active);
  for (size_t j = 0; j < joints; ++j) {
    for (size_t k = 0; k < active; ++k) rotations[k] = frames[k][j];
    out[j] = active == 1 ? rotations[0] : blend_rotations({rotations.data(), active}, active_weights);
  }
}

}  // namespace

bool BlendPoseJob::Validate() const {
  if (motions.empty() || weights.size() != motions.size() || !out_root_translation) return false;
  const size_t joints = motions[0] ? motions[0]->joint_count : 0;
  if (joints == 0 || out_rotations.size() < joints) return false;
  for (const Motion* m : motions)
    if (!m || m->joint_count != joints || m->frame_count() == 0 ||
        m->rotations.size() != m->frame_count() * joints)
      return false;
  for (float w : weights)
    if (w < 0.0f) return false;
  return true;
}

bool BlendPoseJob::Run() const {
  if (!Validate()) return false;
  blend_frame(motions, weights, frame, *out_root_translation, out_rotations);
  return true;
}

bool BlendMotionJob::Validate() const {
  if (!out || motions.empty() || !motions[0]) return false;
  std::vector<glm::quat> probe(motions[0]->joint_count);
  glm::vec3 root;
  BlendPoseJob pose{motions, weights, 0, &root, probe};
  return pose.Validate();
}

bool BlendMotionJob::Run() const {
  if (!Validate()) return false;
  size_t frames = motions[0]->frame_count();
  for (const Motion* m : motions) frames = std::min(frames, m->frame_count());
  out->name = "blend";
  out->frame_rate = motions[0]->frame_rate;
  out->root_translations.assign(frames, glm::vec3(0.0f));
  out->rotations.assign(frames * motions[0]->joint_count, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  out->joint_count = motions[0]->joint_count;
  for (size_t f = 0; f < frames; ++f)
    blend_frame(motions, weights, f, out->root_translations[f], out->frame_rotations(f));
  return true;
}

}  // namespace dx::blend

#include "deixis/anim/fk.hpp"

namespace dx {

bool LocalToModelJob::Validate() const {
  return skeleton && local_rotations.size() >= skeleton->size() && out_model.size() >= skeleton->size();
}

bool LocalToModelJob::Run() const {
  if (!Validate()) return false;
  const size_t n = skeleton->size();
  const auto& parents = skeleton->parents;
  const auto& rest = skeleton->rest_local;
  for (size_t i = 0; i < n; ++i) {
    glm::mat4 local = glm::mat4_cast(local_rotations[i]);
    const glm::vec3& s = rest[i].scale;
    local[0] *= s.x;
    local[1] *= s.y;
    local[2] *= s.z;
    const int parent = parents[i];
    local[3] = glm::vec4(parent == Skeleton::kNoParent ? root_translation : rest[i].translation, 1.0f);
    if (parent == Skeleton::kNoParent)
      out_model[i] = root_matrix ? *root_matrix * local : local;
    else
      out_model[i] = out_model[parent] * local;
  }
  return true;
}

std::vector<glm::mat4> model_matrices(const Skeleton& skeleton, const Pose& pose) {
  std::vector<glm::mat4> model(skeleton.size());
  LocalToModelJob job{&skeleton, pose.local_rotations, pose.root_translation, nullptr, model};
  job.Run();
  return model;
}

glm::quat rotation_of(const glm::mat4& m) {
  glm::mat3 r(m);
  r[0] = glm::normalize(r[0]);
  r[1] = glm::normalize(r[1]);
  r[2] = glm::normalize(r[2]);
  return glm::normalize(glm::quat_cast(r));
}

}  // namespace dx

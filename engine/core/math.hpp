#pragma once
// Math types: GLM everywhere. Quaternions are stored x, y, z, w (GLM_FORCE_XYZW_ONLY);
// construct them with glm::quat(w, x, y, z).
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtx/quaternion.hpp>

namespace dx {

// A rigid transform with scale, applied as T * R * S.
struct Transform {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 scale{1.0f};

  glm::mat4 matrix() const {
    glm::mat4 m = glm::mat4_cast(rotation);
    m[0] *= scale.x;
    m[1] *= scale.y;
    m[2] *= scale.z;
    m[3] = glm::vec4(translation, 1.0f);
    return m;
  }
};

constexpr float kPi = 3.14159265358979323846f;
inline float degrees(float radians) { return radians * (180.0f / kPi); }
inline float radians(float degrees) { return degrees * (kPi / 180.0f); }

}  // namespace dx

// animz runtime: conversions to and from GLM's types. Header-only, for engines that use GLM: the runtime
// library itself does not depend on GLM, and nothing in it includes this header.
#pragma once

#include <animz/runtime/matrix.h>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace animz {

inline glm::vec3 to_glm(const Vec3& v) { return {v.x, v.y, v.z}; }
inline glm::quat to_glm(const Quat& q) { return glm::quat(q.w, q.x, q.y, q.z); }  // glm's order is w, x, y, z
inline glm::mat4 to_glm(const Mat4& a) {
  glm::mat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = a.m[c * 4 + r];
  return m;
}
// The matrix of a transform (to_matrix) as a glm::mat4.
inline glm::mat4 to_glm_matrix(const Transform& t) { return to_glm(to_matrix(t)); }

inline Vec3 from_glm(const glm::vec3& v) { return {v.x, v.y, v.z}; }
inline Quat from_glm(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }

}  // namespace animz

// animz-view: conversions between animz's plain types and glm, and the bounds the camera frames.
#pragma once

#include <animz/runtime/transform.h>

#include <glm/glm.hpp>

#include <array>
#include <limits>

namespace animz::view {

inline glm::vec3 to_glm(const Vec3& v) { return {v.x, v.y, v.z}; }

// Column-major 4x4 of p' = translation + rotate(rotation, scale * p).
inline glm::mat4 to_mat4(const Transform& t) {
  const Quat& q = t.rotation;
  const float xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const float xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z, wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  glm::mat4 m(1.0f);
  m[0] = glm::vec4(1 - 2 * (yy + zz), 2 * (xy + wz), 2 * (xz - wy), 0) * t.scale.x;
  m[1] = glm::vec4(2 * (xy - wz), 1 - 2 * (xx + zz), 2 * (yz + wx), 0) * t.scale.y;
  m[2] = glm::vec4(2 * (xz + wy), 2 * (yz - wx), 1 - 2 * (xx + yy), 0) * t.scale.z;
  m[3] = glm::vec4(t.translation.x, t.translation.y, t.translation.z, 1);
  return m;
}

inline glm::mat4 to_mat4(const std::array<float, 16>& column_major) {
  glm::mat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = column_major[size_t(c * 4 + r)];
  return m;
}

inline std::array<float, 16> to_array(const glm::mat4& m) {
  std::array<float, 16> a{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a[size_t(c * 4 + r)] = m[c][r];
  return a;
}

struct Bounds {
  glm::vec3 min{std::numeric_limits<float>::max()};
  glm::vec3 max{-std::numeric_limits<float>::max()};

  bool empty() const { return min.x > max.x; }
  void add(const glm::vec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  glm::vec3 center() const { return (min + max) * 0.5f; }
  glm::vec3 size() const { return max - min; }
};

}  // namespace animz::view

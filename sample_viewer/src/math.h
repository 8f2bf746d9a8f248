// animz-view: glm matrices from column-major arrays and back (the runtime's glm.h converts its own types), and
// the bounds the camera frames.
#pragma once

#include <animz/runtime/glm.h>

#include <glm/glm.hpp>

#include <array>
#include <limits>

namespace animz::view {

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

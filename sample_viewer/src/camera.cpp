#include "camera.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace animz::view {

void OrbitCamera::frame(const std::vector<glm::vec3>& points, float aspect) {
  Bounds b;
  for (const glm::vec3& p : points) b.add(p);
  if (b.empty()) return;
  target = b.center();
  // The nearest distance at which every point fits the view from this direction, plus a margin. Points, not
  // the box's corners: seen obliquely a box's silhouette is much larger than the character's.
  const glm::vec3 dir = glm::normalize(eye() - target);
  const glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), dir)), up = glm::cross(dir, right);
  const float tan_v = std::tan(0.5f * fov_y), tan_h = tan_v * aspect;
  float needed = 1e-3f;
  for (const glm::vec3& p : points) {
    const glm::vec3 o = p - target;
    const float depth = glm::dot(o, dir);
    needed = std::max({needed, depth + std::fabs(glm::dot(o, right)) / tan_h, depth + std::fabs(glm::dot(o, up)) / tan_v});
  }
  distance = needed * 1.1f;
}

void OrbitCamera::orbit(float dyaw, float dpitch) {
  yaw += dyaw;
  pitch = std::clamp(pitch + dpitch, -1.5f, 1.5f);
}

void OrbitCamera::pan(float dx, float dy) {
  const glm::mat4 v = view();
  const glm::vec3 right(v[0][0], v[1][0], v[2][0]), up(v[0][1], v[1][1], v[2][1]);
  const float scale = distance * std::tan(0.5f * fov_y) * 2.0f;
  target += (-dx * right + dy * up) * scale;
}

void OrbitCamera::zoom(float factor) { distance = std::clamp(distance * factor, 1e-3f, 1e4f); }

glm::vec3 OrbitCamera::eye() const {
  const glm::vec3 dir(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
  return target + distance * dir;
}

glm::mat4 OrbitCamera::view() const { return glm::lookAt(eye(), target, glm::vec3(0, 1, 0)); }

glm::mat4 OrbitCamera::projection(float aspect) const {
  // Near and far follow the distance so depth precision holds from a hand to a whole mocap stage.
  return glm::perspective(fov_y, aspect, distance * 0.01f, distance * 100.0f);
}

}  // namespace animz::view

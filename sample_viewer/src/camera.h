// animz-view: an orbit camera around a target, Y up, that can frame a bounding box.
#pragma once

#include "math.h"

#include <glm/glm.hpp>

#include <vector>

namespace animz::view {

struct OrbitCamera {
  glm::vec3 target{0.0f};
  float distance = 3.0f;
  float yaw = 0.5f;     // radians about +Y; 0 looks at the character's front (+Z) from +Z
  float pitch = 0.25f;  // radians above the horizon
  float fov_y = 0.6f;   // radians

  // Centres on the bounds of points and backs off, keeping yaw and pitch, until every point is in view.
  void frame(const std::vector<glm::vec3>& points, float aspect);
  void orbit(float dyaw, float dpitch);
  // Moves the target in the view plane by a share of the distance (dx, dy in [-1, 1] per screen).
  void pan(float dx, float dy);
  void zoom(float factor);

  glm::vec3 eye() const;
  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;
};

}  // namespace animz::view

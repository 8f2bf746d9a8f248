// animz-view: the error heat scale. Green at or below the threshold, through yellow, to red at ten times the
// threshold, log-spaced in between (errors span decades). The C++ and GLSL versions must stay identical.
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>

namespace animz::view {

inline constexpr glm::vec3 kHeatGreen{0.18f, 0.80f, 0.25f};
inline constexpr glm::vec3 kHeatYellow{1.00f, 0.85f, 0.10f};
inline constexpr glm::vec3 kHeatRed{0.92f, 0.10f, 0.08f};

// Position on the scale: 0 at or below threshold, 1 at ten times it or more.
inline float heat_position(double error, double threshold) {
  if (!(error > threshold)) return 0.0f;
  return float(std::clamp(std::log10(error / threshold), 0.0, 1.0));
}

inline glm::vec3 heat_color_at(float s) {
  return s < 0.5f ? glm::mix(kHeatGreen, kHeatYellow, s * 2.0f) : glm::mix(kHeatYellow, kHeatRed, s * 2.0f - 1.0f);
}

inline glm::vec3 heat_color(double error, double threshold) { return heat_color_at(heat_position(error, threshold)); }

// The same, for shaders.
inline constexpr const char* kHeatGlsl = R"(
const vec3 kHeatGreen = vec3(0.18, 0.80, 0.25);
const vec3 kHeatYellow = vec3(1.00, 0.85, 0.10);
const vec3 kHeatRed = vec3(0.92, 0.10, 0.08);
vec3 heat_color(float error, float threshold) {
  float s = error > threshold ? clamp(log(error / threshold) / log(10.0), 0.0, 1.0) : 0.0;
  return s < 0.5 ? mix(kHeatGreen, kHeatYellow, s * 2.0) : mix(kHeatYellow, kHeatRed, s * 2.0 - 1.0);
}
)";

}  // namespace animz::view

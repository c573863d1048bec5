// Lights for the Phong tracer: directional or point, with colour and intensity.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "scenes/camera.h"

namespace skinray {

struct Light {
  enum class Kind { kDirectional, kPoint } kind = Kind::kDirectional;
  glm::vec3 direction{0.0f, -1.0f, 0.0f};  // directional: where the light travels (unit)
  glm::vec3 position{0.0f};                // point
  glm::vec3 color{1.0f};                   // linear radiance scale
  bool casts_shadows = true;
};

// Key light near the camera (visible highlights), a fill, and a rim light behind the character,
// placed relative to the camera and the box [lo, hi].
std::vector<Light> default_lights(const Camera& camera, glm::vec3 lo, glm::vec3 hi);

}  // namespace skinray

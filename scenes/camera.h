// A pinhole camera framed on a bounding box.
#pragma once

#include <glm/glm.hpp>

namespace skinray {

struct Camera {
  glm::vec3 position{0.0f, 0.0f, 5.0f};
  glm::vec3 forward{0.0f, 0.0f, -1.0f};  // unit
  glm::vec3 right{1.0f, 0.0f, 0.0f};     // unit
  glm::vec3 up{0.0f, 1.0f, 0.0f};        // unit
  float vertical_fov_deg = 30.0f;
  float aspect = 1.0f;  // width / height
  // Primary ray direction (unit) through the image point (u, v) in [0,1]^2, v down.
  glm::vec3 ray_direction(float u, float v) const;
};

struct CameraFraming {
  float azimuth_deg = 30.0f;    // around +Y, 0 looks along -Z
  float elevation_deg = 15.0f;  // above the horizon
  float vertical_fov_deg = 30.0f;
  float margin = 1.08f;  // > 1 leaves room around the box
};

// The camera at `framing`'s angles that sees the whole box [lo, hi] at the given aspect.
Camera frame_camera(glm::vec3 lo, glm::vec3 hi, float aspect, const CameraFraming& framing = {});

}  // namespace skinray

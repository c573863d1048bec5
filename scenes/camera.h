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
  // The part of the field of view the image shows, in [0,1]^2 coordinates of the whole field
  // (x right, y down): a close-up is a window of its full view, from the same eye through the
  // same rays, so that its highlights are the full view's. The whole field by default; `aspect`
  // stays the whole field's.
  glm::vec2 window_lo{0.0f}, window_hi{1.0f};
  // Primary ray direction (unit) through the image point (u, v) in [0,1]^2, v down.
  glm::vec3 ray_direction(float u, float v) const;
};

// The primary rays of a width x height image of `camera`, with the per-image work (the tangent
// of the field of view, the steps per pixel) done once: direction(px, py) for the image point at
// pixel coordinates (px, py), (0, 0) the top-left corner, (width, height) the bottom-right.
class PixelRays {
 public:
  PixelRays(const Camera& camera, int width, int height);
  glm::vec3 direction(float px, float py) const {
    return glm::normalize(corner_ + (px * inv_width_) * step_u_ + (py * inv_height_) * step_v_);
  }

 private:
  glm::vec3 step_u_, step_v_, corner_;
  float inv_width_, inv_height_;
};

// Where the point `p` appears in a width x height image of `camera` (of its window): (x, y) in
// the pixel coordinates PixelRays takes ((0, 0) the top-left corner), z its depth along
// camera.forward (x and y mean nothing when z <= 0: the point is behind the eye).
glm::vec3 project_to_pixels(const Camera& camera, glm::vec3 p, int width, int height);

struct CameraFraming {
  float azimuth_deg = 30.0f;    // around +Y, 0 looks along -Z
  float elevation_deg = 15.0f;  // above the horizon
  float vertical_fov_deg = 30.0f;
  float margin = 1.08f;  // > 1 leaves room around the box
};

// The directions of a camera at `framing`'s angles: what it looks along, its right and up, and
// the unit vector from what it looks at back to it (-forward).
struct CameraAxes {
  glm::vec3 forward, right, up, to_camera;
};
CameraAxes camera_axes(const CameraFraming& framing);

// The camera at `framing`'s angles (camera_axes) that sees the whole box [lo, hi] at the given
// aspect.
Camera frame_camera(glm::vec3 lo, glm::vec3 hi, float aspect, const CameraFraming& framing = {});

}  // namespace skinray

#include "scenes/camera.h"

#include <algorithm>
#include <cmath>

namespace skinray {

glm::vec3 Camera::ray_direction(float u, float v) const {
  return PixelRays(*this, 1, 1).direction(u, v);
}

PixelRays::PixelRays(const Camera& camera, int width, int height)
    : inv_width_(1.0f / float(width)), inv_height_(1.0f / float(height)) {
  const float half_height = std::tan(glm::radians(camera.vertical_fov_deg) * 0.5f);
  // The whole field's steps, then the window's share of them.
  const glm::vec3 field_u = 2.0f * half_height * camera.aspect * camera.right;
  const glm::vec3 field_v = -2.0f * half_height * camera.up;
  const glm::vec2 lo = camera.window_lo, size = camera.window_hi - camera.window_lo;
  step_u_ = size.x * field_u;
  step_v_ = size.y * field_v;
  corner_ = camera.forward + (lo.x - 0.5f) * field_u + (lo.y - 0.5f) * field_v;
}

glm::vec3 project_to_pixels(const Camera& camera, glm::vec3 p, int width, int height) {
  // The inverse of PixelRays: direction ~ forward + (x / width - 1/2) step_u + (y / height - 1/2)
  // step_v.
  const glm::vec3 d = p - camera.position;
  const float z = glm::dot(d, camera.forward);
  const float half_height = std::tan(glm::radians(camera.vertical_fov_deg) * 0.5f);
  const float sx = glm::dot(d, camera.right) / (z * half_height * camera.aspect);
  const float sy = glm::dot(d, camera.up) / (z * half_height);
  const glm::vec2 field(0.5f + 0.5f * sx, 0.5f - 0.5f * sy);  // in the whole field, [0,1]^2
  const glm::vec2 in_window = (field - camera.window_lo) / (camera.window_hi - camera.window_lo);
  return {in_window.x * float(width), in_window.y * float(height), z};
}

CameraAxes camera_axes(const CameraFraming& framing) {
  const float azimuth = glm::radians(framing.azimuth_deg);
  const float elevation = glm::radians(std::clamp(framing.elevation_deg, -89.0f, 89.0f));
  // Azimuth 0 puts the camera on +Z looking along -Z; positive azimuth turns it about +Y.
  CameraAxes axes;
  axes.to_camera = glm::vec3(std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
                             std::cos(azimuth) * std::cos(elevation));
  axes.forward = -axes.to_camera;
  axes.right = glm::normalize(glm::cross(axes.forward, glm::vec3(0.0f, 1.0f, 0.0f)));
  axes.up = glm::cross(axes.right, axes.forward);
  return axes;
}

Camera frame_camera(glm::vec3 lo, glm::vec3 hi, float aspect, const CameraFraming& framing) {
  Camera camera;
  camera.vertical_fov_deg = framing.vertical_fov_deg;
  camera.aspect = aspect > 0.0f ? aspect : 1.0f;
  const CameraAxes axes = camera_axes(framing);
  const glm::vec3 to_camera = axes.to_camera;
  camera.forward = axes.forward;
  camera.right = axes.right;
  camera.up = axes.up;

  // The nearest distance from the box centre at which every corner is inside the view cone
  // shrunk by the margin: |x| / (d + z) <= tan(half fov) / margin for each corner (x, y, z)
  // in camera axes (z towards the camera).
  const glm::vec3 center = 0.5f * (lo + hi);
  const float margin = std::max(framing.margin, 1.0f);
  const float tan_v = std::tan(glm::radians(camera.vertical_fov_deg) * 0.5f) / margin;
  const float tan_h = tan_v * camera.aspect;
  float distance = 0.0f;
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec3 p(corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z);
    const glm::vec3 d = p - center;
    const float x = glm::dot(d, camera.right), y = glm::dot(d, camera.up);
    const float z = glm::dot(d, to_camera);
    distance = std::max({distance, std::abs(x) / tan_h + z, std::abs(y) / tan_v + z});
  }
  const float extent = glm::length(hi - lo);
  if (distance <= 0.0f) distance = extent > 0.0f ? extent : 1.0f;  // a point: any distance
  camera.position = center + distance * to_camera;
  return camera;
}

}  // namespace skinray

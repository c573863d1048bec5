#include "renderer/figures/close_up_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace skinray {

namespace {

std::array<glm::vec3, 8> corners(const Bounds& box) {
  std::array<glm::vec3, 8> points;
  for (int c = 0; c < 8; ++c)
    points[c] = {c & 1 ? box.hi.x : box.lo.x, c & 2 ? box.hi.y : box.lo.y,
                 c & 4 ? box.hi.z : box.lo.z};
  return points;
}

}  // namespace

FrameView close_up_view(const FrameView& full, const Bounds& region, float margin) {
  FrameView view = full;  // the lights, unchanged
  Camera& camera = view.camera;
  const glm::vec3 to_center = region.center() - camera.position;
  if (glm::length(to_center) <= 0.0f) return full;
  camera.forward = glm::normalize(to_center);
  // Upright as frame_camera makes it, unless looking (nearly) straight up or down.
  const glm::vec3 right = glm::cross(camera.forward, glm::vec3(0.0f, 1.0f, 0.0f));
  camera.right = glm::length(right) > 1e-4f ? glm::normalize(right) : full.camera.right;
  camera.up = glm::cross(camera.right, camera.forward);

  // tan(half fov) must hold |y| / z and |x| / (z aspect) of every corner, times the margin.
  float needed = 0.0f;
  for (const glm::vec3& p : corners(region)) {
    const glm::vec3 d = p - camera.position;
    const float z = glm::dot(d, camera.forward);
    if (z <= 0.0f) return full;  // the eye is inside (or beside) the box: keep the full view
    needed = std::max({needed, std::abs(glm::dot(d, camera.up)) / z,
                       std::abs(glm::dot(d, camera.right)) / (z * camera.aspect)});
  }
  const float fov = 2.0f * glm::degrees(std::atan(needed * std::max(margin, 1.0f)));
  camera.vertical_fov_deg = std::clamp(fov, 0.01f, full.camera.vertical_fov_deg);
  return view;
}

std::optional<PanelRect> region_on_image(const Camera& camera, const Bounds& region, int width,
                                         int height) {
  glm::vec2 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  for (const glm::vec3& p : corners(region)) {
    const glm::vec3 q = project_to_pixels(camera, p, width, height);
    if (q.z <= 0.0f) return std::nullopt;
    lo = glm::min(lo, glm::vec2(q)), hi = glm::max(hi, glm::vec2(q));
  }
  // Clamped while still float: a corner just in front of the eye projects far outside, beyond
  // what an int holds.
  const glm::vec2 size{float(width), float(height)};
  lo = glm::clamp(lo, glm::vec2(0.0f), size), hi = glm::clamp(hi, glm::vec2(0.0f), size);
  const int x0 = int(std::floor(lo.x)), y0 = int(std::floor(lo.y));
  const int x1 = int(std::ceil(hi.x)), y1 = int(std::ceil(hi.y));
  if (x1 <= x0 || y1 <= y0) return std::nullopt;
  return PanelRect{x0, y0, x1 - x0, y1 - y0};
}

}  // namespace skinray

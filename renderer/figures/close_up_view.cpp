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

CloseUpFrame close_up_frame(const FrameView& full, int width, int height, glm::vec2 lo,
                            glm::vec2 hi, float margin) {
  const glm::vec2 full_size{float(width), float(height)};
  const float larger = std::max(full_size.x, full_size.y);
  const glm::vec2 center = 0.5f * (lo + hi);
  glm::vec2 size = glm::max(hi - lo, glm::vec2(0.0f)) * std::max(margin, 1.0f) +
                   glm::vec2(larger / 20.0f);  // a fortieth on each side
  size = glm::max(size, glm::vec2(larger / 16.0f));

  size = glm::min(size, full_size);  // never wider than the full view: a close-up zooms in

  CloseUpFrame frame;
  frame.width = width;
  // The panel's height follows the rectangle's shape, from a third of the width (a landscape
  // strip) to the full view's height; the rectangle is then widened or heightened to the
  // panel's shape, never narrowed, so nothing asked for is cut off, and within the full view.
  const float shaped = float(width) * size.y / size.x;
  const float panel_height =
      std::clamp(shaped, std::min(float(width) / 3.0f, full_size.y), full_size.y);
  if (size.x / size.y < float(width) / panel_height)
    size.x = std::min(full_size.x, size.y * float(width) / panel_height);
  else
    size.y = std::min(full_size.y, size.x * panel_height / float(width));
  // The window's own shape in whole pixels, and the window grown to the rounded shape, so that
  // the close-up is not stretched (but for a window as large as the full view).
  frame.height =
      std::clamp(int(std::lround(float(width) * size.y / size.x)), 1, std::max(1, height));
  const float rounded = float(frame.width) / float(frame.height);
  if (size.x / size.y > rounded)
    size.y = std::min(full_size.y, size.x / rounded);
  else
    size.x = std::min(full_size.x, size.y * rounded);
  glm::vec2 corner = center - 0.5f * size;
  for (int axis = 0; axis < 2; ++axis)  // inside the full view
    corner[axis] = std::clamp(corner[axis], 0.0f, full_size[axis] - size[axis]);
  frame.window_lo = corner, frame.window_hi = corner + size;
  // The outline drawn: the window's pixels, rounded outwards.
  const int x0 = int(std::floor(corner.x)), y0 = int(std::floor(corner.y));
  const int x1 = int(std::ceil(corner.x + size.x)), y1 = int(std::ceil(corner.y + size.y));
  frame.mark = PanelRect{x0, y0, std::max(1, x1 - x0), std::max(1, y1 - y0)};

  frame.view = full;  // the eye, the axes and the lights, unchanged
  const Camera& outer = full.camera;
  const glm::vec2 outer_size = outer.window_hi - outer.window_lo;
  frame.view.camera.window_lo = outer.window_lo + frame.window_lo / full_size * outer_size;
  frame.view.camera.window_hi = outer.window_lo + frame.window_hi / full_size * outer_size;
  return frame;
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

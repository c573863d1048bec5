#include "renderer/figures/panel_size.h"

#include <algorithm>
#include <cmath>

namespace skinray {

double projected_aspect(const Bounds& bounds, const CameraFraming& framing,
                        std::span<const float> azimuths_deg) {
  if (bounds.empty()) return 1.0;
  const float single = framing.azimuth_deg;
  if (azimuths_deg.empty()) azimuths_deg = std::span(&single, 1);
  double width = 0.0, height = 0.0;
  for (float azimuth : azimuths_deg) {
    CameraFraming direction = framing;
    direction.azimuth_deg = azimuth;
    // Only the camera's axes are used: they do not depend on the distance or the aspect.
    const Camera camera = frame_camera(bounds.lo, bounds.hi, 1.0f, direction);
    double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec3 p(corner & 1 ? bounds.hi.x : bounds.lo.x,
                        corner & 2 ? bounds.hi.y : bounds.lo.y,
                        corner & 4 ? bounds.hi.z : bounds.lo.z);
      const double x = glm::dot(p, camera.right), y = glm::dot(p, camera.up);
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
      lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    }
    width = std::max(width, hi_x - lo_x);
    height = std::max(height, hi_y - lo_y);
  }
  if (!(width > 0.0) || !(height > 0.0)) return 1.0;
  return std::clamp(width / height, kMinPanelAspect, kMaxPanelAspect);
}

PanelSize auto_panel_size(const Bounds& bounds, const CameraFraming& framing,
                          std::span<const float> azimuths_deg, int pixels) {
  const double aspect = projected_aspect(bounds, framing, azimuths_deg);
  const double height = std::sqrt(double(std::max(pixels, 4)) / aspect);
  auto even = [](double side) { return std::max(2, 2 * int(std::lround(side / 2.0))); };
  return {even(height * aspect), even(height)};
}

}  // namespace skinray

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
    const CameraAxes camera = camera_axes(direction);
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

std::size_t max_auto_panel_pixels() {
  // Sides a = r b and b = sqrt(P / r) round up by at most 1 each: (a + 1)(b + 1) = P + a + b + 1,
  // and a + b = sqrt(P) (sqrt(r) + 1 / sqrt(r)) is largest at the widest or tallest shape.
  const double s = std::sqrt(kMaxPanelAspect);
  const double sides = std::sqrt(double(kAutoPanelPixels)) * (s + 1.0 / s);
  return std::size_t(kAutoPanelPixels) + std::size_t(std::ceil(sides)) + 1;
}

RenderSettings sized_settings(const RenderSettings& settings, const Bounds& bounds,
                              std::span<const float> azimuths_deg) {
  RenderSettings sized = settings;
  if (settings.auto_size) {
    const PanelSize size = auto_panel_size(bounds, settings.framing, azimuths_deg);
    sized.width = size.width, sized.height = size.height;
  }
  return sized;
}

}  // namespace skinray

// Colour maps as lookup tables (linear RGB): viridis (matplotlib, through OpenImageIO's built-in
// table) for angle errors, and a diverging blue-white-red map for signed differences.
#pragma once

#include <array>
#include <span>

#include <glm/glm.hpp>

namespace skinray {

class Colormap {
 public:
  static constexpr int kSize = 256;
  // `name`: any OpenImageIO map ("viridis", "inferno", "magma", "plasma", "turbo").
  explicit Colormap(const char* name = "viridis");
  // ColorBrewer's RdBu (11 classes, interpolated in sRGB) reversed: dark blue at 0, near white
  // at 0.5, dark red at 1. For signed differences: negative (darker) blue, positive red.
  static Colormap diverging();
  // Linear RGB of t in [0, 1] (clamped), linearly interpolated between table entries.
  glm::vec3 operator()(float t) const;

 private:
  // The table from evenly spaced sRGB knots, interpolated by OpenImageIO's colour map.
  explicit Colormap(std::span<const glm::vec3> srgb_knots);
  void sample_ramp(const char* name, std::span<const glm::vec3> srgb_knots);

  std::array<glm::vec3, kSize> table_{};
};

}  // namespace skinray

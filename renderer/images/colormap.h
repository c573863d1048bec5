// Colour maps as lookup tables (linear RGB): viridis (matplotlib's, as OpenImageIO's built-in
// table gives it) for angle errors, and a diverging blue-white-red map for signed differences.
//
// The tables are OpenImageIO's ImageBufAlgo::color_map of an even ramp, computed once at build
// time (colormap_tables_tool.cpp writes colormap_tables.h), so that shading needs no image
// library at run time: it goes on while OpenImageIO still loads (image_library.h).
#pragma once

#include <array>
#include <span>

#include <glm/glm.hpp>

namespace skinray {

// ColorBrewer's RdBu, 11 classes (colorbrewer2.org), from its blue end, as sRGB 0xRRGGBB: the
// knots of Colormap::diverging().
inline constexpr unsigned kRdBuKnots[] = {0x053061, 0x2166ac, 0x4393c3, 0x92c5de,
                                          0xd1e5f0, 0xf7f7f7, 0xfddbc7, 0xf4a582,
                                          0xd6604d, 0xb2182b, 0x67001f};

class Colormap {
 public:
  static constexpr int kSize = 256;
  // Viridis.
  Colormap();
  // RdBu interpolated in sRGB, reversed: dark blue at 0, near white at 0.5, dark red at 1. For
  // signed differences: negative (darker) blue, positive red.
  static Colormap diverging();
  // Linear RGB of t in [0, 1] (clamped), linearly interpolated between table entries.
  glm::vec3 operator()(float t) const;
  std::span<const glm::vec3, kSize> table() const { return table_; }

 private:
  std::array<glm::vec3, kSize> table_{};
};

}  // namespace skinray

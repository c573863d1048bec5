#include "renderer/images/error_colours.h"

#include <stdexcept>

#include "renderer/images/colormap.h"
#include "renderer/images/image.h"
#include "renderer/images/image_output.h"

namespace skinray {

std::vector<std::array<uint8_t, 3>> error_colours_srgb8(std::span<const float> angles_deg,
                                                        float error_max_deg) {
  if (!(error_max_deg > 0.0f)) throw std::invalid_argument("error_colours_srgb8: no scale");
  static const Colormap colormap;
  const float scale = 1.0f / error_max_deg;  // as the error views scale: angle * (1 / top)
  // One row of pixels, so that the colours go through the stills' own encoder.
  Image row(static_cast<int>(angles_deg.size()), 1);
  for (std::size_t i = 0; i < angles_deg.size(); ++i)
    row.pixels[i] = colormap(angles_deg[i] * scale);
  const Srgb8Pixels codes = encode_srgb8(row);
  std::vector<std::array<uint8_t, 3>> colours(angles_deg.size());
  for (std::size_t i = 0; i < colours.size(); ++i)
    colours[i] = {codes[3 * i], codes[3 * i + 1], codes[3 * i + 2]};
  return colours;
}

}  // namespace skinray

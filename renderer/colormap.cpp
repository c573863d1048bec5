#include "renderer/colormap.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "renderer/image.h"
#include "renderer/image_library.h"

namespace skinray {

Colormap::Colormap(const char* name) {
  sample_ramp(name, {});
}

Colormap::Colormap(std::span<const glm::vec3> srgb_knots) {
  sample_ramp(nullptr, srgb_knots);
}

Colormap Colormap::diverging() {
  // colorbrewer2.org RdBu, 11 classes, from its blue end.
  static constexpr unsigned kRdBu[] = {0x053061, 0x2166ac, 0x4393c3, 0x92c5de, 0xd1e5f0, 0xf7f7f7,
                                       0xfddbc7, 0xf4a582, 0xd6604d, 0xb2182b, 0x67001f};
  std::vector<glm::vec3> knots;
  for (unsigned rgb : kRdBu)
    knots.emplace_back(float(rgb >> 16) / 255.0f, float((rgb >> 8) & 0xff) / 255.0f,
                       float(rgb & 0xff) / 255.0f);
  return Colormap(knots);
}

void Colormap::sample_ramp(const char* name, std::span<const glm::vec3> srgb_knots) {
  // OpenImageIO's named tables hold linear values (viridis at 0 is 0.058, 0.0008, 0.114:
  // matplotlib's #440154 decoded from sRGB); knots given in sRGB are decoded after the lookup.
  if (!image_library().color_map(name ? name : "", srgb_knots, table_))
    throw std::invalid_argument(std::string("unknown colour map '") + (name ? name : "knots") +
                                "'");
  if (!name)
    for (glm::vec3& value : table_) value = srgb_to_linear(value);
}

glm::vec3 Colormap::operator()(float t) const {
  if (!(t > 0.0f)) t = 0.0f;  // also NaN
  const float x = std::min(t, 1.0f) * float(kSize - 1);
  const int i = std::min(int(x), kSize - 2);
  const float a = x - float(i);
  return (1.0f - a) * table_[i] + a * table_[i + 1];
}

}  // namespace skinray

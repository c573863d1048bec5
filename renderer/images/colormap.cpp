#include "renderer/images/colormap.h"

#include <algorithm>

#include "colormap_tables.h"  // generated at build time (colormap_tables_tool.cpp)
#include "renderer/images/image.h"

namespace skinray {

namespace {

std::array<glm::vec3, Colormap::kSize> to_table(const float (&rgb)[Colormap::kSize][3]) {
  std::array<glm::vec3, Colormap::kSize> table;
  for (int i = 0; i < Colormap::kSize; ++i) table[i] = {rgb[i][0], rgb[i][1], rgb[i][2]};
  return table;
}

}  // namespace

// OpenImageIO's named tables hold linear values (viridis at 0 is 0.058, 0.0008, 0.114:
// matplotlib's #440154 decoded from sRGB); the RdBu knots are sRGB, decoded after the lookup.
Colormap::Colormap() : table_(to_table(generated::kViridis)) {}

Colormap Colormap::diverging() {
  Colormap map;
  map.table_ = to_table(generated::kRdBuSrgb);
  for (glm::vec3& value : map.table_) value = srgb_to_linear(value);
  return map;
}

glm::vec3 Colormap::operator()(float t) const {
  if (!(t > 0.0f)) t = 0.0f;  // also NaN
  const float x = std::min(t, 1.0f) * float(kSize - 1);
  const int i = std::min(int(x), kSize - 2);
  const float a = x - float(i);
  return (1.0f - a) * table_[i] + a * table_[i + 1];
}

}  // namespace skinray

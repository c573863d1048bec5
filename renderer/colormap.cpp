#include "renderer/colormap.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

namespace skinray {

Colormap::Colormap(const char* name) {
  // A ramp 0..1 through OpenImageIO's map; its tables hold linear values (viridis at 0 is
  // 0.058, 0.0008, 0.114: matplotlib's #440154 decoded from sRGB).
  OIIO::ImageBuf ramp(OIIO::ImageSpec(kSize, 1, 1, OIIO::TypeDesc::FLOAT));
  for (int i = 0; i < kSize; ++i) {
    const float t = float(i) / float(kSize - 1);
    ramp.setpixel(i, 0, &t, 1);
  }
  const OIIO::ImageBuf mapped = OIIO::ImageBufAlgo::color_map(ramp, 0, name);
  if (mapped.has_error() || mapped.nchannels() < 3)
    throw std::invalid_argument(std::string("unknown colour map '") + name + "'");
  for (int i = 0; i < kSize; ++i) {
    float rgb[3];
    mapped.getpixel(i, 0, rgb, 3);
    table_[i] = glm::vec3(rgb[0], rgb[1], rgb[2]);
  }
}

glm::vec3 Colormap::operator()(float t) const {
  if (!(t > 0.0f)) t = 0.0f;  // also NaN
  const float x = std::min(t, 1.0f) * float(kSize - 1);
  const int i = std::min(int(x), kSize - 2);
  const float a = x - float(i);
  return (1.0f - a) * table_[i] + a * table_[i + 1];
}

}  // namespace skinray

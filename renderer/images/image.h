// A linear RGB float image: what the tracer produces and the layouts compose. Converted to
// OpenImageIO only at the edges (text, output).
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/images/huge_page_allocator.h"
#include "skinning/texture_sampling.h"

namespace skinray {

struct Image {
  int width = 0, height = 0;
  // Linear RGB, row-major, top row first.
  std::vector<glm::vec3, HugePageAllocator<glm::vec3>> pixels;

  Image() = default;
  Image(int w, int h, glm::vec3 fill = glm::vec3(0.0f))
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, fill) {}
  glm::vec3& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  const glm::vec3& at(int x, int y) const {
    return pixels[static_cast<std::size_t>(y) * width + x];
  }
};

// The sRGB transfer curve (IEC 61966-2-1), per channel (srgb_to_linear(float) is in
// skinning/texture_sampling.h, which decodes textures).
inline float linear_to_srgb(float c) {
  c = c < 0.0f ? 0.0f : (c > 1.0f ? 1.0f : c);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}
inline glm::vec3 srgb_to_linear(glm::vec3 c) {
  return {srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z)};
}
inline glm::vec3 linear_to_srgb(glm::vec3 c) {
  return {linear_to_srgb(c.x), linear_to_srgb(c.y), linear_to_srgb(c.z)};
}

}  // namespace skinray

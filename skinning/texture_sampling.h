// Texture lookups on a Character's decoded textures, for shading (renderer/) and for the
// statistics of normal-mapped normals at the vertices (angle_error.h): one bilinear sampler.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/character.h"

namespace skinray {

struct PreparedCharacter;

// The sRGB transfer curve (IEC 61966-2-1), inverted: an encoded channel to linear light.
inline float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// 8-bit texel values as floats: sRGB-decoded (colour) or linear (data: normal maps).
struct ByteToFloat {
  std::array<float, 256> value{};
  explicit ByteToFloat(bool srgb) {
    for (int i = 0; i < 256; ++i)
      value[i] = srgb ? srgb_to_linear(float(i) / 255.0f) : float(i) / 255.0f;
  }
};

// True when `texture` holds its pixels (decoded: width * height * channels bytes).
inline bool has_pixels(const Texture& texture) {
  return texture.width > 0 && texture.height > 0 && texture.channels > 0 &&
         texture.pixels.size() >= std::size_t(texture.width) * texture.height * texture.channels;
}

// Bilinear lookup with repeat wrapping (glTF's default sampler), texel centres at +0.5, the
// bytes read through `table`. The texture must be decoded (pixels width * height * channels).
inline glm::vec3 sample_texture(const Texture& texture, glm::vec2 uv, const ByteToFloat& table) {
  // Wrapped to [0, 1) first: a huge (finite) uv would overflow the conversion to long below.
  uv -= glm::floor(uv);
  const float fx = uv.x * float(texture.width) - 0.5f;
  const float fy = uv.y * float(texture.height) - 0.5f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  const float ax = fx - x0f, ay = fy - y0f;
  // Texel indices are in range but at the edges: no 64-bit divisions for the common case.
  auto wrap = [](long i, int n) { return i >= 0 && i < n ? int(i) : int(((i % n) + n) % n); };
  const int x0 = wrap(long(x0f), texture.width), x1 = wrap(long(x0f) + 1, texture.width);
  const int y0 = wrap(long(y0f), texture.height), y1 = wrap(long(y0f) + 1, texture.height);
  const int c = texture.channels;
  auto texel = [&](int x, int y) {
    const uint8_t* p = &texture.pixels[(std::size_t(y) * texture.width + x) * c];
    return c >= 3 ? glm::vec3(table.value[p[0]], table.value[p[1]], table.value[p[2]])
                  : glm::vec3(table.value[p[0]]);
  };
  return (1 - ay) * ((1 - ax) * texel(x0, y0) + ax * texel(x1, y0)) +
         ay * ((1 - ax) * texel(x0, y1) + ax * texel(x1, y1));
}

// The decoded normal map part p shades with: its material's (Material::normal_texture, RGB or
// RGBA), where the part has the map's texture coordinates and a rest tangent frame (not flat
// shaded). Null otherwise.
const Texture* part_normal_map(const PreparedCharacter& prepared, std::size_t p);

// The rest tangent-space texel (decode_normal_texel of the bilinear sample, with the material's
// scale) at each prepared vertex's texture coordinates of part p; empty without a normal map.
std::vector<glm::vec3> vertex_normal_map_texels(const PreparedCharacter& prepared, std::size_t p);

}  // namespace skinray

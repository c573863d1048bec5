// Normal-map texels and the two ways of posing them (skinning/README.md, "Normal maps"): the
// engines' `tbn` (the texel in the method's posed orthonormal frame) and the exact mapping
// cof(J) m', the true transform of a surface normal under the skinning map. One definition for
// the skinning job, the shading, the statistics and the tests.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace skinray {

// How a normal-map texel becomes a posed normal.
enum class NormalMapTransform {
  kExact,  // exact's normals by cof(J) m', every other method by tbn (the default)
  kTbn,    // every method, exact included, by tbn: what engines do
};

// A texel's channels (r, g, b) in [0, 1], linear, to the rest tangent-space normal (x, y, z):
// 2c - 1, x and y times the material's scale (glTF normalTexture.scale), normalized. A texel
// that normalizes to nothing (scale 0 on a flat texel cannot: z stays) gives (0, 0, 1).
inline glm::vec3 decode_normal_texel(glm::vec3 rgb, float scale) {
  glm::vec3 n = 2.0f * rgb - 1.0f;
  n.x *= scale, n.y *= scale;
  const float length = glm::length(n);
  return length > 0.0f ? n / length : glm::vec3(0.0f, 0.0f, 1.0f);
}

// The other way, at scale 1: one coordinate of a unit tangent-space normal to its 8-bit
// channel, round((c + 1) 127.5) (for making normal maps: the built-ins, the tests).
inline uint8_t encode_normal_channel(double c) {
  return static_cast<uint8_t>(std::lround((c + 1.0) * 127.5));
}

// tbn: the texel in the frame (T, B, N) a method gives, with N its unit normal, T its tangent
// (made orthogonal to N here, as engines' shaders do) and B = w (N x T), w the rest handedness.
// Not normalized: callers normalize (or compare directions). N = 0 gives 0; a T with nothing
// off N gives N.
inline glm::vec3 tbn_normal(glm::vec3 texel, glm::vec3 normal, glm::vec3 tangent, float w) {
  if (normal == glm::vec3(0.0f)) return normal;  // no normal: callers fall back to the geometry
  const glm::vec3 t = tangent - glm::dot(tangent, normal) * normal;
  const float length = glm::length(t);
  if (!(length > 0.0f)) return normal;  // no frame: the unperturbed normal
  const glm::vec3 tt = t / length;
  return texel.x * tt + texel.y * (w * glm::cross(normal, tt)) + texel.z * normal;
}

// The exact mapping's per-vertex data: cof(J) applied to the rest frame's t, s = n' x t and n'
// (cof(J) (a x b) = (J a) x (J b); no inverse). From the posed J t, J s and J n'.
struct CofactorColumns {
  glm::vec3 t, s, n;
};
inline CofactorColumns cofactor_columns(glm::vec3 jt, glm::vec3 js, glm::vec3 jn) {
  // t = s x n', s = n' x t, n' = t x s for the orthonormal right-handed (t, s, n').
  return {glm::cross(js, jn), glm::cross(jn, jt), glm::cross(jt, js)};
}

// The exact mapping: m = cof(J) m', m' = x t + y b + z n' with b = w s. Not normalized.
inline glm::vec3 cofactor_normal(glm::vec3 texel, const CofactorColumns& cof, float w) {
  return texel.x * cof.t + texel.y * (w * cof.s) + texel.z * cof.n;
}

}  // namespace skinray

// The two ways of posing a normal-map texel (skinning/normal_map.h) against their definitions:
// the exact mapping is det(J) J^-T m' for any J and either handedness; tbn equals it for a
// rotation (where the frame alone is right) and not for a shear; a texel decodes as glTF says.
#include <random>

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include "skinning/normal_map.h"
#include "skinning/rest_preparation.h"

namespace skinray {
namespace {

glm::dvec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
}

// A rest frame (t, b, n') of handedness w and a texel; m' = x t + y b + z n'.
struct RestFrame {
  glm::dvec3 n, t, s;  // s = n x t
  float w;
  glm::dvec3 texel;
  glm::dvec3 rest_normal() const { return texel.x * t + texel.y * (double(w) * s) + texel.z * n; }
};

RestFrame random_frame(std::mt19937& rng, float w) {
  RestFrame f;
  f.n = random_unit(rng);
  const TangentFrame base = tangent_frame(glm::vec3(f.n));
  const double angle = std::uniform_real_distribution<double>(0.0, 6.28)(rng);
  f.t = std::cos(angle) * glm::dvec3(base.t1) + std::sin(angle) * glm::dvec3(base.t2);
  f.t = glm::normalize(f.t - glm::dot(f.t, f.n) * f.n);
  f.s = glm::cross(f.n, f.t);
  f.w = w;
  f.texel = random_unit(rng);
  if (f.texel.z < 0) f.texel.z = -f.texel.z;
  return f;
}

glm::vec3 cofactor_mapping(const glm::dmat3& j, const RestFrame& f) {
  const CofactorColumns cof =
      cofactor_columns(glm::vec3(j * f.t), glm::vec3(j * f.s), glm::vec3(j * f.n));
  return cofactor_normal(glm::vec3(f.texel), cof, f.w);
}

TEST(NormalMap, CofactorMappingIsDetJTimesInverseTransposeForBothHandednesses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 200; ++trial) {
    glm::dmat3 j;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) j[c][r] = u(rng);
    if (std::abs(glm::determinant(j)) < 0.05) continue;
    for (float w : {1.0f, -1.0f}) {
      const RestFrame f = random_frame(rng, w);
      const glm::dvec3 expected =
          glm::determinant(j) * glm::transpose(glm::inverse(j)) * f.rest_normal();
      const glm::dvec3 got(cofactor_mapping(j, f));
      EXPECT_LT(glm::length(got - expected), 1e-4 * std::max(1.0, glm::length(expected)))
          << "trial " << trial << " w " << w;
    }
  }
}

TEST(NormalMap, TbnIsExactForARotationAndNotForAShear) {
  std::mt19937 rng(11);
  for (float w : {1.0f, -1.0f}) {
    const RestFrame f = random_frame(rng, w);
    // A rotation: the posed frame is the rotated frame, and tbn is the true normal.
    const glm::dvec3 axis = random_unit(rng);
    const double a = 1.1;
    const glm::dmat3 k(0, axis.z, -axis.y, -axis.z, 0, axis.x, axis.y, -axis.x, 0);
    const glm::dmat3 rotation = glm::dmat3(1.0) + std::sin(a) * k + (1 - std::cos(a)) * k * k;
    const glm::vec3 n(rotation * f.n), t(rotation * f.t);
    const glm::dvec3 tbn(tbn_normal(glm::vec3(f.texel), n, t, w));
    EXPECT_LT(glm::length(glm::normalize(tbn) -
                          glm::normalize(glm::dvec3(cofactor_mapping(rotation, f)))),
              1e-5);
    EXPECT_LT(glm::length(glm::normalize(tbn) - rotation * glm::normalize(f.rest_normal())), 1e-5);
    // A shear along t in the plane: the frame (orthonormalized) misses it, the cofactor does not.
    const glm::dmat3 shear = glm::dmat3(1.0) + 0.8 * glm::outerProduct(f.t, f.s);
    const glm::dvec3 sheared_n = glm::normalize(glm::cross(shear * f.t, shear * f.s));
    const glm::dvec3 tbn_shear(
        tbn_normal(glm::vec3(f.texel), glm::vec3(sheared_n), glm::vec3(shear * f.t), w));
    const glm::dvec3 exact = glm::normalize(glm::dvec3(cofactor_mapping(shear, f)));
    EXPECT_GT(glm::length(glm::normalize(tbn_shear) - exact), 1e-3);
    EXPECT_LT(
        glm::length(exact - glm::normalize(glm::transpose(glm::inverse(shear)) * f.rest_normal())),
        1e-5);
  }
}

TEST(NormalMap, TexelDecodingFollowsGltf) {
  // (128, 128, 255) / 255 is (almost) straight up; scale multiplies x and y before normalizing.
  const glm::vec3 flat = decode_normal_texel(glm::vec3(128, 128, 255) / 255.0f, 1.0f);
  EXPECT_NEAR(flat.z, 1.0f, 1e-4f);
  const glm::vec3 tilted = decode_normal_texel(glm::vec3(1.0f, 0.5f, 0.5f), 1.0f);
  EXPECT_NEAR(tilted.x, 1.0f / std::sqrt(1.0f + 0.0f), 1e-6f);  // (1, 0, 0)
  const glm::vec3 scaled = decode_normal_texel(glm::vec3(0.75f, 0.25f, 1.0f), 2.0f);
  const glm::vec3 expected = glm::normalize(glm::vec3(1.0f, -1.0f, 1.0f));
  EXPECT_LT(glm::length(scaled - expected), 1e-6f);
  // A flat texel under either transform is the frame's normal.
  const glm::vec3 n(0.0f, 0.6f, 0.8f), t(1.0f, 0.0f, 0.0f);
  EXPECT_LT(glm::length(tbn_normal({0, 0, 1}, n, t, -1.0f) - n), 1e-6f);
  // No normal: the unperturbed (zero) normal, so that shading falls back to the geometry.
  EXPECT_EQ(tbn_normal({0.3f, 0.2f, 0.9f}, glm::vec3(0.0f), t, 1.0f), glm::vec3(0.0f));
}

}  // namespace
}  // namespace skinray

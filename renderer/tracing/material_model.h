// How a part's material becomes Phong parameters (skinning/README.md, "Shading"): one uniform
// glossy material with the file's base colour (the default: a rough material has no highlight
// to compare), or the glTF metallic-roughness material mapped to Phong.
#pragma once

#include <algorithm>
#include <string_view>

#include <glm/glm.hpp>

#include "renderer/tracing/phong.h"

namespace skinray {

enum class MaterialModel {
  kUniform,  // kd' = kd, ks' = ks white, s: the settings'
  kGltf,     // from each material's metallicFactor and roughnessFactor (times its texture)
};

// "uniform" or "gltf"; parse_material_model throws InputError for any other name.
std::string_view material_model_name(MaterialModel model);
MaterialModel parse_material_model(std::string_view name);

// The glTF mapping's exponent range: roughness 0 is a mirror, which a Phong lobe cannot be.
constexpr float kMinGltfShininess = 1.0f, kMaxGltfShininess = 10000.0f;

// The Phong exponent of a glTF roughness: Beckmann alpha = roughness^2 matches the Blinn-Phong
// exponent 2 / alpha^2 - 2 (Walter et al. 2007), and a Phong lobe about (R.V)^(n/4) the
// Blinn-Phong (N.H)^n, so s = (2 / alpha^2 - 2) / 4, in [kMinGltfShininess, kMaxGltfShininess].
inline float gltf_shininess(float roughness) {
  const float alpha = std::max(roughness * roughness, 1e-4f);
  const float s = (2.0f / (alpha * alpha) - 2.0f) / 4.0f;
  return std::clamp(s, kMinGltfShininess, kMaxGltfShininess);
}

// The specular strength of exponent `s` when exponent `reference_s` has strength `ks`: a
// normalized Phong lobe, (s + 2) / (2 pi) (R.V)^s, keeps the light it reflects whatever s, so
// a rough material's highlight is broad and dim and a smooth one's small and bright.
inline float normalized_specular(float ks, float s, float reference_s) {
  return ks * (s + 2.0f) / (reference_s + 2.0f);
}

// The default: kd, white ks and s as given, whatever the material says.
inline PhongSurface uniform_surface(glm::vec3 color, float kd, float ks, float s) {
  return {color, kd, glm::vec3(ks), s};
}

// glTF's metallic-roughness material: a metal has no diffuse and a highlight tinted by its base
// colour, a dielectric the uniform material's white highlight; roughness sets the exponent
// (gltf_shininess), and the strength keeps the uniform material's energy (normalized_specular,
// with the uniform exponent `reference_s` as the reference): kd' = kd (1 - m),
// ks' = ks_n mix(1, C, m).
inline PhongSurface gltf_surface(glm::vec3 color, float metallic, float roughness, float kd,
                                 float ks, float reference_s) {
  const float m = std::clamp(metallic, 0.0f, 1.0f);
  const float s = gltf_shininess(std::clamp(roughness, 0.0f, 1.0f));
  return {color, kd * (1.0f - m),
          normalized_specular(ks, s, reference_s) * glm::mix(glm::vec3(1.0f), color, m), s};
}

}  // namespace skinray

// Phong shading of one surface point (skinning/README.md, "Shading"):
//   I = ka C + sum_l vis_l Lc_l (kd C max(0, N.L) + ks max(0, R.V)^s),  R = reflect(-L, N).
#pragma once

#include <cmath>
#include <span>

#include <glm/glm.hpp>

#include "renderer/tracing/render_settings.h"
#include "scenes/lights.h"

namespace skinray {

// The R.V under which ks (R.V)^s < 1/8192, a tenth of the 1/255 an 8-bit image resolves: the
// specular term is skipped there.
inline float specular_cutoff(const ShadingSettings& s) {
  if (s.specular <= 0.0f) return 2.0f;  // never
  return s.shininess > 0.0f ? std::pow(1.0f / (8192.0f * s.specular), 1.0f / s.shininess) : 0.0f;
}

// Unit direction from `point` towards the light.
inline glm::vec3 direction_to_light(const Light& light, glm::vec3 point) {
  return light.kind == Light::Kind::kDirectional ? -light.direction
                                                 : glm::normalize(light.position - point);
}

// `normal`, `to_viewer`: unit. Bit l of `visible` says light l reaches the point. A light
// below the shading normal's horizon (N.L <= 0) counts as not visible, so it adds no stray
// highlight on the dark side.
// `specular_cutoff`: R.V below it skips the pow (see specular_cutoff()); 0 evaluates it always.
inline glm::vec3 phong(glm::vec3 color, glm::vec3 normal, glm::vec3 to_viewer, glm::vec3 point,
                       std::span<const Light> lights, unsigned visible, const ShadingSettings& s,
                       float specular_cutoff = 0.0f) {
  glm::vec3 result = s.ambient * color;
  for (std::size_t l = 0; l < lights.size(); ++l) {
    if (!(visible & (1u << l))) continue;
    const glm::vec3 to_light = direction_to_light(lights[l], point);
    const float n_dot_l = glm::dot(normal, to_light);
    if (n_dot_l <= 0.0f) continue;
    const glm::vec3 reflected = 2.0f * n_dot_l * normal - to_light;  // reflect(-L, N)
    const float r_dot_v = glm::dot(reflected, to_viewer);
    const float spec = r_dot_v > specular_cutoff && r_dot_v > 0.0f
                           ? s.specular * std::pow(r_dot_v, s.shininess)
                           : 0.0f;
    result += lights[l].color * (s.diffuse * n_dot_l * color + spec);
  }
  return result;
}

}  // namespace skinray

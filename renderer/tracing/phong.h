// Phong shading of one surface point (skinning/README.md, "Shading"):
//   I = ka C + sum_l vis_l Lc_l (kd' C max(0, N.L) + ks' max(0, R.V)^s),  R = reflect(-L, N),
// with the surface's kd', ks' (a colour) and s from its material (material_model.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <span>

#include <glm/glm.hpp>

#include "scenes/lights.h"

namespace skinray {

// The Phong parameters of one surface sample.
struct PhongSurface {
  glm::vec3 color{1.0f};     // C: the base colour (linear)
  float diffuse = 0.7f;      // kd'
  glm::vec3 specular{1.0f};  // ks': the highlight's colour and strength
  float shininess = 20.0f;   // s
};

// The R.V under which ks (R.V)^s < 1/8192, a tenth of the 1/255 an 8-bit image resolves: the
// specular term is skipped there.
inline float specular_cutoff(float specular, float shininess) {
  if (specular <= 0.0f) return 2.0f;  // never
  return shininess > 0.0f ? std::pow(1.0f / (8192.0f * specular), 1.0f / shininess) : 0.0f;
}

// Unit direction from `point` towards the light.
inline glm::vec3 direction_to_light(const Light& light, glm::vec3 point) {
  return light.kind == Light::Kind::kDirectional ? -light.direction
                                                 : glm::normalize(light.position - point);
}

// `normal`, `to_viewer`: unit. Bit l of `visible` says light l reaches the point. A light
// below the shading normal's horizon (N.L <= 0) counts as not visible, so it adds no stray
// highlight on the dark side. `ambient`: ka.
// `specular_cutoff`: R.V below it skips the pow (see specular_cutoff()); 0 evaluates it always.
inline glm::vec3 phong(const PhongSurface& surface, float ambient, glm::vec3 normal,
                       glm::vec3 to_viewer, glm::vec3 point, std::span<const Light> lights,
                       unsigned visible, float specular_cutoff = 0.0f) {
  glm::vec3 result = ambient * surface.color;
  for (std::size_t l = 0; l < lights.size(); ++l) {
    if (!(visible & (1u << l))) continue;
    const glm::vec3 to_light = direction_to_light(lights[l], point);
    const float n_dot_l = glm::dot(normal, to_light);
    if (n_dot_l <= 0.0f) continue;
    const glm::vec3 reflected = 2.0f * n_dot_l * normal - to_light;  // reflect(-L, N)
    const float r_dot_v = glm::dot(reflected, to_viewer);
    const float lobe =
        r_dot_v > specular_cutoff && r_dot_v > 0.0f ? std::pow(r_dot_v, surface.shininess) : 0.0f;
    result +=
        lights[l].color * (surface.diffuse * n_dot_l * surface.color + lobe * surface.specular);
  }
  return result;
}

// An upper bound of phong() over every normal, viewer and point, for surfaces whose colour
// channels are at most `color_max`, kd' at most `diffuse_max` and ks' channels at most
// `specular_max`: ka C + sum_l Lc_l (kd' C + ks') with each factor at its largest, the largest
// channel. No pixel reaches it (the lights do not all shine along one mirror direction).
inline float brightest_phong_radiance(std::span<const Light> lights, float ambient, float color_max,
                                      float diffuse_max, float specular_max) {
  glm::vec3 bound(ambient * color_max);
  for (const Light& light : lights) bound += light.color * (diffuse_max * color_max + specular_max);
  return std::max({bound.x, bound.y, bound.z});
}

}  // namespace skinray

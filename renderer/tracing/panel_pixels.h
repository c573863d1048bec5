// The per-pixel shaders of render_panels (frame_renderer.h), in the manner of the renderPixel
// of Embree's tutorials: a method's Phong colour (PhongPixels), an error view's per-sample angles
// and colour (ErrorPixels), a difference view's colour (diff_color), each from the stored hits of
// one pixel. Internal to the renderer; inline, since they run once per pixel or sample.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/images/colormap.h"
#include "renderer/images/image.h"
#include "renderer/tracing/frame_tracer.h"
#include "renderer/tracing/material_model.h"
#include "renderer/tracing/phong.h"
#include "renderer/tracing/ray_scene.h"
#include "renderer/tracing/render_settings.h"
#include "renderer/tracing/tone_curve.h"
#include "skinning/method_agreement.h"
#include "skinning/normal_map.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"
#include "skinning/texture_sampling.h"

namespace skinray {

// What shading needs of one part, looked up once per image.
struct PartShading {
  glm::vec3 color{1.0f};             // base colour factor (linear)
  const Texture* texture = nullptr;  // with uvs, through texture_transform
  const glm::vec2* uvs = nullptr;
  UvTransform texture_transform, metallic_roughness_transform;  // KHR_texture_transform
  // Its Phong material (material_model.h): `kd`, `ks`, `s` as the settings give them, and with
  // `gltf` its material's metallic and roughness factors, times its metallic-roughness texture
  // at uvs where it has one.
  bool gltf = false;
  float kd = 0.0f, ks = 0.0f, s = 0.0f;
  float metallic = 0.0f, roughness = 1.0f;
  const Texture* metallic_roughness = nullptr;
  float specular_cutoff = 0.0f;  // of the part's fixed ks' and s; 0 (always) with the texture
  const glm::uvec3* triangles = nullptr;
  const float *nx = nullptr, *ny = nullptr, *nz = nullptr;  // the method's normals
  // With a normal map (part_normal_map, shading.normal_maps): its texels at normal_uvs, x and y
  // times normal_scale, posed by tbn with the method's tangents (tx, ty, tz) and the rest
  // handedness, or, when `cofactor` is set (exact, the exact transform), by cof(J): its three
  // columns (skinning/normal_map.h).
  const Texture* normal_map = nullptr;
  const glm::vec2* normal_uvs = nullptr;
  float normal_scale = 1.0f;
  const float* handedness = nullptr;
  const float *tx = nullptr, *ty = nullptr, *tz = nullptr;
  const Vec3Soa* cofactor = nullptr;
};

// The shading data of every part for `method`'s normals. Throws std::invalid_argument when
// `posed` has no normals of that method, or no tangents of it where a normal map needs them
// (pose with tangents when shades_normal_maps()).
std::vector<PartShading> part_shading(const RayScene& scene, const PosedCharacter& posed,
                                      NormalMethod method, const ShadingSettings& shading);

// The one tone curve of the shaded panels of `parts` under `lights` (tone_curve.h): its white
// point from brightest_phong_radiance of the brightest part.
ToneCurve shaded_tone_curve(std::span<const PartShading> parts, std::span<const Light> lights,
                            const ShadingSettings& shading);

// Barycentric interpolation over triangle corners c of per-vertex x, y, z arrays.
inline glm::vec3 interpolate(const float* x, const float* y, const float* z, glm::uvec3 c, float u,
                             float v) {
  const float w = 1.0f - u - v;
  return {w * x[c.x] + u * x[c.y] + v * x[c.z], w * y[c.x] + u * y[c.y] + v * y[c.z],
          w * z[c.x] + u * z[c.y] + v * z[c.z]};
}

inline glm::vec3 interpolate_normal(const PartShading& part, uint32_t triangle, float u, float v) {
  return interpolate(part.nx, part.ny, part.nz, part.triangles[triangle], u, v);
}

inline glm::vec3 safe_normalize(glm::vec3 n, glm::vec3 fallback) {
  const float length = glm::length(n);
  return length > 0.0f ? n / length : fallback;
}

inline double angle_deg(glm::vec3 a, glm::vec3 b) {
  return glm::degrees(std::atan2(double(glm::length(glm::cross(a, b))), double(glm::dot(a, b))));
}

// The shading normal at a point of a triangle of the part, not normalized, on the side of the
// method's normal: the interpolated skinned normal, or with a normal map its texel there posed
// by the part's mapping. The handedness is the first corner's (a triangle's corners share it
// unless a file says otherwise).
inline glm::vec3 shading_normal(const PartShading& part, uint32_t triangle, float u, float v) {
  static const ByteToFloat linear(false);
  const glm::vec3 n = interpolate_normal(part, triangle, u, v);
  if (!part.normal_map) return n;
  const glm::uvec3 c = part.triangles[triangle];
  const glm::vec2 uv =
      (1.0f - u - v) * part.normal_uvs[c.x] + u * part.normal_uvs[c.y] + v * part.normal_uvs[c.z];
  const glm::vec3 texel =
      decode_normal_texel(sample_texture(*part.normal_map, uv, linear), part.normal_scale);
  const float w = part.handedness[c.x];
  if (part.cofactor) {
    const Vec3Soa* m = part.cofactor;
    const CofactorColumns cof{interpolate(m[0].x.data(), m[0].y.data(), m[0].z.data(), c, u, v),
                              interpolate(m[1].x.data(), m[1].y.data(), m[1].z.data(), c, u, v),
                              interpolate(m[2].x.data(), m[2].y.data(), m[2].z.data(), c, u, v)};
    return cofactor_normal(texel, cof, w);
  }
  return tbn_normal(texel, safe_normalize(n, glm::vec3(0.0f)),
                    interpolate(part.tx, part.ty, part.tz, c, u, v), w);
}

// The Phong parameters of a part at a sample of base colour `color` and texture coordinates
// `uv` (read only with a metallic-roughness texture).
inline PhongSurface part_surface(const PartShading& part, glm::vec3 color, glm::vec2 uv) {
  static const ByteToFloat linear(false);
  if (!part.gltf) return uniform_surface(color, part.kd, part.ks, part.s);
  float metallic = part.metallic, roughness = part.roughness;
  if (part.metallic_roughness) {
    const glm::vec3 texel = sample_texture(*part.metallic_roughness,
                                           part.metallic_roughness_transform.apply(uv), linear);
    metallic *= texel.z, roughness *= texel.y;  // glTF: B metallic, G roughness
  }
  return gltf_surface(color, metallic, roughness, part.kd, part.ks, part.s);
}

// A method's Phong colour of one pixel from its stored samples, through the still's tone curve.
class PhongPixels {
 public:
  PhongPixels(const RayScene& scene, const PosedCharacter& posed, const FrameView& view,
              NormalMethod method, const RenderSettings& settings)
      : parts_(part_shading(scene, posed, method, settings.shading)),
        view_(view),
        shading_(settings.shading),
        tone_(shaded_tone_curve(parts_, view.lights, settings.shading)) {}

  const ToneCurve& tone() const { return tone_; }

  // The mean over the samples of the region's pixel whose first sample is `first`: the tone
  // curve per sample (so a highlight's edge averages what is shown), the background as it is.
  glm::vec3 operator()(const FrameHits& hits, std::size_t first) const {
    static const ByteToFloat srgb(true);
    glm::vec3 sum(0.0f);
    for (std::size_t i = first; i < first + hits.spp; ++i) {
      const int32_t p = hits.part[i];
      if (p < 0) {
        sum += shading_.background;
        continue;
      }
      const PartShading& part = parts_[p];
      const uint32_t tri = hits.triangle[i];
      const float u = hits.u[i], v = hits.v[i];
      const glm::vec3 d(hits.dir_x[i], hits.dir_y[i], hits.dir_z[i]);
      const glm::vec3 ng(hits.ng_x[i], hits.ng_y[i], hits.ng_z[i]);
      // Flip before the fallback: ng already faces the viewer.
      const glm::vec3 n = safe_normalize(float(hits.side[i]) * shading_normal(part, tri, u, v), ng);
      glm::vec3 color = part.color;
      glm::vec2 uv(0.0f);
      if (part.uvs) {
        const glm::uvec3 c = part.triangles[tri];
        uv = (1.0f - u - v) * part.uvs[c.x] + u * part.uvs[c.y] + v * part.uvs[c.z];
      }
      if (part.texture)
        color *= sample_texture(*part.texture, part.texture_transform.apply(uv), srgb);
      const glm::vec3 point = view_.camera.position + hits.t[i] * d;
      sum += tone_(phong(part_surface(part, color, uv), shading_.ambient, n, -d, point,
                         view_.lights, hits.visible[i], part.specular_cutoff));
    }
    return sum * (1.0f / float(hits.spp));
  }

 private:
  std::vector<PartShading> parts_;
  const FrameView& view_;
  const ShadingSettings& shading_;
  ToneCurve tone_;
};

// Angle statistics over hit samples, added up in a fixed order (so the same for any threads).
struct AngleSum {
  double max = 0.0, sum = 0.0;
  std::size_t count = 0;
  std::size_t flipped = 0;  // samples more than kFlippedDeg off: hatched in the error view
  void add(const AngleSum& other) {
    max = std::max(max, other.max);
    sum += other.sum;
    count += other.count;
    flipped += other.flipped;
  }
  double mean() const { return count ? sum / double(count) : 0.0; }
};

// The error view of one pixel in two steps, so that the colours can wait for a scale chosen
// from every pixel's angles: the angle of each of its samples, then their colours' mean.
class ErrorPixels {
 public:
  ErrorPixels(const RayScene& scene, const PosedCharacter& posed, NormalMethod method,
              NormalMethod reference, const RenderSettings& settings)
      : parts_(part_shading(scene, posed, method, settings.shading)),
        reference_(part_shading(scene, posed, reference, settings.shading)),
        // The limit reference has no normal map (the commands refuse --mapped with it).
        mapped_(settings.mapped_errors && reference != NormalMethod::kLimit),
        background_(settings.shading.background) {}

  // Writes the angle (degrees) of each sample of the pixel whose first sample is `first` to
  // sample_deg[0, spp), NaN where it missed, and returns their statistics.
  AngleSum angles(const FrameHits& hits, std::size_t first, float* sample_deg) const {
    AngleSum sum;
    for (int s = 0; s < hits.spp; ++s) {
      const std::size_t i = first + s;
      const int32_t p = hits.part[i];
      if (p < 0) {
        sample_deg[s] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const uint32_t tri = hits.triangle[i];
      const float u = hits.u[i], v = hits.v[i];
      const glm::vec3 a =
          mapped_ ? shading_normal(parts_[p], tri, u, v) : interpolate_normal(parts_[p], tri, u, v);
      const glm::vec3 b = mapped_ ? shading_normal(reference_[p], tri, u, v)
                                  : interpolate_normal(reference_[p], tri, u, v);
      const double angle = angle_deg(a, b);
      sample_deg[s] = float(angle);
      sum.add({angle, angle, 1, float(angle) > kFlippedHatchDeg ? 1u : 0u});
    }
    return sum;
  }

  // The mean over the samples of the colour map at angle / error_max_deg (background where a
  // sample missed). A sample flipped (over kFlippedHatchDeg) is magenta on the diagonal hatch
  // lines through pixel (x, y): marked whatever the scale, over the map's top colour between
  // the lines.
  glm::vec3 color(const float* sample_deg, int spp, float error_max_deg, int x, int y) const {
    static const Colormap colormap;
    const float scale = error_max_deg > 0.0f ? 1.0f / error_max_deg : 0.0f;
    const bool on_hatch = ((x + y) / kHatchWidth) % 2 == 0;
    glm::vec3 color(0.0f);
    for (int s = 0; s < spp; ++s)
      color += std::isnan(sample_deg[s])                      ? background_
               : on_hatch && sample_deg[s] > kFlippedHatchDeg ? kFlippedColor
                                                              : colormap(sample_deg[s] * scale);
    return color * (1.0f / float(spp));
  }

  // Flipped normals' marking in the error views: magenta diagonal lines kHatchWidth pixels wide.
  static constexpr float kFlippedHatchDeg = float(kFlippedDeg);
  static constexpr int kHatchWidth = 3;
  static constexpr glm::vec3 kFlippedColor{1.0f, 0.0f, 1.0f};

 private:
  std::vector<PartShading> parts_, reference_;
  // The normals compared: the shading normals (mapped_errors), else the interpolated skinned ones.
  bool mapped_;
  glm::vec3 background_;
};

// The mean angle of a pixel's hit samples, NaN if none hit.
inline float pixel_mean_deg(const AngleSum& angles) {
  return angles.count ? float(angles.sum / double(angles.count))
                      : std::numeric_limits<float>::quiet_NaN();
}

// One pixel of a signed-difference view from the two Phong colours: `coverage` is the share of
// its samples that hit, the rest shows the background.
inline glm::vec3 diff_color(float difference, float coverage, double diff_max,
                            glm::vec3 background) {
  static const Colormap diverging = Colormap::diverging();
  if (!(coverage > 0.0f)) return background;
  const float t = 0.5f + 0.5f * difference / float(diff_max);
  return coverage * diverging(t) + (1.0f - coverage) * background;
}

}  // namespace skinray

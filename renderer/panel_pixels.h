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

#include "renderer/colormap.h"
#include "renderer/frame_tracer.h"
#include "renderer/image.h"
#include "renderer/phong.h"
#include "renderer/ray_scene.h"
#include "renderer/render_settings.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// What shading needs of one part, looked up once per image.
struct PartShading {
  glm::vec3 color{1.0f};             // base colour factor (linear)
  const Texture* texture = nullptr;  // with uvs
  const glm::vec2* uvs = nullptr;
  const glm::uvec3* triangles = nullptr;
  const float *nx = nullptr, *ny = nullptr, *nz = nullptr;  // the method's normals
};

// The shading data of every part for `method`'s normals. Throws std::invalid_argument when
// `posed` has no normals of that method.
std::vector<PartShading> part_shading(const RayScene& scene, const PosedCharacter& posed,
                                      NormalMethod method, const ShadingSettings& shading);

struct SrgbTable {
  std::array<float, 256> value{};
  SrgbTable() {
    for (int i = 0; i < 256; ++i) value[i] = srgb_to_linear(float(i) / 255.0f);
  }
};

// Bilinear lookup with repeat wrapping (glTF's default sampler), texel centres at +0.5.
inline glm::vec3 sample_texture(const Texture& texture, glm::vec2 uv, const SrgbTable& srgb) {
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
    return c >= 3 ? glm::vec3(srgb.value[p[0]], srgb.value[p[1]], srgb.value[p[2]])
                  : glm::vec3(srgb.value[p[0]]);
  };
  return (1 - ay) * ((1 - ax) * texel(x0, y0) + ax * texel(x1, y0)) +
         ay * ((1 - ax) * texel(x0, y1) + ax * texel(x1, y1));
}

inline glm::vec3 interpolate_normal(const PartShading& part, uint32_t triangle, float u, float v) {
  const glm::uvec3 c = part.triangles[triangle];
  const float w = 1.0f - u - v;
  return {w * part.nx[c.x] + u * part.nx[c.y] + v * part.nx[c.z],
          w * part.ny[c.x] + u * part.ny[c.y] + v * part.ny[c.z],
          w * part.nz[c.x] + u * part.nz[c.y] + v * part.nz[c.z]};
}

inline glm::vec3 safe_normalize(glm::vec3 n, glm::vec3 fallback) {
  const float length = glm::length(n);
  return length > 0.0f ? n / length : fallback;
}

inline double angle_deg(glm::vec3 a, glm::vec3 b) {
  return glm::degrees(std::atan2(double(glm::length(glm::cross(a, b))), double(glm::dot(a, b))));
}

// A method's Phong colour of one pixel from its stored samples.
class PhongPixels {
 public:
  PhongPixels(const RayScene& scene, const PosedCharacter& posed, const FrameView& view,
              NormalMethod method, const RenderSettings& settings)
      : parts_(part_shading(scene, posed, method, settings.shading)),
        view_(view),
        shading_(settings.shading),
        cutoff_(specular_cutoff(settings.shading)) {}

  // The mean over the samples of the region's pixel whose first sample is `first`.
  glm::vec3 operator()(const FrameHits& hits, std::size_t first) const {
    static const SrgbTable srgb;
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
      const glm::vec3 n =
          safe_normalize(float(hits.side[i]) * interpolate_normal(part, tri, u, v), ng);
      glm::vec3 color = part.color;
      if (part.texture) {
        const glm::uvec3 c = part.triangles[tri];
        const glm::vec2 uv = (1.0f - u - v) * part.uvs[c.x] + u * part.uvs[c.y] + v * part.uvs[c.z];
        color *= sample_texture(*part.texture, uv, srgb);
      }
      const glm::vec3 point = view_.camera.position + hits.t[i] * d;
      sum += phong(color, n, -d, point, view_.lights, hits.visible[i], shading_, cutoff_);
    }
    return sum * (1.0f / float(hits.spp));
  }

 private:
  std::vector<PartShading> parts_;
  const FrameView& view_;
  const ShadingSettings& shading_;
  float cutoff_;
};

// Angle statistics over hit samples, added up in a fixed order (so the same for any threads).
struct AngleSum {
  double max = 0.0, sum = 0.0;
  std::size_t count = 0;
  void add(const AngleSum& other) {
    max = std::max(max, other.max);
    sum += other.sum;
    count += other.count;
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
      const glm::vec3 a = interpolate_normal(parts_[p], tri, hits.u[i], hits.v[i]);
      const glm::vec3 b = interpolate_normal(reference_[p], tri, hits.u[i], hits.v[i]);
      const double angle = angle_deg(a, b);
      sample_deg[s] = float(angle);
      sum.add({angle, angle, 1});
    }
    return sum;
  }

  // The mean over the samples of the colour map at angle / error_max_deg (background where a
  // sample missed).
  glm::vec3 color(const float* sample_deg, int spp, float error_max_deg) const {
    static const Colormap colormap;
    const float scale = error_max_deg > 0.0f ? 1.0f / error_max_deg : 0.0f;
    glm::vec3 color(0.0f);
    for (int s = 0; s < spp; ++s)
      color += std::isnan(sample_deg[s]) ? background_ : colormap(sample_deg[s] * scale);
    return color * (1.0f / float(spp));
  }

 private:
  std::vector<PartShading> parts_, reference_;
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

#include "renderer/frame_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "renderer/colormap.h"
#include "renderer/phong.h"
#include "skinning/timer.h"

namespace skinray {

FrameView make_frame_view(const Bounds& bounds, const RenderSettings& settings) {
  const glm::vec3 lo = bounds.lo, hi = bounds.hi;
  FrameView view;
  const float aspect = settings.height > 0 ? float(settings.width) / float(settings.height) : 1.0f;
  view.camera = frame_camera(lo, hi, aspect, settings.framing);
  const std::vector<Light> lights = default_lights(view.camera, lo, hi);
  const std::array<float, 3> strength = {settings.lights.key, settings.lights.fill,
                                         settings.lights.rim};
  for (std::size_t l = 0; l < lights.size(); ++l) {
    const float s = l < strength.size() ? strength[l] : 1.0f;
    if (s <= 0.0f) continue;
    Light light = lights[l];
    light.color *= s;
    view.lights.push_back(light);
  }
  return view;
}

FrameView make_frame_view(const PosedCharacter& posed, const RenderSettings& settings) {
  return make_frame_view(posed.bounds, settings);
}

namespace {

// What shading needs of one part, looked up once per image.
struct PartShading {
  glm::vec3 color{1.0f};             // base colour factor (linear)
  const Texture* texture = nullptr;  // with uvs
  const glm::vec2* uvs = nullptr;
  const glm::uvec3* triangles = nullptr;
  const float *nx = nullptr, *ny = nullptr, *nz = nullptr;  // the method's normals
};

std::vector<PartShading> part_shading(const RayScene& scene, const PosedCharacter& posed,
                                      NormalMethod method, const ShadingSettings& shading) {
  const PreparedCharacter& prepared = scene.prepared();
  const Character& character = *prepared.character;
  std::vector<PartShading> parts(prepared.parts.size());
  const int m = method_index(method);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    PartShading& out = parts[p];
    const PreparedMesh& mesh = prepared.parts[p];
    out.triangles = mesh.triangles.data();
    const Vec3Soa& normals = posed.parts[p].normals[m];
    if (mesh.vertex_count > 0 && normals.size() != mesh.vertex_count)
      throw std::invalid_argument("shading: the posed character has no '" +
                                  std::string(method_name(method)) + "' normals for part " +
                                  std::to_string(p));
    out.nx = normals.x.data(), out.ny = normals.y.data(), out.nz = normals.z.data();
    const Part& part = character.parts[p];
    out.color = shading.default_color;
    if (part.material >= 0 && part.material < int(character.materials.size())) {
      const Material& material = character.materials[part.material];
      out.color = glm::vec3(material.base_color_factor);
      const int t = material.base_color_texture;
      if (t >= 0 && t < int(character.textures.size()) &&
          part.mesh.uvs.size() == mesh.vertex_count) {
        const Texture& texture = character.textures[t];
        if (texture.width > 0 && texture.height > 0 && texture.channels > 0 &&
            texture.pixels.size() >=
                std::size_t(texture.width) * texture.height * texture.channels) {
          out.texture = &texture;
          out.uvs = part.mesh.uvs.data();
        }
      }
    }
  }
  return parts;
}

struct SrgbTable {
  std::array<float, 256> value{};
  SrgbTable() {
    for (int i = 0; i < 256; ++i) value[i] = srgb_to_linear(float(i) / 255.0f);
  }
};

// Bilinear lookup with repeat wrapping (glTF's default sampler), texel centres at +0.5.
glm::vec3 sample_texture(const Texture& texture, glm::vec2 uv, const SrgbTable& srgb) {
  // Wrapped to [0, 1) first: a huge (finite) uv would overflow the conversion to long below.
  uv -= glm::floor(uv);
  const float fx = uv.x * float(texture.width) - 0.5f;
  const float fy = uv.y * float(texture.height) - 0.5f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  const float ax = fx - x0f, ay = fy - y0f;
  auto wrap = [](long i, int n) { return int(((i % n) + n) % n); };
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

// One pixel of an error view: its colour and the angles of its hit samples.
struct ErrorPixel {
  glm::vec3 color;
  AngleSum angles;
};

class ErrorPixels {
 public:
  ErrorPixels(const RayScene& scene, const PosedCharacter& posed, NormalMethod method,
              NormalMethod reference, const RenderSettings& settings)
      : parts_(part_shading(scene, posed, method, settings.shading)),
        reference_(part_shading(scene, posed, reference, settings.shading)),
        background_(settings.shading.background),
        scale_(settings.error_max_deg > 0.0f ? 1.0f / settings.error_max_deg : 0.0f) {}

  ErrorPixel operator()(const FrameHits& hits, std::size_t first) const {
    static const Colormap colormap;
    ErrorPixel pixel{glm::vec3(0.0f), {}};
    for (std::size_t i = first; i < first + hits.spp; ++i) {
      const int32_t p = hits.part[i];
      if (p < 0) {
        pixel.color += background_;
        continue;
      }
      const uint32_t tri = hits.triangle[i];
      const glm::vec3 a = interpolate_normal(parts_[p], tri, hits.u[i], hits.v[i]);
      const glm::vec3 b = interpolate_normal(reference_[p], tri, hits.u[i], hits.v[i]);
      const double angle = angle_deg(a, b);
      pixel.color += colormap(float(angle) * scale_);
      pixel.angles.add({angle, angle, 1});
    }
    pixel.color *= 1.0f / float(hits.spp);
    return pixel;
  }

 private:
  std::vector<PartShading> parts_, reference_;
  glm::vec3 background_;
  float scale_;
};

// Square tiles of at most kTileSamples samples (a multiple of the 4 x 4 packet): the memory of
// a worker's hits, whatever the image size and spp.
constexpr std::size_t kTileSamples = std::size_t{1} << 14;
int tile_side(int spp) {
  int side = 16;
  while (side > 4 && std::size_t(side) * side * spp > kTileSamples) side /= 2;
  return side;
}

}  // namespace

Image shade_method(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                   const FrameView& view, NormalMethod method, const RenderSettings& settings) {
  const PhongPixels shade(scene, posed, view, method, settings);
  Image image(hits.width, hits.height);
  tbb::parallel_for(0, hits.height, [&](int y) {
    for (int x = 0; x < hits.width; ++x)
      image.at(x, y) = shade(hits, (std::size_t(y) * hits.width + x) * hits.spp);
  });
  return image;
}

ErrorView shade_error(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                      NormalMethod method, const RenderSettings& settings, NormalMethod reference) {
  const ErrorPixels shade(scene, posed, method, reference, settings);
  ErrorView view;
  view.image = Image(hits.width, hits.height);
  view.pixel_deg.assign(std::size_t(hits.width) * hits.height,
                        std::numeric_limits<float>::quiet_NaN());
  std::vector<AngleSum> rows(hits.height);
  tbb::parallel_for(0, hits.height, [&](int y) {
    for (int x = 0; x < hits.width; ++x) {
      const std::size_t pixel = std::size_t(y) * hits.width + x;
      const ErrorPixel e = shade(hits, pixel * hits.spp);
      view.image.at(x, y) = e.color;
      if (e.angles.count) view.pixel_deg[pixel] = float(e.angles.sum / e.angles.count);
      rows[y].add(e.angles);
    }
  });
  AngleSum total;
  for (const AngleSum& row : rows) total.add(row);
  view.max_deg = total.max;
  view.mean_deg = total.mean();
  return view;
}

float sample_error_deg(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                       std::size_t i, NormalMethod method, NormalMethod reference) {
  const int32_t p = hits.part[i];
  const PreparedMesh& mesh = scene.prepared().parts[p];
  const glm::uvec3 c = mesh.triangles[hits.triangle[i]];
  const float u = hits.u[i], v = hits.v[i], w = 1.0f - u - v;
  auto interpolate = [&](NormalMethod m) {
    const Vec3Soa& n = posed.parts[p].normals[method_index(m)];
    return w * n[c.x] + u * n[c.y] + v * n[c.z];
  };
  return float(angle_deg(interpolate(method), interpolate(reference)));
}

std::size_t render_working_bytes(const RenderSettings& settings, int threads) {
  const int side = tile_side(settings.spp);
  return std::size_t(std::max(threads, 1)) * side * side * settings.spp *
         FrameHits::kBytesPerSample;
}

RenderedPanels render_panels(const RayScene& scene, const PosedCharacter& posed,
                             const FrameView& view, const RenderSettings& settings,
                             std::span<const PanelSpec> specs,
                             const TileHitsObserver& observe_hits) {
  const Timer wall;
  std::vector<std::optional<PhongPixels>> phong(specs.size());
  std::vector<std::optional<ErrorPixels>> error(specs.size());
  RenderedPanels result;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    if (specs[k].kind == PanelSpec::Kind::kShaded)
      phong[k].emplace(scene, posed, view, specs[k].method, settings);
    else
      error[k].emplace(scene, posed, specs[k].method, specs[k].reference, settings);
    result.panels.push_back({Image(settings.width, settings.height)});
  }

  const int side = tile_side(settings.spp);
  const int tiles_x = (settings.width + side - 1) / side;
  const int tiles_y = (settings.height + side - 1) / side;
  const int tiles = tiles_x * tiles_y;
  // Per tile and error panel, summed in tile order afterwards: the same for any thread count.
  std::vector<AngleSum> tile_angles(std::size_t(tiles) * specs.size());
  std::vector<double> trace_time(tiles), shade_time(tiles);
  tbb::enumerable_thread_specific<FrameHits> worker_hits;
  tbb::parallel_for(0, tiles, [&](int tile) {
    const int x0 = (tile % tiles_x) * side, y0 = (tile / tiles_x) * side;
    const PixelRect region{x0, y0, std::min(side, settings.width - x0),
                           std::min(side, settings.height - y0)};
    FrameHits& hits = worker_hits.local();
    Timer timer;
    trace_region(scene, view, settings, region, hits);
    trace_time[tile] = timer.lap();
    if (observe_hits) observe_hits(hits);
    for (std::size_t k = 0; k < specs.size(); ++k) {
      Image& image = result.panels[k].image;
      AngleSum& angles = tile_angles[std::size_t(tile) * specs.size() + k];
      for (int y = 0; y < region.height; ++y)
        for (int x = 0; x < region.width; ++x) {
          const std::size_t first = (std::size_t(y) * region.width + x) * hits.spp;
          glm::vec3& out = image.at(region.x + x, region.y + y);
          if (phong[k]) {
            out = (*phong[k])(hits, first);
          } else {
            const ErrorPixel e = (*error[k])(hits, first);
            out = e.color;
            angles.add(e.angles);
          }
        }
    }
    shade_time[tile] = timer.seconds();
  });
  for (std::size_t k = 0; k < specs.size(); ++k) {
    AngleSum total;
    for (int tile = 0; tile < tiles; ++tile)
      total.add(tile_angles[std::size_t(tile) * specs.size() + k]);
    result.panels[k].max_deg = total.max;
    result.panels[k].mean_deg = total.mean();
  }
  double trace_sum = 0.0, shade_sum = 0.0;
  for (int tile = 0; tile < tiles; ++tile)
    trace_sum += trace_time[tile], shade_sum += shade_time[tile];
  const double busy = trace_sum + shade_sum, seconds = wall.seconds();
  result.trace_seconds = busy > 0.0 ? seconds * trace_sum / busy : 0.0;
  result.shade_seconds = busy > 0.0 ? seconds * shade_sum / busy : 0.0;
  return result;
}

Image render_method(const RayScene& scene, const PosedCharacter& posed, const FrameView& view,
                    NormalMethod method, const RenderSettings& settings) {
  const PanelSpec spec{PanelSpec::Kind::kShaded, method};
  return std::move(
      render_panels(scene, posed, view, settings, std::span(&spec, 1)).panels[0].image);
}

}  // namespace skinray

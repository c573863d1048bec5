#include "renderer/frame_renderer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "renderer/colormap.h"
#include "renderer/phong.h"

namespace skinray {

FrameView make_frame_view(glm::vec3 lo, glm::vec3 hi, const RenderSettings& settings) {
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
  return make_frame_view(posed.bounds_min, posed.bounds_max, settings);
}

namespace {

// A small integer hash (PCG output permutation): jitter that depends only on the sample.
inline uint32_t hash_u32(uint32_t v) {
  const uint32_t state = v * 747796405u + 2891336453u;
  const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
inline float hash_unit(uint32_t a, uint32_t b, uint32_t c) {
  const uint32_t h = hash_u32(a ^ hash_u32(b ^ hash_u32(c)));
  return float(h >> 8) * (1.0f / 16777216.0f);
}

// Position of sample s inside its pixel: cell s of an n x n grid, jittered; the centre for 1 spp.
inline glm::vec2 sample_offset(int x, int y, int s, int spp, int grid) {
  if (spp == 1) return {0.5f, 0.5f};
  const uint32_t pixel = uint32_t(y) * 65536u + uint32_t(x);
  const float jx = hash_unit(pixel, uint32_t(s), 0x9e3779b9u);
  const float jy = hash_unit(pixel, uint32_t(s), 0x85ebca6bu);
  return {(float(s % grid) + jx) / float(grid), (float(s / grid) + jy) / float(grid)};
}

}  // namespace

glm::vec2 pixel_sample_offset(int x, int y, int s, int spp) {
  const int grid = int(std::ceil(std::sqrt(double(spp))));
  return sample_offset(x, y, s, spp, grid);
}

namespace {

template <typename Body>
void run_with_threads(int threads, Body&& body) {
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute(body);
}

constexpr int kTile = 16;  // pixels; packets are 4 x 4 pixels of one sample index
constexpr int kPacket = 4;

void resize_hits(FrameHits& hits, std::size_t n) {
  hits.part.assign(n, -1);
  hits.triangle.resize(n);
  hits.u.resize(n), hits.v.resize(n), hits.t.resize(n);
  hits.dir_x.resize(n), hits.dir_y.resize(n), hits.dir_z.resize(n);
  hits.ng_x.resize(n), hits.ng_y.resize(n), hits.ng_z.resize(n);
  hits.side.resize(n);
  hits.visible.resize(n);
}

}  // namespace

FrameHits trace_frame(const RayScene& scene, const FrameView& view,
                      const RenderSettings& settings) {
  FrameHits hits;
  trace_frame(scene, view, settings, hits);
  return hits;
}

void trace_frame(const RayScene& scene, const FrameView& view, const RenderSettings& settings,
                 FrameHits& hits) {
  if (settings.width <= 0 || settings.height <= 0 || settings.spp <= 0)
    throw std::invalid_argument("trace_frame: size and samples must be positive");
  if (view.lights.size() > kMaxLights)
    throw std::invalid_argument("trace_frame: at most " + std::to_string(kMaxLights) + " lights");
  hits.width = settings.width, hits.height = settings.height, hits.spp = settings.spp;
  const int spp = settings.spp;
  const int grid = int(std::ceil(std::sqrt(double(spp))));
  resize_hits(hits, std::size_t(hits.width) * hits.height * spp);

  const Camera& camera = view.camera;
  // Camera::ray_direction with its tangent hoisted out of the loop (equal up to rounding).
  const float half_height = std::tan(glm::radians(camera.vertical_fov_deg) * 0.5f);
  const glm::vec3 step_u = 2.0f * half_height * camera.aspect * camera.right;
  const glm::vec3 step_v = -2.0f * half_height * camera.up;
  const glm::vec3 corner = camera.forward - 0.5f * step_u - 0.5f * step_v;
  const float inv_width = 1.0f / float(hits.width), inv_height = 1.0f / float(hits.height);
  const glm::vec3 extent = scene.bounds_max() - scene.bounds_min();
  // Shadow rays start this far off the surface, along the geometric normal.
  const float offset = 1e-4f * std::max({extent.x, extent.y, extent.z, 1e-3f});
  const bool shadows = settings.shading.shadows;
  const int light_count = int(view.lights.size());
  std::atomic<std::size_t> shadow_counter{0};

  const int tiles_x = (hits.width + kTile - 1) / kTile;
  const int tiles_y = (hits.height + kTile - 1) / kTile;
  auto trace_tile = [&](int tile) {
    const int tx = (tile % tiles_x) * kTile, ty = (tile / tiles_x) * kTile;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    std::size_t shadow_rays = 0;
    alignas(64) RTCRayHit16 packet;
    alignas(64) RTCRay16 shadow;
    alignas(64) int valid[16];
    alignas(64) int shadow_valid[16];
    std::array<std::size_t, 16> index{};
    for (int by = ty; by < std::min(ty + kTile, hits.height); by += kPacket)
      for (int bx = tx; bx < std::min(tx + kTile, hits.width); bx += kPacket)
        for (int s = 0; s < spp; ++s) {
          for (int k = 0; k < 16; ++k) {
            const int x = bx + k % kPacket, y = by + k / kPacket;
            valid[k] = (x < hits.width && y < hits.height) ? -1 : 0;
            packet.ray.org_x[k] = camera.position.x;
            packet.ray.org_y[k] = camera.position.y;
            packet.ray.org_z[k] = camera.position.z;
            packet.ray.tnear[k] = 0.0f;
            packet.ray.tfar[k] = std::numeric_limits<float>::infinity();
            packet.ray.time[k] = 0.0f;
            packet.ray.mask[k] = 0xffffffffu;
            packet.ray.id[k] = unsigned(k);
            packet.ray.flags[k] = 0;
            packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            glm::vec3 d(0.0f, 0.0f, -1.0f);
            if (valid[k]) {
              const glm::vec2 o = sample_offset(x, y, s, spp, grid);
              d = glm::normalize(corner + ((float(x) + o.x) * inv_width) * step_u +
                                 ((float(y) + o.y) * inv_height) * step_v);
              index[k] = (std::size_t(y) * hits.width + x) * spp + s;
            }
            packet.ray.dir_x[k] = d.x, packet.ray.dir_y[k] = d.y, packet.ray.dir_z[k] = d.z;
          }
          rtcIntersect16(valid, scene.get(), &context, &packet);

          std::array<glm::vec3, 16> point{}, normal{};
          for (int k = 0; k < 16; ++k) {
            if (!valid[k]) continue;
            const std::size_t i = index[k];
            const glm::vec3 d(packet.ray.dir_x[k], packet.ray.dir_y[k], packet.ray.dir_z[k]);
            hits.dir_x[i] = d.x, hits.dir_y[i] = d.y, hits.dir_z[i] = d.z;
            hits.visible[i] = 0;
            if (packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
              valid[k] = 0;
              continue;
            }
            const unsigned part = packet.hit.geomID[k], tri = packet.hit.primID[k];
            hits.part[i] = int32_t(part);
            hits.triangle[i] = tri;
            hits.u[i] = packet.hit.u[k], hits.v[i] = packet.hit.v[k];
            hits.t[i] = packet.ray.tfar[k];
            // The geometric normal by the triangle's winding, turned towards the viewer.
            const glm::uvec3 c = scene.prepared().parts[part].triangles[tri];
            const float* p = scene.vertices(part);
            const glm::vec3 p0(p[3 * c.x], p[3 * c.x + 1], p[3 * c.x + 2]);
            const glm::vec3 p1(p[3 * c.y], p[3 * c.y + 1], p[3 * c.y + 2]);
            const glm::vec3 p2(p[3 * c.z], p[3 * c.z + 1], p[3 * c.z + 2]);
            glm::vec3 n = glm::cross(p1 - p0, p2 - p0);
            const float length = glm::length(n);
            n = length > 0.0f ? n / length : -d;
            const bool back = glm::dot(n, d) > 0.0f;
            if (back) n = -n;
            hits.side[i] = back ? -1 : 1;
            hits.ng_x[i] = n.x, hits.ng_y[i] = n.y, hits.ng_z[i] = n.z;
            point[k] = camera.position + packet.ray.tfar[k] * d;
            normal[k] = n;
          }
          for (int l = 0; l < light_count; ++l) {
            const Light& light = view.lights[l];
            const bool cast = shadows && light.casts_shadows;
            int active = 0;
            for (int k = 0; k < 16; ++k) {
              shadow_valid[k] = 0;
              if (!valid[k]) continue;
              const glm::vec3 to_light = direction_to_light(light, point[k]);
              // A light behind the geometric surface cannot reach the visible side.
              if (glm::dot(normal[k], to_light) <= 0.0f) continue;
              if (!cast) {
                hits.visible[index[k]] |= uint8_t(1u << l);
                continue;
              }
              const glm::vec3 origin = point[k] + offset * normal[k];
              shadow.org_x[k] = origin.x, shadow.org_y[k] = origin.y, shadow.org_z[k] = origin.z;
              shadow.dir_x[k] = to_light.x, shadow.dir_y[k] = to_light.y;
              shadow.dir_z[k] = to_light.z;
              shadow.tnear[k] = 0.0f;
              shadow.tfar[k] = light.kind == Light::Kind::kPoint
                                   ? glm::length(light.position - origin)
                                   : std::numeric_limits<float>::infinity();
              shadow.time[k] = 0.0f;
              shadow.mask[k] = 0xffffffffu;
              shadow.id[k] = unsigned(k);
              shadow.flags[k] = 0;
              shadow_valid[k] = -1;
              ++active;
            }
            if (!active) continue;
            rtcOccluded16(shadow_valid, scene.get(), &context, &shadow);
            shadow_rays += std::size_t(active);
            for (int k = 0; k < 16; ++k)
              if (shadow_valid[k] && shadow.tfar[k] >= 0.0f)  // tfar = -inf when occluded
                hits.visible[index[k]] |= uint8_t(1u << l);
          }
        }
    shadow_counter += shadow_rays;
  };
  run_with_threads(settings.threads, [&] { tbb::parallel_for(0, tiles_x * tiles_y, trace_tile); });
  hits.primary_rays = hits.sample_count();
  hits.shadow_rays = shadow_counter;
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

}  // namespace

Image shade_method(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                   const FrameView& view, NormalMethod method, const RenderSettings& settings) {
  const std::vector<PartShading> parts = part_shading(scene, posed, method, settings.shading);
  static const SrgbTable srgb;
  Image image(hits.width, hits.height);
  const int spp = hits.spp;
  const float inv_spp = 1.0f / float(spp);
  const ShadingSettings& shading = settings.shading;
  const std::span<const Light> lights(view.lights);
  const float cutoff = specular_cutoff(shading);
  run_with_threads(settings.threads, [&] {
    tbb::parallel_for(0, hits.height, [&](int y) {
      for (int x = 0; x < hits.width; ++x) {
        glm::vec3 sum(0.0f);
        const std::size_t first = (std::size_t(y) * hits.width + x) * spp;
        for (std::size_t i = first; i < first + spp; ++i) {
          const int32_t p = hits.part[i];
          if (p < 0) {
            sum += shading.background;
            continue;
          }
          const PartShading& part = parts[p];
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
            const glm::vec2 uv =
                (1.0f - u - v) * part.uvs[c.x] + u * part.uvs[c.y] + v * part.uvs[c.z];
            color *= sample_texture(*part.texture, uv, srgb);
          }
          const glm::vec3 point = view.camera.position + hits.t[i] * d;
          sum += phong(color, n, -d, point, lights, hits.visible[i], shading, cutoff);
        }
        image.at(x, y) = sum * inv_spp;
      }
    });
  });
  return image;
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

ErrorView shade_error(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                      NormalMethod method, const RenderSettings& settings, NormalMethod reference) {
  const std::vector<PartShading> parts = part_shading(scene, posed, method, settings.shading);
  const std::vector<PartShading> reference_parts =
      part_shading(scene, posed, reference, settings.shading);
  static const Colormap colormap;
  ErrorView view;
  view.image = Image(hits.width, hits.height);
  view.pixel_deg.assign(std::size_t(hits.width) * hits.height,
                        std::numeric_limits<float>::quiet_NaN());
  const int spp = hits.spp;
  const float inv_spp = 1.0f / float(spp);
  const float scale = settings.error_max_deg > 0.0f ? 1.0f / settings.error_max_deg : 0.0f;
  std::vector<double> row_max(hits.height, 0.0), row_sum(hits.height, 0.0);
  std::vector<std::size_t> row_count(hits.height, 0);
  run_with_threads(settings.threads, [&] {
    tbb::parallel_for(0, hits.height, [&](int y) {
      for (int x = 0; x < hits.width; ++x) {
        glm::vec3 sum(0.0f);
        double pixel_sum = 0.0;
        int pixel_hits = 0;
        const std::size_t first = (std::size_t(y) * hits.width + x) * spp;
        for (std::size_t i = first; i < first + spp; ++i) {
          const int32_t p = hits.part[i];
          if (p < 0) {
            sum += settings.shading.background;
            continue;
          }
          const uint32_t tri = hits.triangle[i];
          const glm::vec3 a = interpolate_normal(parts[p], tri, hits.u[i], hits.v[i]);
          const glm::vec3 b = interpolate_normal(reference_parts[p], tri, hits.u[i], hits.v[i]);
          const double angle = angle_deg(a, b);
          sum += colormap(float(angle) * scale);
          pixel_sum += angle;
          ++pixel_hits;
          row_max[y] = std::max(row_max[y], angle);
        }
        view.image.at(x, y) = sum * inv_spp;
        if (pixel_hits) {
          view.pixel_deg[std::size_t(y) * hits.width + x] = float(pixel_sum / pixel_hits);
          row_sum[y] += pixel_sum;
          row_count[y] += std::size_t(pixel_hits);
        }
      }
    });
  });
  double total = 0.0;
  std::size_t count = 0;
  for (int y = 0; y < hits.height; ++y) {
    view.max_deg = std::max(view.max_deg, row_max[y]);
    total += row_sum[y];
    count += row_count[y];
  }
  view.mean_deg = count ? total / double(count) : 0.0;
  return view;
}

Image render_method(const RayScene& scene, const PosedCharacter& posed, const FrameView& view,
                    NormalMethod method, const RenderSettings& settings) {
  const FrameHits hits = trace_frame(scene, view, settings);
  return shade_method(hits, scene, posed, view, method, settings);
}

}  // namespace skinray

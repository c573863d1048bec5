#include "renderer/tracing/frame_tracer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <tbb/parallel_for.h>

#include "renderer/tracing/phong.h"
#include "skinning/base/input_error.h"

namespace skinray {

namespace {

bool finite(glm::vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

void check_traceable(const FrameView& view, const std::string& source) {
  const Camera& camera = view.camera;
  Bounds eye;
  eye.extend(camera.position);
  check_traceable(eye, source, "the camera");
  const bool axes = finite(camera.forward) && finite(camera.right) && finite(camera.up) &&
                    std::isfinite(camera.vertical_fov_deg) && std::isfinite(camera.aspect) &&
                    std::isfinite(camera.window_lo.x) && std::isfinite(camera.window_lo.y) &&
                    std::isfinite(camera.window_hi.x) && std::isfinite(camera.window_hi.y) &&
                    camera.window_hi.x > camera.window_lo.x &&
                    camera.window_hi.y > camera.window_lo.y;
  if (!axes) throw InputError(source + ": the camera's directions are not finite");
  for (const Light& light : view.lights) {
    Bounds where;
    where.extend(light.position);
    check_traceable(where, source, "a light");
    if (!finite(light.direction)) throw InputError(source + ": a light's direction is not finite");
  }
}

namespace {

// A small integer hash (PCG output permutation): jitter that depends only on the sample.
inline uint32_t hash_u32(uint32_t v) {
  const uint32_t state = v * 747796405u + 2891336453u;
  const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
// Where sample s falls inside a pixel: cell s of a grid x grid, jittered by hashes of the pixel
// and s; the centre for 1 spp. What depends on s only is hashed once (per packet), so that the
// per-ray part is two hashes.
class SampleJitter {
 public:
  SampleJitter(int s, int spp, int grid)
      : centre_(spp == 1),
        cell_x_(float(s % grid)),
        cell_y_(float(s / grid)),
        cells_(float(grid)),
        seed_x_(hash_u32(uint32_t(s) ^ hash_u32(0x9e3779b9u))),
        seed_y_(hash_u32(uint32_t(s) ^ hash_u32(0x85ebca6bu))) {}
  glm::vec2 offset(int x, int y) const {
    if (centre_) return {0.5f, 0.5f};
    const uint32_t pixel = uint32_t(y) * 65536u + uint32_t(x);
    return {(cell_x_ + unit(hash_u32(pixel ^ seed_x_))) / cells_,
            (cell_y_ + unit(hash_u32(pixel ^ seed_y_))) / cells_};
  }

 private:
  static float unit(uint32_t h) { return float(h >> 8) * (1.0f / 16777216.0f); }
  bool centre_;
  float cell_x_, cell_y_, cells_;
  uint32_t seed_x_, seed_y_;
};

constexpr int kTile = 16;  // pixels; packets are 4 x 4 pixels of one sample index
constexpr int kPacket = 4;

// What every packet of a frame shares.
struct FrameRays {
  const RayScene& scene;
  const FrameView& view;
  PixelRays rays;
  int frame_width, frame_height, spp, grid;
  float shadow_offset;  // shadow rays start this far off the surface, along the normal
  bool shadows;
};

// One 4 x 4 packet of primary rays (sample s of each pixel), its hits and its shadow rays.
class Packet {
 public:
  Packet(const FrameRays& frame, FrameHits& hits) : frame_(frame), hits_(hits) {
    rtcInitIntersectContext(&context_);
    context_.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    // Embree writes only tfar and the hit: what every ray shares is set once per packet.
    const glm::vec3 origin = frame_.view.camera.position;
    for (int k = 0; k < 16; ++k) {
      ray_.ray.org_x[k] = origin.x, ray_.ray.org_y[k] = origin.y, ray_.ray.org_z[k] = origin.z;
      ray_.ray.tnear[k] = 0.0f;
      ray_.ray.time[k] = 0.0f;
      ray_.ray.mask[k] = 0xffffffffu;
      ray_.ray.id[k] = unsigned(k);
      ray_.ray.flags[k] = 0;
      shadow_.tnear[k] = 0.0f;
      shadow_.time[k] = 0.0f;
      shadow_.mask[k] = 0xffffffffu;
      shadow_.id[k] = unsigned(k);
      shadow_.flags[k] = 0;
    }
  }

  // Traces sample s of the pixels (bx..bx+3, by..by+3) of the frame; returns the shadow rays cast.
  std::size_t trace(int bx, int by, int s) {
    generate(bx, by, s);
    rtcIntersect16(valid_, frame_.scene.get(), &context_, &ray_);
    store_hits();
    std::size_t shadow_rays = 0;
    for (int l = 0; l < int(frame_.view.lights.size()); ++l) shadow_rays += trace_shadows(l);
    return shadow_rays;
  }

 private:
  void generate(int bx, int by, int s) {
    const PixelRect& region = hits_.region;
    const SampleJitter jitter(s, frame_.spp, frame_.grid);
    const int spp = frame_.spp;
    for (int k = 0; k < 16; ++k) {
      const int x = bx + k % kPacket, y = by + k / kPacket;
      valid_[k] = (x < region.x + region.width && y < region.y + region.height) ? -1 : 0;
      ray_.ray.tfar[k] = std::numeric_limits<float>::infinity();
      ray_.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      glm::vec3 d(0.0f, 0.0f, -1.0f);
      if (valid_[k]) {
        const glm::vec2 o = jitter.offset(x, y);
        d = frame_.rays.direction(float(x) + o.x, float(y) + o.y);
        index_[k] = (std::size_t(y - region.y) * hits_.width + (x - region.x)) * spp + s;
      }
      ray_.ray.dir_x[k] = d.x, ray_.ray.dir_y[k] = d.y, ray_.ray.dir_z[k] = d.z;
    }
  }

  void store_hits() {
    for (int k = 0; k < 16; ++k) {
      if (!valid_[k]) continue;
      const std::size_t i = index_[k];
      const glm::vec3 d(ray_.ray.dir_x[k], ray_.ray.dir_y[k], ray_.ray.dir_z[k]);
      hits_.dir_x[i] = d.x, hits_.dir_y[i] = d.y, hits_.dir_z[i] = d.z;
      hits_.visible[i] = 0;
      // (A hit at an infinite distance, from float overflow in the triangle test, is none.)
      if (ray_.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID || !std::isfinite(ray_.ray.tfar[k])) {
        hits_.part[i] = -1;
        valid_[k] = 0;
        continue;
      }
      const unsigned part = ray_.hit.geomID[k], tri = ray_.hit.primID[k];
      hits_.part[i] = int32_t(part);
      hits_.triangle[i] = tri;
      hits_.u[i] = ray_.hit.u[k], hits_.v[i] = ray_.hit.v[k];
      hits_.t[i] = ray_.ray.tfar[k];
      // The geometric normal by the triangle's winding, turned towards the viewer.
      const glm::uvec3 c = frame_.scene.prepared().parts[part].triangles[tri];
      const float* p = frame_.scene.vertices(part);
      const glm::vec3 p0(p[3 * c.x], p[3 * c.x + 1], p[3 * c.x + 2]);
      const glm::vec3 p1(p[3 * c.y], p[3 * c.y + 1], p[3 * c.y + 2]);
      const glm::vec3 p2(p[3 * c.z], p[3 * c.z + 1], p[3 * c.z + 2]);
      glm::vec3 n = glm::cross(p1 - p0, p2 - p0);
      // Scaled to its largest component first: |n|^2 of a large triangle overflows float.
      const float largest = std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)});
      if (largest > 0.0f) n /= largest;
      const float length = glm::length(n);
      n = length > 0.0f ? n / length : -d;
      const bool back = glm::dot(n, d) > 0.0f;
      if (back) n = -n;
      hits_.side[i] = back ? -1 : 1;
      hits_.ng_x[i] = n.x, hits_.ng_y[i] = n.y, hits_.ng_z[i] = n.z;
      point_[k] = frame_.view.camera.position + ray_.ray.tfar[k] * d;
      normal_[k] = n;
    }
  }

  // Marks light l visible at the packet's hits it reaches; returns the shadow rays cast.
  std::size_t trace_shadows(int l) {
    const Light& light = frame_.view.lights[l];
    const bool cast = frame_.shadows && light.casts_shadows;
    std::size_t active = 0;
    for (int k = 0; k < 16; ++k) {
      shadow_valid_[k] = 0;
      if (!valid_[k]) continue;
      const glm::vec3 to_light = direction_to_light(light, point_[k]);
      // A light behind the geometric surface cannot reach the visible side.
      if (glm::dot(normal_[k], to_light) <= 0.0f) continue;
      if (!cast) {
        hits_.visible[index_[k]] |= uint8_t(1u << l);
        continue;
      }
      const glm::vec3 origin = point_[k] + frame_.shadow_offset * normal_[k];
      shadow_.org_x[k] = origin.x, shadow_.org_y[k] = origin.y, shadow_.org_z[k] = origin.z;
      shadow_.dir_x[k] = to_light.x, shadow_.dir_y[k] = to_light.y, shadow_.dir_z[k] = to_light.z;
      shadow_.tfar[k] = light.kind == Light::Kind::kPoint ? glm::length(light.position - origin)
                                                          : std::numeric_limits<float>::infinity();
      shadow_valid_[k] = -1;
      ++active;
    }
    if (!active) return 0;
    rtcOccluded16(shadow_valid_, frame_.scene.get(), &context_, &shadow_);
    for (int k = 0; k < 16; ++k)
      if (shadow_valid_[k] && shadow_.tfar[k] >= 0.0f)  // tfar = -inf when occluded
        hits_.visible[index_[k]] |= uint8_t(1u << l);
    return active;
  }

  const FrameRays& frame_;
  FrameHits& hits_;
  RTCIntersectContext context_;
  alignas(64) RTCRayHit16 ray_;
  alignas(64) RTCRay16 shadow_;
  alignas(64) int valid_[16];
  alignas(64) int shadow_valid_[16];
  std::array<std::size_t, 16> index_{};
  std::array<glm::vec3, 16> point_{}, normal_{};
};

FrameRays frame_rays(const RayScene& scene, const FrameView& view, const RenderSettings& settings) {
  if (settings.width <= 0 || settings.height <= 0 || settings.spp <= 0)
    throw std::invalid_argument("trace_frame: size and samples must be positive");
  if (view.lights.size() > kMaxLights)
    throw std::invalid_argument("trace_frame: at most " + std::to_string(kMaxLights) + " lights");
  const glm::vec3 extent = scene.bounds().extent();
  return FrameRays{scene,
                   view,
                   PixelRays(view.camera, settings.width, settings.height),
                   settings.width,
                   settings.height,
                   settings.spp,
                   int(std::ceil(std::sqrt(double(settings.spp)))),
                   1e-4f * std::max({extent.x, extent.y, extent.z, 1e-3f}),
                   settings.shading.shadows};
}

void resize_hits(FrameHits& hits, PixelRect region, int spp) {
  hits.region = region;
  hits.width = region.width, hits.height = region.height, hits.spp = spp;
  const std::size_t n = std::size_t(region.width) * region.height * spp;
  hits.part.resize(n);
  hits.triangle.resize(n);
  hits.u.resize(n), hits.v.resize(n), hits.t.resize(n);
  hits.dir_x.resize(n), hits.dir_y.resize(n), hits.dir_z.resize(n);
  hits.ng_x.resize(n), hits.ng_y.resize(n), hits.ng_z.resize(n);
  hits.side.resize(n);
  hits.visible.resize(n);
  hits.primary_rays = n;
  hits.shadow_rays = 0;
}

// Traces the pixels of `block` (inside hits.region) into `hits`; returns the shadow rays cast.
std::size_t trace_block(const FrameRays& frame, PixelRect block, FrameHits& hits) {
  Packet packet(frame, hits);
  std::size_t shadow_rays = 0;
  for (int by = block.y; by < block.y + block.height; by += kPacket)
    for (int bx = block.x; bx < block.x + block.width; bx += kPacket)
      for (int s = 0; s < frame.spp; ++s) shadow_rays += packet.trace(bx, by, s);
  return shadow_rays;
}

}  // namespace

glm::vec2 pixel_sample_offset(int x, int y, int s, int spp) {
  const int grid = int(std::ceil(std::sqrt(double(spp))));
  return SampleJitter(s, spp, grid).offset(x, y);
}

void trace_region(const RayScene& scene, const FrameView& view, const RenderSettings& settings,
                  PixelRect region, FrameHits& hits) {
  const FrameRays frame = frame_rays(scene, view, settings);
  if (region.x < 0 || region.y < 0 || region.width <= 0 || region.height <= 0 ||
      region.x + region.width > settings.width || region.y + region.height > settings.height)
    throw std::invalid_argument("trace_region: the region is not inside the frame");
  resize_hits(hits, region, settings.spp);
  hits.shadow_rays = trace_block(frame, region, hits);
}

FrameHits trace_frame(const RayScene& scene, const FrameView& view,
                      const RenderSettings& settings) {
  FrameHits hits;
  trace_frame(scene, view, settings, hits);
  return hits;
}

void trace_frame(const RayScene& scene, const FrameView& view, const RenderSettings& settings,
                 FrameHits& hits) {
  check_traceable(view, scene.prepared().character->source);
  const FrameRays frame = frame_rays(scene, view, settings);
  resize_hits(hits, PixelRect{0, 0, settings.width, settings.height}, settings.spp);
  const int tiles_x = (hits.width + kTile - 1) / kTile;
  const int tiles_y = (hits.height + kTile - 1) / kTile;
  std::atomic<std::size_t> shadow_rays{0};
  tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
    const int x = (tile % tiles_x) * kTile, y = (tile / tiles_x) * kTile;
    const PixelRect block{x, y, std::min(kTile, hits.width - x), std::min(kTile, hits.height - y)};
    shadow_rays += trace_block(frame, block, hits);
  });
  hits.shadow_rays = shadow_rays;
}

}  // namespace skinray

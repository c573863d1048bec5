// Primary and shadow rays of one frame, cast once per pixel sample and stored as hits (part,
// triangle, barycentrics, geometric normal, which lights are visible), so that every method's
// image and every error view can be shaded from the same hits. A region of the frame at a time:
// the renderer traces and shades tile by tile, so memory does not grow with the frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/tracing/ray_scene.h"
#include "renderer/tracing/render_settings.h"
#include "scenes/camera.h"
#include "scenes/lights.h"

namespace skinray {

inline constexpr int kMaxLights = 8;  // visibility is a bit mask per sample

// Camera and lights of one frame.
struct FrameView {
  Camera camera;
  std::vector<Light> lights;
};

// Throws InputError naming `source` unless the camera and the lights are finite and within
// kMaxTraceCoordinate (ray_scene.h): no ray that Embree would refuse is ever cast. trace_frame
// and render_panels check their view so, once, on the calling thread.
void check_traceable(const FrameView& view, const std::string& source);

// A rectangle of pixels of a frame; (x, y) its top-left pixel.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

// Stored primary hits of the pixels of `region`, struct-of-arrays. Sample s of the region's
// pixel (x, y) (relative to the region) is at index (y * width + x) * spp + s.
struct FrameHits {
  PixelRect region;           // which pixels of the frame
  int width = 0, height = 0;  // of the region
  int spp = 0;
  std::vector<int32_t> part;               // -1: the ray missed (background)
  std::vector<uint32_t> triangle;          // primitive index within the part
  std::vector<float> u, v;                 // Embree barycentrics: weights of corners 1 and 2
  std::vector<float> t;                    // ray distance to the hit
  std::vector<float> dir_x, dir_y, dir_z;  // unit primary ray direction
  // Unit geometric normal, turned to face the viewer.
  std::vector<float> ng_x, ng_y, ng_z;
  // -1 when the back side (by winding) was hit: shading normals are flipped with it.
  std::vector<int8_t> side;
  std::vector<uint8_t> visible;  // bit l: light l is unoccluded (and above the surface)
  std::size_t primary_rays = 0, shadow_rays = 0;

  std::size_t sample_count() const { return part.size(); }
  // Bytes of storage per sample (all the arrays above).
  static constexpr std::size_t kBytesPerSample = 4 * 2 + 4 * 3 + 4 * 3 + 4 * 3 + 1 + 1;
};

// Where sample s of pixel (x, y) lies inside the pixel, in [0, 1)^2: cell s of a
// ceil(sqrt(spp))^2 grid, jittered by a hash of (x, y, s); the pixel centre for spp = 1.
glm::vec2 pixel_sample_offset(int x, int y, int s, int spp);

// Casts the primary and the shadow rays of the pixels in `region` (inside the frame of
// settings.width x settings.height) into `hits`, reusing its storage. Serial: callers trace
// regions in parallel. Samples are stratified on a ceil(sqrt(spp))^2 grid (the first spp cells)
// and jittered by a hash of (pixel, sample), so a pixel's samples do not depend on the region
// or the thread that traces it. `view` must have passed check_traceable (its callers check it
// once, not per region). Throws std::invalid_argument for more than kMaxLights lights, a
// non-positive size or spp, or a region outside the frame.
void trace_region(const RayScene& scene, const FrameView& view, const RenderSettings& settings,
                  PixelRect region, FrameHits& hits);

// The whole frame at once (tiles in parallel with TBB). Memory grows with
// width x height x spp (FrameHits::kBytesPerSample each): for tests and small frames; the
// renderer (frame_renderer.h) traces tile by tile instead.
FrameHits trace_frame(const RayScene& scene, const FrameView& view, const RenderSettings& settings);
void trace_frame(const RayScene& scene, const FrameView& view, const RenderSettings& settings,
                 FrameHits& hits);

}  // namespace skinray

// Trace once, shade many: primary rays are cast once per pixel sample and the hits stored
// (part, triangle, barycentrics, geometric normal, which lights are visible); every method's
// shaded image and every error view is then computed from the same hits, so all panels share
// the geometry and differ only in their normals.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "renderer/image.h"
#include "renderer/ray_scene.h"
#include "renderer/render_settings.h"
#include "scenes/camera.h"
#include "scenes/lights.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

inline constexpr int kMaxLights = 8;  // visibility is a bit mask per sample

// Camera and lights of one frame.
struct FrameView {
  Camera camera;
  std::vector<Light> lights;
};

// The camera framed (settings.framing) on the box [lo, hi] at settings' aspect, and the default
// key/fill/rim lights scaled by settings.lights (a light of strength 0 is left out).
FrameView make_frame_view(glm::vec3 lo, glm::vec3 hi, const RenderSettings& settings);
// The same, framed on the posed character's bounds.
FrameView make_frame_view(const PosedCharacter& posed, const RenderSettings& settings);

// Stored primary hits, struct-of-arrays. Sample s of pixel (x, y) is at index
// (y * width + x) * spp + s.
struct FrameHits {
  int width = 0, height = 0, spp = 0;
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
};

// Where sample s of pixel (x, y) lies inside the pixel, in [0, 1)^2: cell s of a
// ceil(sqrt(spp))^2 grid, jittered by a hash of (x, y, s); the pixel centre for spp = 1.
glm::vec2 pixel_sample_offset(int x, int y, int s, int spp);

// Casts the primary and the shadow rays. Samples are stratified on a ceil(sqrt(spp))^2 grid
// (the first spp cells) and jittered by a hash of (pixel, sample), so the result does not depend
// on the thread count (settings.threads; tiles run in parallel with TBB).
// Throws std::invalid_argument for more than kMaxLights lights or a non-positive size or spp.
FrameHits trace_frame(const RayScene& scene, const FrameView& view, const RenderSettings& settings);
// The same into `hits`, reusing its storage (frame after frame: no new pages to fault in).
void trace_frame(const RayScene& scene, const FrameView& view, const RenderSettings& settings,
                 FrameHits& hits);

// The Phong image of `method`'s normals (posed must hold them): per sample the method normal
// interpolated with the barycentrics and normalized, the part's base colour factor times its
// texture (bilinear, sRGB decoded), averaged over the samples; background where nothing was hit.
Image shade_method(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                   const FrameView& view, NormalMethod method, const RenderSettings& settings);

// Per-pixel angle (degrees) between `method`'s and `reference`'s interpolated normals.
struct ErrorView {
  Image image;                   // colour map 0..settings.error_max_deg, background elsewhere
  std::vector<float> pixel_deg;  // per pixel: mean over its hit samples; NaN if none hit
  double max_deg = 0.0;          // over all hit samples
  double mean_deg = 0.0;         // over all hit samples
};
ErrorView shade_error(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                      NormalMethod method, const RenderSettings& settings,
                      NormalMethod reference = NormalMethod::kExact);

// The angle (degrees) between the two methods' interpolated normals at hit sample `i`
// (which must have part >= 0). Used by shade_error and by tests as the definition.
float sample_error_deg(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                       std::size_t i, NormalMethod method, NormalMethod reference);

// trace_frame + shade_method, for one image.
Image render_method(const RayScene& scene, const PosedCharacter& posed, const FrameView& view,
                    NormalMethod method, const RenderSettings& settings);

}  // namespace skinray

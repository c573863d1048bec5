// Trace once, shade many: every pixel sample's primary ray is cast once (frame_tracer.h) and
// every method's shaded image and every error view is computed from the same hits, so all
// panels share the geometry and differ only in their normals. render_panels does this tile by
// tile, so that memory is bounded by a tile's samples whatever the image size and spp.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/images/image.h"
#include "renderer/tracing/frame_tracer.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// The camera framed (settings.framing) on `bounds` at settings' aspect, and the default
// key/fill/rim lights scaled by settings.lights (a light of strength 0 is left out).
FrameView make_frame_view(const Bounds& bounds, const RenderSettings& settings);
// The same, framed on the posed character's bounds.
FrameView make_frame_view(const PosedCharacter& posed, const RenderSettings& settings);

// True when shading (shading.normal_maps) uses a normal map (part_normal_map,
// skinning/texture_sampling.h) on some part: the character must
// then be posed with tangents (pose_at's `tangents`).
bool shades_normal_maps(const PreparedCharacter& prepared, const ShadingSettings& shading);

// pose_at() for images shaded with `shading`: in parallel (TBB), and with tangents where a
// normal map shades (shades_normal_maps).
PosedCharacter pose_for_shading(const PreparedCharacter& prepared, int animation, double time,
                                std::span<const NormalMethod> methods, SkinningModel skinning,
                                const ShadingSettings& shading,
                                std::optional<glm::dvec3> origin = std::nullopt);

// One image made from the shared hits: `method`'s Phong image (kShaded); the per-sample angle
// between `method`'s and `reference`'s interpolated normals, colour-mapped from 0 to the error
// scale (kError: settings.error_max_deg, or with settings.auto_error_max auto_error_max_deg of
// every kError panel's hit pixels); or the signed Rec. 709 luminance of `method`'s Phong image
// minus `reference`'s (kDiff), in Colormap::diverging() from -s to +s, s = auto_diff_max of
// every kDiff panel's hit pixels (renderer/tracing/auto_scale.h).
struct PanelSpec {
  enum class Kind { kShaded, kError, kDiff };
  Kind kind = Kind::kShaded;
  NormalMethod method = NormalMethod::kExact;
  NormalMethod reference = NormalMethod::kExact;  // kError and kDiff
};

struct PanelImage {
  Image image;
  double max_deg = 0.0;   // kError: over all hit samples
  double mean_deg = 0.0;  // kError: over all hit samples
  // kError: the samples more than 90 degrees off (flipped normals, hatched), in pixels
  // (samples / spp).
  double flipped_pixels = 0.0;
  // Per pixel, NaN where no sample hit: kError the mean angle of its hit samples (degrees),
  // kDiff the luminance difference. Empty for kShaded.
  std::vector<float> pixel_values = {};
};

struct RenderedPanels {
  std::vector<PanelImage> panels;  // one per spec, in order
  double error_max_deg = 0.0;      // the kError panels' scale (0 without one)
  double diff_max = 0.0;           // the kDiff panels' scale, -diff_max..diff_max (0: none)
  // The display curve of the kShaded panels (and of the colours kDiff compares); none without.
  std::optional<ToneCurve> tone;
  // Seconds spent tracing and shading, as shares of the wall time of the whole call.
  double trace_seconds = 0.0, shade_seconds = 0.0;
  std::size_t hit_samples = 0;  // primary samples that hit the character (0: a blank image)
};

// Throws InputError naming `source` when no sample hit anything (`hit_samples` of
// RenderedPanels or a still): a still of the background alone is refused, not written. For
// stills only: a turntable frame may be empty on purpose.
void check_not_blank(std::size_t hit_samples, const std::string& source);

// Rec. 709 luminance Y of a linear RGB colour.
inline float rec709_luminance(glm::vec3 c) {
  return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

// Called with each tile's hits once they are traced, on the thread that traced them (so
// concurrently for different tiles): for whatever needs the hits themselves, e.g. which vertices
// the view sees (visible_vertices.h), without tracing again.
using TileHitsObserver = std::function<void(const FrameHits&)>;

// Traces the frame once and shades every spec from the same hits, tile by tile in parallel
// (TBB; renderer/parallel.h): the images are the same whatever the thread count. `posed` must hold
// the normals of every method the specs name.
RenderedPanels render_panels(const RayScene& scene, const PosedCharacter& posed,
                             const FrameView& view, const RenderSettings& settings,
                             std::span<const PanelSpec> specs,
                             const TileHitsObserver& observe_hits = {});

// Bytes of working memory render_panels needs beyond its output images of `pixels` pixels each
// (settings' spp and scale): one tile's hits per worker thread, each of `error_panels` kError
// panels' per-pixel angles, and with settings.auto_error_max every sample's angle of those
// panels while their colours wait for the scale (up to 256 MB; beyond, render_panels finds the
// scale by a first pass of the error panels alone: the same images, traced twice, in bounded
// memory).
std::size_t render_working_bytes(const RenderSettings& settings, std::size_t pixels, int threads,
                                 int error_panels = 0);

// One method's Phong image: render_panels with one kShaded spec.
Image render_method(const RayScene& scene, const PosedCharacter& posed, const FrameView& view,
                    NormalMethod method, const RenderSettings& settings);

// --- Shading of stored hits (a whole FrameHits at once; for tests and small frames) ---

// The Phong image of `method`'s normals over hits.region: per sample the method normal
// interpolated with the barycentrics (perturbed by the part's normal map) and normalized, the
// part's base colour factor times its texture (bilinear, sRGB decoded), averaged over the samples;
// background where nothing was hit.
Image shade_method(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                   const FrameView& view, NormalMethod method, const RenderSettings& settings);

// Per-pixel angle (degrees) between `method`'s and `reference`'s interpolated normals.
struct ErrorView {
  Image image;  // colour map 0..settings.error_max_deg (fixed), background elsewhere
  std::vector<float> pixel_deg;  // per pixel: mean over its hit samples; NaN if none hit
  double max_deg = 0.0;          // over all hit samples
  double mean_deg = 0.0;         // over all hit samples
};
ErrorView shade_error(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                      NormalMethod method, const RenderSettings& settings,
                      NormalMethod reference = NormalMethod::kExact);

// The angle (degrees) between the two methods' interpolated normals at hit sample `i`
// (which must have part >= 0). Used by tests as the definition of the error views.
float sample_error_deg(const FrameHits& hits, const RayScene& scene, const PosedCharacter& posed,
                       std::size_t i, NormalMethod method, NormalMethod reference);

}  // namespace skinray

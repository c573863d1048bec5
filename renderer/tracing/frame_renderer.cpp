#include "renderer/tracing/frame_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "renderer/images/colormap.h"
#include "renderer/parallel.h"
#include "renderer/tracing/auto_scale.h"
#include "renderer/tracing/panel_pixels.h"
#include "renderer/tracing/phong.h"
#include "skinning/base/input_error.h"
#include "skinning/base/timer.h"

namespace skinray {

bool shades_normal_maps(const PreparedCharacter& prepared, const ShadingSettings& shading) {
  if (!shading.normal_maps) return false;
  for (std::size_t p = 0; p < prepared.parts.size(); ++p)
    if (part_normal_map(prepared, p)) return true;
  return false;
}

PosedCharacter pose_for_shading(const PreparedCharacter& prepared, int animation, double time,
                                std::span<const NormalMethod> methods, SkinningModel skinning,
                                const ShadingSettings& shading, std::optional<glm::dvec3> origin) {
  return pose_at(prepared, animation, time, methods, tbb_ranges(), skinning,
                 shades_normal_maps(prepared, shading), origin);
}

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
    std::vector<float> sample_deg(hits.spp);
    for (int x = 0; x < hits.width; ++x) {
      const std::size_t pixel = std::size_t(y) * hits.width + x;
      const AngleSum angles = shade.angles(hits, pixel * hits.spp, sample_deg.data());
      view.image.at(x, y) = shade.color(sample_deg.data(), hits.spp, settings.error_max_deg, x, y);
      view.pixel_deg[pixel] = pixel_mean_deg(angles);
      rows[y].add(angles);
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

namespace {

// Bytes of every sample's angle of `error_panels` kError panels, kept until an automatic scale
// is known. Above kMaxDeferredBytes (many samples per pixel) render_panels finds the scale by
// a pass of the error panels alone instead, tracing twice but bounded in memory.
constexpr std::size_t kMaxDeferredBytes = std::size_t{256} << 20;
std::size_t deferred_angle_bytes(std::size_t pixels, int spp, int error_panels) {
  return std::size_t(std::max(error_panels, 0)) * pixels * spp * sizeof(float);
}

}  // namespace

std::size_t render_working_bytes(const RenderSettings& settings, std::size_t pixels, int threads,
                                 int error_panels) {
  const int side = tile_side(settings.spp);
  const std::size_t tiles =
      std::size_t(std::max(threads, 1)) * side * side * settings.spp * FrameHits::kBytesPerSample;
  const std::size_t angles = deferred_angle_bytes(pixels, settings.spp, error_panels);
  const std::size_t deferred = settings.auto_error_max && angles <= kMaxDeferredBytes ? angles : 0;
  // Per pixel of each kError panel: its mean angle.
  const std::size_t values = std::size_t(std::max(error_panels, 0)) * pixels * sizeof(float);
  return tiles + deferred + values;
}

namespace {

// The index of the kShaded spec of `method`, or -1.
int shaded_spec(std::span<const PanelSpec> specs, NormalMethod method) {
  for (std::size_t k = 0; k < specs.size(); ++k)
    if (specs[k].kind == PanelSpec::Kind::kShaded && specs[k].method == method) return int(k);
  return -1;
}

// All values of the panels of `kind`, for a scale shared by them.
std::vector<float> values_of(const RenderedPanels& rendered, std::span<const PanelSpec> specs,
                             PanelSpec::Kind kind) {
  std::vector<float> values;
  for (std::size_t k = 0; k < specs.size(); ++k)
    if (specs[k].kind == kind)
      values.insert(values.end(), rendered.panels[k].pixel_values.begin(),
                    rendered.panels[k].pixel_values.end());
  return values;
}

}  // namespace

RenderedPanels render_panels(const RayScene& scene, const PosedCharacter& posed,
                             const FrameView& view, const RenderSettings& settings,
                             std::span<const PanelSpec> specs,
                             const TileHitsObserver& observe_hits) {
  using Kind = PanelSpec::Kind;
  std::vector<PanelSpec> error_specs;
  for (const PanelSpec& spec : specs)
    if (spec.kind == Kind::kError) error_specs.push_back(spec);
  // The colours of the error panels wait for an automatic scale, unless that takes too much
  // memory: then a first pass of the error panels alone finds the scale.
  const bool defer =
      settings.auto_error_max &&
      deferred_angle_bytes(std::size_t(settings.width) * settings.height, settings.spp,
                           int(error_specs.size())) <= kMaxDeferredBytes;
  if (settings.auto_error_max && !defer) {
    RenderSettings fixed = settings;
    fixed.auto_error_max = false;
    const RenderedPanels first = render_panels(scene, posed, view, fixed, error_specs);
    fixed.error_max_deg = float(auto_error_max_deg(values_of(first, error_specs, Kind::kError)));
    RenderedPanels result = render_panels(scene, posed, view, fixed, specs, observe_hits);
    result.trace_seconds += first.trace_seconds;
    result.shade_seconds += first.shade_seconds;
    return result;
  }
  // Here, on the calling thread, rather than first in a worker's tile.
  check_traceable(view, scene.prepared().character->source);
  const Timer wall;
  const std::size_t pixels = std::size_t(settings.width) * settings.height;
  const int spp = settings.spp;
  std::vector<std::optional<PhongPixels>> phong(specs.size());
  std::vector<std::optional<ErrorPixels>> error(specs.size());
  // kDiff: the Phong colours of its method and reference, from their kShaded panels when the
  // specs have them (no second shading), else shaded here.
  struct DiffSources {
    int method = -1, reference = -1;
    std::optional<PhongPixels> own_method, own_reference;
  };
  std::vector<DiffSources> diff(specs.size());
  std::vector<std::vector<float>> diff_coverage(specs.size());
  // With an automatic scale, each kError sample's angle until the scale is known.
  std::vector<std::vector<float>> deferred_deg(specs.size());
  RenderedPanels result;
  bool any_error = false, any_diff = false;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const PanelSpec& spec = specs[k];
    result.panels.push_back({.image = Image(settings.width, settings.height)});
    if (spec.kind == Kind::kShaded) {
      phong[k].emplace(scene, posed, view, spec.method, settings);
    } else if (spec.kind == Kind::kError) {
      any_error = true;
      error[k].emplace(scene, posed, spec.method, spec.reference, settings);
      result.panels[k].pixel_values.resize(pixels);
      if (defer) deferred_deg[k].resize(pixels * spp);
    } else {
      any_diff = true;
      DiffSources& d = diff[k];
      d.method = shaded_spec(specs, spec.method);
      d.reference = shaded_spec(specs, spec.reference);
      if (d.method < 0) d.own_method.emplace(scene, posed, view, spec.method, settings);
      if (d.reference < 0) d.own_reference.emplace(scene, posed, view, spec.reference, settings);
      result.panels[k].pixel_values.resize(pixels);
      diff_coverage[k].resize(pixels);
    }
  }
  for (std::size_t k = 0; k < specs.size() && !result.tone; ++k) {
    const DiffSources& d = diff[k];
    const std::optional<PhongPixels>& shaded = phong[k] ? phong[k] : d.own_method;
    if (shaded) result.tone = shaded->tone();
  }
  const float fixed_error_max = settings.error_max_deg;

  const int side = tile_side(spp);
  const int tiles_x = (settings.width + side - 1) / side;
  const int tiles_y = (settings.height + side - 1) / side;
  const int tiles = tiles_x * tiles_y;
  // Per tile and error panel, summed in tile order afterwards: the same for any thread count.
  std::vector<AngleSum> tile_angles(std::size_t(tiles) * specs.size());
  std::vector<double> trace_time(tiles), shade_time(tiles);
  std::vector<std::size_t> tile_hits(tiles);
  tbb::enumerable_thread_specific<FrameHits> worker_hits;
  const std::vector<float> no_samples(static_cast<std::size_t>(spp));
  tbb::enumerable_thread_specific<std::vector<float>> worker_samples(no_samples);
  tbb::parallel_for(0, tiles, [&](int tile) {
    const int x0 = (tile % tiles_x) * side, y0 = (tile / tiles_x) * side;
    const PixelRect region{x0, y0, std::min(side, settings.width - x0),
                           std::min(side, settings.height - y0)};
    FrameHits& hits = worker_hits.local();
    std::vector<float>& samples = worker_samples.local();
    Timer timer;
    trace_region(scene, view, settings, region, hits);
    trace_time[tile] = timer.lap();
    tile_hits[tile] = std::size_t(
        std::count_if(hits.part.begin(), hits.part.end(), [](int32_t part) { return part >= 0; }));
    if (observe_hits) observe_hits(hits);
    // kDiff last: it reads the kShaded panels' pixels of this tile.
    for (const bool diff_pass : {false, true})
      for (std::size_t k = 0; k < specs.size(); ++k) {
        if ((specs[k].kind == Kind::kDiff) != diff_pass) continue;
        PanelImage& panel = result.panels[k];
        AngleSum& angles = tile_angles[std::size_t(tile) * specs.size() + k];
        for (int y = 0; y < region.height; ++y)
          for (int x = 0; x < region.width; ++x) {
            const std::size_t first = (std::size_t(y) * region.width + x) * hits.spp;
            const std::size_t pixel = std::size_t(region.y + y) * settings.width + region.x + x;
            glm::vec3& out = panel.image.pixels[pixel];
            if (phong[k]) {
              out = (*phong[k])(hits, first);
            } else if (error[k]) {
              float* sample_deg = defer ? &deferred_deg[k][pixel * spp] : samples.data();
              const AngleSum e = error[k]->angles(hits, first, sample_deg);
              if (!defer)
                out = error[k]->color(sample_deg, spp, fixed_error_max, region.x + x, region.y + y);
              panel.pixel_values[pixel] = pixel_mean_deg(e);
              angles.add(e);
            } else {
              const DiffSources& d = diff[k];
              const glm::vec3 a = d.method >= 0 ? result.panels[d.method].image.pixels[pixel]
                                                : (*d.own_method)(hits, first);
              const glm::vec3 b = d.reference >= 0 ? result.panels[d.reference].image.pixels[pixel]
                                                   : (*d.own_reference)(hits, first);
              int hit = 0;
              for (int s = 0; s < spp; ++s) hit += hits.part[first + s] >= 0;
              diff_coverage[k][pixel] = float(hit) / float(spp);
              panel.pixel_values[pixel] = hit ? rec709_luminance(a) - rec709_luminance(b)
                                              : std::numeric_limits<float>::quiet_NaN();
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
    result.panels[k].flipped_pixels = double(total.flipped) / double(settings.spp);
  }

  // The scales need every pixel: the panels waiting for theirs are coloured now.
  const Timer colouring;
  if (any_error) {
    result.error_max_deg =
        defer ? auto_error_max_deg(values_of(result, specs, Kind::kError)) : fixed_error_max;
    if (defer)
      for (std::size_t k = 0; k < specs.size(); ++k) {
        if (!error[k]) continue;
        tbb::parallel_for(std::size_t{0}, pixels, [&](std::size_t pixel) {
          result.panels[k].image.pixels[pixel] = error[k]->color(
              &deferred_deg[k][pixel * spp], spp, float(result.error_max_deg),
              int(pixel % std::size_t(settings.width)), int(pixel / std::size_t(settings.width)));
        });
      }
  }
  if (any_diff) {
    result.diff_max = settings.diff_max > 0.0f
                          ? double(settings.diff_max)
                          : auto_diff_max(values_of(result, specs, Kind::kDiff));
    for (std::size_t k = 0; k < specs.size(); ++k) {
      if (specs[k].kind != Kind::kDiff) continue;
      tbb::parallel_for(std::size_t{0}, pixels, [&](std::size_t pixel) {
        result.panels[k].image.pixels[pixel] =
            diff_color(result.panels[k].pixel_values[pixel], diff_coverage[k][pixel],
                       result.diff_max, settings.shading.background);
      });
    }
  }
  const double colouring_seconds = colouring.seconds();

  double trace_sum = 0.0, shade_sum = 0.0;
  for (int tile = 0; tile < tiles; ++tile)
    trace_sum += trace_time[tile], shade_sum += shade_time[tile];
  for (std::size_t hits : tile_hits) result.hit_samples += hits;
  const double busy = trace_sum + shade_sum, seconds = wall.seconds() - colouring_seconds;
  result.trace_seconds = busy > 0.0 ? seconds * trace_sum / busy : 0.0;
  result.shade_seconds = (busy > 0.0 ? seconds * shade_sum / busy : 0.0) + colouring_seconds;
  return result;
}

void check_not_blank(std::size_t hit_samples, const std::string& source) {
  if (hit_samples == 0)
    throw InputError(source +
                     ": the image would be blank: no ray hit the character (nothing to see from "
                     "this camera, or only degenerate triangles)");
}

Image render_method(const RayScene& scene, const PosedCharacter& posed, const FrameView& view,
                    NormalMethod method, const RenderSettings& settings) {
  const PanelSpec spec{PanelSpec::Kind::kShaded, method};
  return std::move(
      render_panels(scene, posed, view, settings, std::span(&spec, 1)).panels[0].image);
}

}  // namespace skinray

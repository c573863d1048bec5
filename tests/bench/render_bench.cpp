// The tracer's speed on a real character: a full render (trace + shade, hit storage reused
// between iterations) against a bare Embree loop that casts the same primary and shadow rays
// with no storing or shading, in one run;
// packets against single rays; the whole comparison still.
//   build/tests/bench/render_bench --benchmark_counters_tabular=true
// Character: CesiumMan from the shared models (the built-in arm at resolution 128 if absent).
// Counter rays_per_s counts primary plus shadow rays.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <limits>
#include <memory>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "renderer/figures/compare_still.h"
#include "renderer/images/image_output.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/phong.h"
#include "renderer/tracing/ray_scene.h"
#include "scenes/builtin_characters.h"
#include "scenes/gltf_loader.h"
#include "skinning/animation.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

struct Fixture {
  Character character;
  PreparedCharacter prepared;
  PosedCharacter posed;
  EmbreeDevice device;
  std::unique_ptr<RayScene> scene;
  RenderSettings settings;
  FrameView view;

  Fixture() {
    const std::filesystem::path cesium =
        std::filesystem::path(SKINRAY_SHARED_MODELS) / "CesiumMan.glb";
    character =
        std::filesystem::exists(cesium) ? load_gltf(cesium) : make_builtin_character("arm", 128);
    prepared = prepare_character(character);
    const int animation = character.animations.empty() ? -1 : 0;
    const double time = animation < 0 ? 0.0 : most_bent_time(character, animation);
    posed = pose_character(prepared, sample_frame_pose(character, animation, time),
                           kLinearBlendMethods);
    scene = std::make_unique<RayScene>(device, prepared, posed);
    settings.width = 640, settings.height = 480, settings.spp = 4;
    view = make_frame_view(posed, settings);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void set_rays(benchmark::State& state, std::size_t rays_per_iteration) {
  state.counters["rays_per_s"] = benchmark::Counter(
      double(rays_per_iteration) * double(state.iterations()), benchmark::Counter::kIsRate);
}

// What `skinray render` does: render_method, traced and shaded tile by tile.
void BM_FullRender(benchmark::State& state) {
  Fixture& f = fixture();
  const FrameHits hits = trace_frame(*f.scene, f.view, f.settings);  // for the ray count
  for (auto _ : state) {
    const Image image = render_method(*f.scene, f.posed, f.view, NormalMethod::kExact, f.settings);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  set_rays(state, hits.primary_rays + hits.shadow_rays);
}

// render_method at 1920x1080, 4 spp, on 1 and on 2 threads (a TBB arena of that size): how the
// tracing and shading scale, with nothing else in the process (the command's whole-process time
// also holds OpenImageIO's load, which overlaps them).
void BM_FullRender1080(benchmark::State& state) {
  Fixture& f = fixture();
  RenderSettings settings = f.settings;
  settings.width = 1920, settings.height = 1080;
  const FrameView view = make_frame_view(f.posed, settings);
  tbb::task_arena arena(int(state.range(0)));
  for (auto _ : state) {
    arena.execute([&] {
      const Image image = render_method(*f.scene, f.posed, view, NormalMethod::kExact, settings);
      benchmark::DoNotOptimize(image.pixels.data());
    });
  }
}

void BM_TraceOnly(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t rays = 0;
  FrameHits hits;
  for (auto _ : state) {
    trace_frame(*f.scene, f.view, f.settings, hits);
    benchmark::DoNotOptimize(hits.part.data());
    rays = hits.primary_rays + hits.shadow_rays;
  }
  set_rays(state, rays);
}

// The same rays as trace_frame (camera, jitter, shadow rule and offset) with rtcIntersect1 and
// rtcOccluded1, nothing stored: the floor a tracer built on Embree's single-ray API can reach.
// Parallel over rows with TBB as the renderer is.
void BM_BareEmbreeSingleRays(benchmark::State& state) {
  Fixture& f = fixture();
  const RenderSettings& s = f.settings;
  const Camera& camera = f.view.camera;
  const glm::vec3 extent = f.scene->bounds().extent();
  const float offset = 1e-4f * std::max({extent.x, extent.y, extent.z, 1e-3f});
  std::atomic<std::size_t> rays{0};
  for (auto _ : state) {
    rays = 0;
    tbb::parallel_for(0, s.height, [&](int y) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      std::size_t count = 0;
      for (int x = 0; x < s.width; ++x)
        for (int k = 0; k < s.spp; ++k) {
          const glm::vec2 o = pixel_sample_offset(x, y, k, s.spp);
          const glm::vec3 d = camera.ray_direction((x + o.x) / s.width, (y + o.y) / s.height);
          RTCRayHit ray{};
          ray.ray.org_x = camera.position.x, ray.ray.org_y = camera.position.y;
          ray.ray.org_z = camera.position.z;
          ray.ray.dir_x = d.x, ray.ray.dir_y = d.y, ray.ray.dir_z = d.z;
          ray.ray.tfar = std::numeric_limits<float>::infinity();
          ray.ray.mask = ~0u;
          ray.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(f.scene->get(), &context, &ray);
          ++count;
          if (ray.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
          glm::vec3 n = glm::normalize(glm::vec3(ray.hit.Ng_x, ray.hit.Ng_y, ray.hit.Ng_z));
          if (glm::dot(n, d) > 0.0f) n = -n;
          const glm::vec3 p = camera.position + ray.ray.tfar * d + offset * n;
          for (const Light& light : f.view.lights) {
            const glm::vec3 l = direction_to_light(light, p);
            if (glm::dot(n, l) <= 0.0f || !light.casts_shadows) continue;
            RTCRay shadow{};
            shadow.org_x = p.x, shadow.org_y = p.y, shadow.org_z = p.z;
            shadow.dir_x = l.x, shadow.dir_y = l.y, shadow.dir_z = l.z;
            shadow.tfar = light.kind == Light::Kind::kPoint
                              ? glm::length(light.position - p)
                              : std::numeric_limits<float>::infinity();
            shadow.mask = ~0u;
            rtcOccluded1(f.scene->get(), &context, &shadow);
            ++count;
            benchmark::DoNotOptimize(shadow.tfar);
          }
        }
      rays += count;
    });
  }
  set_rays(state, rays);
}

// The same rays again, through the packet API trace_frame uses (4 x 4 pixels of one sample
// index per rtcIntersect16, shadow rays per light in rtcOccluded16), nothing stored.
void BM_BareEmbreePackets(benchmark::State& state) {
  Fixture& f = fixture();
  const RenderSettings& s = f.settings;
  const Camera& camera = f.view.camera;
  const glm::vec3 extent = f.scene->bounds().extent();
  const float offset = 1e-4f * std::max({extent.x, extent.y, extent.z, 1e-3f});
  std::atomic<std::size_t> rays{0};
  for (auto _ : state) {
    rays = 0;
    tbb::parallel_for(0, (s.height + 3) / 4, [&](int row) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      alignas(64) RTCRayHit16 packet;
      alignas(64) RTCRay16 shadow;
      alignas(64) int valid[16];
      alignas(64) int shadow_valid[16];
      std::size_t count = 0;
      for (int bx = 0; bx < s.width; bx += 4)
        for (int k = 0; k < s.spp; ++k) {
          for (int i = 0; i < 16; ++i) {
            const int x = bx + i % 4, y = row * 4 + i / 4;
            valid[i] = x < s.width && y < s.height ? -1 : 0;
            const glm::vec2 o = pixel_sample_offset(x, y, k, s.spp);
            const glm::vec3 d = camera.ray_direction((x + o.x) / s.width, (y + o.y) / s.height);
            packet.ray.org_x[i] = camera.position.x;
            packet.ray.org_y[i] = camera.position.y;
            packet.ray.org_z[i] = camera.position.z;
            packet.ray.dir_x[i] = d.x, packet.ray.dir_y[i] = d.y, packet.ray.dir_z[i] = d.z;
            packet.ray.tnear[i] = 0.0f;
            packet.ray.tfar[i] = std::numeric_limits<float>::infinity();
            packet.ray.time[i] = 0.0f;
            packet.ray.mask[i] = ~0u;
            packet.ray.flags[i] = 0;
            packet.ray.id[i] = unsigned(i);
            packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            count += valid[i] ? 1 : 0;
          }
          rtcIntersect16(valid, f.scene->get(), &context, &packet);
          for (const Light& light : f.view.lights) {
            int active = 0;
            for (int i = 0; i < 16; ++i) {
              shadow_valid[i] = 0;
              if (!valid[i] || packet.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID ||
                  !light.casts_shadows)
                continue;
              const glm::vec3 d(packet.ray.dir_x[i], packet.ray.dir_y[i], packet.ray.dir_z[i]);
              glm::vec3 n = glm::normalize(
                  glm::vec3(packet.hit.Ng_x[i], packet.hit.Ng_y[i], packet.hit.Ng_z[i]));
              if (glm::dot(n, d) > 0.0f) n = -n;
              const glm::vec3 p = camera.position + packet.ray.tfar[i] * d + offset * n;
              const glm::vec3 l = direction_to_light(light, p);
              if (glm::dot(n, l) <= 0.0f) continue;
              shadow.org_x[i] = p.x, shadow.org_y[i] = p.y, shadow.org_z[i] = p.z;
              shadow.dir_x[i] = l.x, shadow.dir_y[i] = l.y, shadow.dir_z[i] = l.z;
              shadow.tnear[i] = 0.0f;
              shadow.tfar[i] = light.kind == Light::Kind::kPoint
                                   ? glm::length(light.position - p)
                                   : std::numeric_limits<float>::infinity();
              shadow.time[i] = 0.0f;
              shadow.mask[i] = ~0u;
              shadow.flags[i] = 0;
              shadow.id[i] = unsigned(i);
              shadow_valid[i] = -1;
              ++active;
            }
            if (!active) continue;
            rtcOccluded16(shadow_valid, f.scene->get(), &context, &shadow);
            count += std::size_t(active);
            benchmark::DoNotOptimize(shadow.tfar[0]);
          }
        }
      rays += count;
    });
  }
  set_rays(state, rays);
}

// Primary rays only, single rays against 16-ray packets of 4 x 4 pixels (what trace_frame uses).
void BM_PrimarySingle(benchmark::State& state) {
  Fixture& f = fixture();
  const RenderSettings& s = f.settings;
  for (auto _ : state) {
    tbb::parallel_for(0, s.height, [&](int y) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (int x = 0; x < s.width; ++x)
        for (int k = 0; k < s.spp; ++k) {
          const glm::vec2 o = pixel_sample_offset(x, y, k, s.spp);
          const glm::vec3 d =
              f.view.camera.ray_direction((x + o.x) / s.width, (y + o.y) / s.height);
          RTCRayHit ray{};
          ray.ray.org_x = f.view.camera.position.x, ray.ray.org_y = f.view.camera.position.y;
          ray.ray.org_z = f.view.camera.position.z;
          ray.ray.dir_x = d.x, ray.ray.dir_y = d.y, ray.ray.dir_z = d.z;
          ray.ray.tfar = std::numeric_limits<float>::infinity();
          ray.ray.mask = ~0u;
          ray.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(f.scene->get(), &context, &ray);
          benchmark::DoNotOptimize(ray.hit.geomID);
        }
    });
  }
  set_rays(state, std::size_t(s.width) * s.height * s.spp);
}

void BM_PrimaryPacket16(benchmark::State& state) {
  Fixture& f = fixture();
  const RenderSettings& s = f.settings;
  for (auto _ : state) {
    tbb::parallel_for(0, (s.height + 3) / 4, [&](int row) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      alignas(64) RTCRayHit16 packet;
      alignas(64) int valid[16];
      for (int bx = 0; bx < s.width; bx += 4)
        for (int k = 0; k < s.spp; ++k) {
          for (int i = 0; i < 16; ++i) {
            const int x = bx + i % 4, y = row * 4 + i / 4;
            valid[i] = x < s.width && y < s.height ? -1 : 0;
            const glm::vec2 o = pixel_sample_offset(x, y, k, s.spp);
            const glm::vec3 d =
                f.view.camera.ray_direction((x + o.x) / s.width, (y + o.y) / s.height);
            packet.ray.org_x[i] = f.view.camera.position.x;
            packet.ray.org_y[i] = f.view.camera.position.y;
            packet.ray.org_z[i] = f.view.camera.position.z;
            packet.ray.dir_x[i] = d.x, packet.ray.dir_y[i] = d.y, packet.ray.dir_z[i] = d.z;
            packet.ray.tnear[i] = 0.0f;
            packet.ray.tfar[i] = std::numeric_limits<float>::infinity();
            packet.ray.time[i] = 0.0f;
            packet.ray.mask[i] = ~0u;
            packet.ray.flags[i] = 0;
            packet.ray.id[i] = unsigned(i);
            packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          }
          rtcIntersect16(valid, f.scene->get(), &context, &packet);
          benchmark::DoNotOptimize(packet.hit.geomID[0]);
        }
    });
  }
  set_rays(state, std::size_t(s.width) * s.height * s.spp);
}

void BM_CompareStill(benchmark::State& state) {
  Fixture& f = fixture();
  const std::vector<NormalMethod> methods = default_compared_methods();
  for (auto _ : state) {
    const CompareStill still =
        render_compare_still(*f.scene, f.posed, f.view, methods, "bench", f.settings);
    benchmark::DoNotOptimize(still.layout.image.pixels.data());
  }
}

// With the close-up row (compare --focus auto): the second row should cost about the first.
void BM_CompareStillWithCloseUps(benchmark::State& state) {
  Fixture& f = fixture();
  const std::vector<NormalMethod> methods = default_compared_methods();
  for (auto _ : state) {
    const CompareStill still =
        render_compare_still(*f.scene, f.posed, f.view, methods, "bench", f.settings,
                             CompareStillOptions{.focus = {FocusRequest::Kind::kAuto}});
    benchmark::DoNotOptimize(still.layout.image.pixels.data());
  }
}

void BM_ShadeMethod(benchmark::State& state) {
  Fixture& f = fixture();
  const FrameHits hits = trace_frame(*f.scene, f.view, f.settings);
  for (auto _ : state) {
    const Image image =
        shade_method(hits, *f.scene, f.posed, f.view, NormalMethod::kEq2, f.settings);
    benchmark::DoNotOptimize(image.pixels.data());
  }
}

void BM_ShadeError(benchmark::State& state) {
  Fixture& f = fixture();
  const FrameHits hits = trace_frame(*f.scene, f.view, f.settings);
  for (auto _ : state) {
    const ErrorView error = shade_error(hits, *f.scene, f.posed, NormalMethod::kEq2, f.settings);
    benchmark::DoNotOptimize(error.image.pixels.data());
  }
}

// What write_image costs before the file is written: sRGB conversion and PNG encoding, in
// memory, of the full render at 640 x 480 and at 1920 x 1080 (one thread: the encoder's
// deflate is serial, so this is the part of a render that another core cannot take).
void BM_EncodePng(benchmark::State& state) {
  Fixture& f = fixture();
  RenderSettings settings = f.settings;
  settings.width = int(state.range(0)), settings.height = int(state.range(1));
  const Image image = render_method(*f.scene, f.posed, make_frame_view(f.posed, settings),
                                    NormalMethod::kExact, settings);
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "render_bench.png";
  std::size_t bytes = 0;
  for (auto _ : state) bytes = encode_image(image, path).size();
  state.counters["bytes"] = double(bytes);
}

BENCHMARK(BM_FullRender)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FullRender1080)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_BareEmbreeSingleRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareEmbreePackets)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TraceOnly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PrimarySingle)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PrimaryPacket16)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ShadeMethod)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ShadeError)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CompareStill)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CompareStillWithCloseUps)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EncodePng)
    ->Args({640, 480})
    ->Args({1920, 1080})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace skinray

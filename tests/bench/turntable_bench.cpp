// Turntable costs: refitting the Embree BVH between frames against rebuilding it (MEDIUM, as
// for a still), tracing speed after many refits against a fresh build over a whole animation,
// and a whole turntable in-process. Characters: the built-in arm tessellated to about the
// 61.7k triangles the issue quotes, and CesiumMan (largest shared model, 4.7k triangles).
//
//   build/tests/bench/turntable_bench --benchmark_repetitions=3
//       --benchmark_report_aggregates_only=true   (one line)
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <time.h>
#include <unistd.h>

#include "renderer/images/image_library.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "renderer/turntable/turntable.h"
#include "scenes/builtin_characters.h"
#include "scenes/gltf_loader.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 24;

// A character posed at every frame of a 24-frame turntable (positions and exact normals),
// with the frame views; built once per character.
struct Animated {
  Character character;
  std::unique_ptr<PreparedCharacter> prepared;
  std::vector<PosedCharacter> frames;
  std::vector<FrameView> views;
  TurntableMotion motion;
  RenderSettings settings;
  std::size_t triangles = 0;
};

const EmbreeDevice& device() {
  static const EmbreeDevice embree;
  return embree;
}

std::unique_ptr<Animated> animate(Character character) {
  auto a = std::make_unique<Animated>();
  a->character = std::move(character);
  a->prepared = std::make_unique<PreparedCharacter>(prepare_character(a->character));
  for (const PreparedMesh& mesh : a->prepared->parts) a->triangles += mesh.triangles.size();
  const Animation& animation = a->character.animations.at(0);
  a->motion = {.frame_count = kFrames, .end_time = animation.end_time()};
  a->settings.width = 640, a->settings.height = 480, a->settings.spp = 4;
  std::vector<double> times;
  const NormalMethod methods[] = {NormalMethod::kExact};
  for (int k = 0; k < kFrames; ++k) {
    times.push_back(a->motion.time(k));
    a->frames.push_back(pose_character(
        *a->prepared, sample_frame_pose(a->character, 0, a->motion.time(k)), methods));
  }
  a->views = turntable_views(animation_bounds(*a->prepared, 0, times), a->motion, a->settings);
  return a;
}

// character 0: the arm at resolution 111 (61.7k triangles); 1: CesiumMan.
const Animated* character(int which) {
  static std::unique_ptr<Animated> arm, cesium;
  static bool cesium_tried = false;
  if (which == 0) {
    if (!arm) arm = animate(make_builtin_character("arm", 111));
    return arm.get();
  }
  if (!cesium_tried) {
    cesium_tried = true;
    const fs::path path = fs::path(SKINRAY_SHARED_MODELS) / "CesiumMan.glb";
    if (fs::exists(path)) cesium = animate(load_gltf(path));
  }
  return cesium.get();
}

bool have(benchmark::State& state, const Animated* a, const std::string& suffix = "") {
  if (a) {
    state.SetLabel(std::string(state.range(0) == 0 ? "arm r111, " : "CesiumMan, ") +
                   std::to_string(a->triangles) + " triangles" + suffix);
    return true;
  }
  state.SkipWithError("CesiumMan.glb not found under SKINRAY_SHARED_MODELS");
  return false;
}

// Refit: a dynamic scene (LOW build, geometry REFIT) gets each frame's positions and refits.
void BM_BvhRefit(benchmark::State& state) {
  const Animated* a = character(int(state.range(0)));
  if (!have(state, a)) return;
  RayScene scene(device(), *a->prepared, a->frames[0], {.dynamic = true});
  int k = 0;
  for (auto _ : state) {
    k = (k + 1) % kFrames;
    scene.update(a->frames[k], RayScene::Update::kRefit);
  }
  state.counters["tris/s"] =
      benchmark::Counter(double(a->triangles), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_BvhRefit)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// Rebuild: a new static scene (MEDIUM quality, what a single still uses) for each frame.
void BM_BvhRebuildMedium(benchmark::State& state) {
  const Animated* a = character(int(state.range(0)));
  if (!have(state, a)) return;
  int k = 0;
  for (auto _ : state) {
    k = (k + 1) % kFrames;
    RayScene scene(device(), *a->prepared, a->frames[k]);
    benchmark::DoNotOptimize(scene.get());
  }
}
BENCHMARK(BM_BvhRebuildMedium)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// Rebuild of the dynamic scene from scratch (LOW quality), for reference.
void BM_BvhRebuildLow(benchmark::State& state) {
  const Animated* a = character(int(state.range(0)));
  if (!have(state, a)) return;
  RayScene scene(device(), *a->prepared, a->frames[0], {.dynamic = true});
  int k = 0;
  for (auto _ : state) {
    k = (k + 1) % kFrames;
    scene.update(a->frames[k], RayScene::Update::kRebuild);
  }
}
BENCHMARK(BM_BvhRebuildLow)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// Tracing (primary + shadow rays, 640x480, 4 spp) over the whole 24-frame turntable: on the
// refitted dynamic scene, or on a fresh MEDIUM build per frame. Only trace_frame is timed.
// Second argument: threads (0: all cores). With one thread the time is the thread's CPU time,
// which other processes on a shared machine do not inflate.
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void trace_animation(benchmark::State& state, bool refit) {
  const Animated* a = character(int(state.range(0)));
  const bool cpu_clock = state.range(1) == 1;
  if (!have(state, a, cpu_clock ? ", 1 thread (CPU time)" : ", all threads")) return;
  RenderSettings settings = a->settings;
  // Threads are capped as the skinray command caps them (renderer/parallel.h).
  std::optional<tbb::global_control> cap;
  if (state.range(1) > 0) cap.emplace(tbb::global_control::max_allowed_parallelism, state.range(1));
  auto now = [cpu_clock] {
    return cpu_clock
               ? thread_cpu_seconds()
               : std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
                     .count();
  };
  double rays = 0.0;
  for (auto _ : state) {
    std::unique_ptr<RayScene> dynamic;
    double seconds = 0.0;
    for (int k = 0; k < kFrames; ++k) {
      std::unique_ptr<RayScene> fresh;
      if (refit) {
        if (!dynamic)
          dynamic = std::make_unique<RayScene>(device(), *a->prepared, a->frames[k],
                                               RaySceneOptions{.dynamic = true});
        else
          dynamic->update(a->frames[k], RayScene::Update::kRefit);
      } else {
        fresh = std::make_unique<RayScene>(device(), *a->prepared, a->frames[k]);
      }
      const double start = now();
      const FrameHits hits = trace_frame(refit ? *dynamic : *fresh, a->views[k], settings);
      seconds += now() - start;
      rays += double(hits.primary_rays + hits.shadow_rays);
    }
    state.SetIterationTime(seconds);
  }
  state.counters["rays/s"] = benchmark::Counter(rays, benchmark::Counter::kIsRate);
  state.counters["s/frame"] = benchmark::Counter(
      double(kFrames), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
void BM_TraceAfterRefits(benchmark::State& state) {
  trace_animation(state, true);
}
void BM_TraceFreshBuilds(benchmark::State& state) {
  trace_animation(state, false);
}
BENCHMARK(BM_TraceAfterRefits)
    ->ArgsProduct({{0, 1}, {1, 0}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TraceFreshBuilds)
    ->ArgsProduct({{0, 1}, {1, 0}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// A whole single-method turntable in-process (posing, refits, tracing, shading, PNG writing):
// 24 frames of CesiumMan at 640x480, 4 spp, the target setting.
void BM_TurntableCesiumMan(benchmark::State& state) {
  const Animated* a = character(int(state.range(0)));
  if (!have(state, a)) return;
  const fs::path folder =
      fs::temp_directory_path() / ("skinray_turntable_bench_" + std::to_string(::getpid()));
  fs::create_directories(folder);
  TurntableJob job;
  job.prepared = a->prepared.get();
  job.animation = 0;
  job.motion = a->motion;
  job.settings = a->settings;
  job.folder = folder;
  for (int k = 0; k < kFrames; ++k) job.frames.push_back(k);
  // OpenImageIO loaded before the clock starts: the command overlaps its load with its own
  // start, and this measures the frames.
  image_library();
  for (auto _ : state) {
    const TurntableResult result = render_turntable(device(), job);
    benchmark::DoNotOptimize(result.rendered);
  }
  fs::remove_all(folder);
  state.counters["s/frame"] = benchmark::Counter(
      double(kFrames), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TurntableCesiumMan)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skinray

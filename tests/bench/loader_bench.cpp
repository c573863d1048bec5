// Loading + rest preparation of the largest shared characters, and sampling + posing one
// frame. RobotExpressive is the largest by vertices (7214), CesiumMan by triangles (4672).
//   build/tests/bench/loader_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <array>
#include <filesystem>
#include <span>
#include <string>

#include <benchmark/benchmark.h>

#include "scenes/gltf_loader.h"
#include "skinning/posing.h"
#include "skinning/tangent_generation.h"

namespace skinray {
namespace {

std::filesystem::path model_path(const char* file) {
  return std::filesystem::path(SKINRAY_SHARED_MODELS) / file;
}

bool have(benchmark::State& state, const std::filesystem::path& path) {
  if (std::filesystem::exists(path)) return true;
  state.SkipWithError(("shared model " + path.string() + " is absent").c_str());
  return false;
}

void BM_Load(benchmark::State& state, const char* file, bool textures) {
  const auto path = model_path(file);
  if (!have(state, path)) return;
  for (auto _ : state) benchmark::DoNotOptimize(load_gltf(path, GltfLoadOptions{textures}));
}

// Loading without textures, with MikkTSpace tangents generated for every textured primitive
// (TangentGeneration::kTextured, what `pose --tangents` asks) or for none: no shared model has
// a normal map, so the difference is what a normal-mapped character of that size adds.
void BM_LoadTangents(benchmark::State& state, const char* file, bool tangents) {
  const auto path = model_path(file);
  if (!have(state, path)) return;
  GltfLoadOptions options;
  options.load_textures = false;
  if (tangents) options.tangents = TangentGeneration::kTextured;
  for (auto _ : state) benchmark::DoNotOptimize(load_gltf(path, options));
}

// The generator alone on each primitive of the model.
void BM_MikkTSpace(benchmark::State& state, const char* file) {
  const auto path = model_path(file);
  if (!have(state, path)) return;
  const Character character = load_gltf(path, GltfLoadOptions{false});
  std::size_t corners = 0;
  for (auto _ : state) {
    corners = 0;
    for (const Part& part : character.parts) {
      const RestMesh& mesh = part.mesh;
      if (mesh.uvs.empty() || mesh.normals.empty()) continue;
      const CornerTangents tangents =
          mikktspace_corner_tangents({mesh.positions, mesh.normals, mesh.uvs, mesh.triangles});
      corners += tangents.corners.size();
      benchmark::DoNotOptimize(tangents.corners.data());
    }
  }
  state.counters["corners"] = static_cast<double>(corners);
}

void BM_LoadAndPrepare(benchmark::State& state, const char* file) {
  const auto path = model_path(file);
  if (!have(state, path)) return;
  std::size_t vertices = 0;
  for (auto _ : state) {
    const Character character = load_gltf(path);
    const PreparedCharacter prepared = prepare_character(character);
    benchmark::DoNotOptimize(prepared.parts.data());
    vertices = 0;
    for (const PreparedMesh& mesh : prepared.parts) vertices += mesh.vertex_count;
  }
  state.counters["vertices"] = static_cast<double>(vertices);
}

// One frame in the middle of the first animation: sample_frame_pose + pose_character.
void BM_SampleAndPose(benchmark::State& state, const char* file, bool all_methods) {
  const auto path = model_path(file);
  if (!have(state, path)) return;
  const Character character = load_gltf(path);
  const PreparedCharacter prepared = prepare_character(character);
  const int animation = character.animations.empty() ? -1 : 0;
  const double time = animation < 0 ? 0.0 : 0.5 * character.animations[0].end_time();
  const std::array<NormalMethod, 1> exact = {NormalMethod::kExact};
  const std::span<const NormalMethod> methods =
      all_methods ? std::span<const NormalMethod>(kLinearBlendMethods)
                  : std::span<const NormalMethod>(exact);
  std::size_t vertices = 0;
  for (const PreparedMesh& mesh : prepared.parts) vertices += mesh.vertex_count;
  for (auto _ : state) {
    const FramePose pose = sample_frame_pose(character, animation, time);
    const PosedCharacter posed = pose_character(prepared, pose, methods);
    benchmark::DoNotOptimize(posed.bounds.hi);
  }
  state.counters["vertices"] = static_cast<double>(vertices);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(vertices));
}

BENCHMARK_CAPTURE(BM_Load, RobotExpressive, "RobotExpressive.glb", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Load, CesiumMan, "CesiumMan.glb", true)->Unit(benchmark::kMillisecond);
// CesiumMan's 1024x1024 JPEG texture dominates its load time.
BENCHMARK_CAPTURE(BM_Load, CesiumMan_no_textures, "CesiumMan.glb", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadTangents, CesiumMan_without, "CesiumMan.glb", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadTangents, CesiumMan_with, "CesiumMan.glb", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadTangents, RobotExpressive_without, "RobotExpressive.glb", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadTangents, RobotExpressive_with, "RobotExpressive.glb", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MikkTSpace, CesiumMan, "CesiumMan.glb")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadAndPrepare, RobotExpressive, "RobotExpressive.glb")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadAndPrepare, CesiumMan, "CesiumMan.glb")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SampleAndPose, RobotExpressive_all_methods, "RobotExpressive.glb", true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SampleAndPose, RobotExpressive_exact, "RobotExpressive.glb", false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SampleAndPose, CesiumMan_all_methods, "CesiumMan.glb", true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SampleAndPose, CesiumMan_exact, "CesiumMan.glb", false)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace skinray

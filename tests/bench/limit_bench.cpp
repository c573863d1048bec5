// The limit-surface reference (issue 14) on CesiumMan (3273 vertices): building the limit rest
// data once (OpenSubdiv topology, limit masks, limit weights and gradients), and the reference
// for one pose (the exact method run on that rest data), beside the pose of the methods.
//   build/tests/bench/limit_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <filesystem>

#include <benchmark/benchmark.h>

#include "scenes/gltf_loader.h"
#include "scenes/limit_surface.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

const std::filesystem::path kModel = std::filesystem::path(SKINRAY_SHARED_MODELS) / "CesiumMan.glb";

// Once per character: what --reference limit adds to rest preparation.
void BM_LimitSurfaceBuild(benchmark::State& state) {
  if (!std::filesystem::exists(kModel))
    return state.SkipWithError(("shared model " + kModel.string() + " is absent").c_str());
  const Character character = load_gltf(kModel);
  const PreparedCharacter prepared = prepare_character(character);
  for (auto _ : state) {
    LimitSurfaceReport report;
    for (std::size_t p = 0; p < prepared.parts.size(); ++p)
      benchmark::DoNotOptimize(limit_rest_mesh(character.parts[p].mesh, character.parts[p].skin < 0,
                                               prepared.parts[p], PrepareOptions{}, LimitOptions{},
                                               report));
  }
}
BENCHMARK(BM_LimitSurfaceBuild)->Unit(benchmark::kMillisecond);

// Per pose: the bones and the limit reference's normals (with the positions pass they need).
void BM_LimitReferencePose(benchmark::State& state) {
  if (!std::filesystem::exists(kModel))
    return state.SkipWithError(("shared model " + kModel.string() + " is absent").c_str());
  const Character character = load_gltf(kModel);
  const PreparedCharacter prepared =
      prepare_character_with_limit(character, PrepareOptions{}, RestNormals::kLimit);
  const NormalMethod limit[] = {NormalMethod::kLimit};
  for (auto _ : state) benchmark::DoNotOptimize(pose_at(prepared, 0, 1.0, limit));
}
BENCHMARK(BM_LimitReferencePose)->Unit(benchmark::kMillisecond);

// For scale: the same pose with the methods of `stats` and no reference.
void BM_MethodsPose(benchmark::State& state) {
  if (!std::filesystem::exists(kModel))
    return state.SkipWithError(("shared model " + kModel.string() + " is absent").c_str());
  const Character character = load_gltf(kModel);
  const PreparedCharacter prepared = prepare_character(character);
  for (auto _ : state) benchmark::DoNotOptimize(pose_at(prepared, 0, 1.0, kLinearBlendMethods));
}
BENCHMARK(BM_MethodsPose)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skinray

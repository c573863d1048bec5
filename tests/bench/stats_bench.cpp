// The work `stats --by-joint --over-time 32` adds to `stats` on the largest shared character
// (RobotExpressive, 7214 vertices): per-joint statistics of one pose, and 32 poses with their
// statistics against exact; the search for eq2's worst time (96 poses of exact and eq2); and the
// charts of --plot.
//   build/tests/bench/stats_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "renderer/figures/error_charts.h"
#include "renderer/figures/plot.h"
#include "renderer/parallel.h"
#include "scenes/gltf_loader.h"
#include "skinning/error_over_time.h"
#include "skinning/joint_error_stats.h"
#include "skinning/worst_time.h"

namespace skinray {
namespace {

const std::filesystem::path kModel =
    std::filesystem::path(SKINRAY_SHARED_MODELS) / "RobotExpressive.glb";

void BM_JointErrorStats(benchmark::State& state) {
  if (!std::filesystem::exists(kModel))
    return state.SkipWithError(("shared model " + kModel.string() + " is absent").c_str());
  const Character character = load_gltf(kModel);
  const PreparedCharacter prepared = prepare_character(character);
  const PosedCharacter posed = pose_at(prepared, 0, 0.5, kLinearBlendMethods, tbb_ranges());
  for (auto _ : state)
    benchmark::DoNotOptimize(
        joint_error_stats(prepared, posed, kLinearBlendMethods, NormalMethod::kEq2));
}
BENCHMARK(BM_JointErrorStats)->Unit(benchmark::kMillisecond);

void BM_ErrorOverTime32(benchmark::State& state) {
  if (!std::filesystem::exists(kModel))
    return state.SkipWithError(("shared model " + kModel.string() + " is absent").c_str());
  const Character character = load_gltf(kModel);
  const PreparedCharacter prepared = prepare_character(character);
  for (auto _ : state)
    benchmark::DoNotOptimize(error_over_time(prepared, 0, 32, kLinearBlendMethods, tbb_ranges()));
}
BENCHMARK(BM_ErrorOverTime32)->Unit(benchmark::kMillisecond);

// The default search (64 samples, 2 rounds of 16) of the first animation, eq2 against exact.
void BM_WorstErrorTime(benchmark::State& state) {
  if (!std::filesystem::exists(kModel))
    return state.SkipWithError(("shared model " + kModel.string() + " is absent").c_str());
  const Character character = load_gltf(kModel);
  const PreparedCharacter prepared = prepare_character(character);
  for (auto _ : state)
    benchmark::DoNotOptimize(worst_error_time(prepared, 0, NormalMethod::kEq2,
                                              SkinningModel::kLinearBlend, tbb_ranges()));
}
BENCHMARK(BM_WorstErrorTime)->Unit(benchmark::kMillisecond);

void BM_PlotCharts(benchmark::State& state, ChartFormat format) {
  if (!std::filesystem::exists(kModel))
    return state.SkipWithError(("shared model " + kModel.string() + " is absent").c_str());
  const Character character = load_gltf(kModel);
  const PreparedCharacter prepared = prepare_character(character);
  const PosedCharacter posed = pose_at(prepared, 0, 0.5, kLinearBlendMethods, tbb_ranges());
  const std::vector<TimeErrorStats> over_time =
      error_over_time(prepared, 0, 32, kLinearBlendMethods, tbb_ranges());
  for (auto _ : state) {
    const std::vector<Chart> charts = {
        angle_cdf_chart(prepared, posed, kLinearBlendMethods, NormalMethod::kExact),
        angle_cdf_chart(prepared, posed, kLinearBlendMethods, NormalMethod::kRecomputed),
        p95_over_time_chart(over_time, kLinearBlendMethods)};
    benchmark::DoNotOptimize(encode_charts(charts, format, 560, 400));
  }
}
BENCHMARK_CAPTURE(BM_PlotCharts, svg, ChartFormat::kSvg)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlotCharts, png, ChartFormat::kPng)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skinray

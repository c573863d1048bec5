// Skinning throughput (million vertices per second, positions + normals) per normal method
// (linear blend, and dual quaternion skinning's rotation and exact), 4 influences, 50k and 1M
// vertices, one thread and all threads. Run:
//   build/tests/bench/skinning_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
// SKINRAY_KERNEL=avx512|avx2|baseline|auto forces one kernel (cpu_features.h);
// each result's label names the kernel that ran.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "skinning/posing.h"
#include "skinning/skinning_job.h"
#include "tests/skinning/test_rigs.h"

namespace skinray {
namespace {

constexpr int kInfluences = 4;

// A synthetic prepared mesh: random positions and unit normals, joints spatially coherent
// (neighbouring vertices share bones, as in a real character) or, for the worst case of the
// AVX-512 path's table lookups, random; weights summing to 1 and tangent-plane gradients
// summing to 0 (all K slots stored; a job reads the first K - 1, the last implied, as rest
// preparation stores a whole list, unless it asks for every slot, as for a capped one).
struct BenchRig {
  PreparedMesh mesh;
  std::vector<BoneMatrix> bones;
  std::vector<BoneNormalMatrix> bone_normals;
  std::vector<BoneDualQuaternion> bone_dqs;  // dual quaternion skinning
  std::vector<float> ox, oy, oz, onx, ony, onz;
  std::vector<float> otx, oty, otz;  // posed tangents (the rest frame: random unit (c, d))
};

BenchRig make_rig(std::size_t n, int bones, bool coherent) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), pos(0.05f, 1.0f);
  BenchRig rig;
  for (int b = 0; b < bones; ++b) {
    BoneMatrix m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m.row[r][c] = (r == c ? 1.0f : 0.0f) + 0.3f * u(rng);
    rig.bones.push_back(m);
  }
  rig.bone_normals.resize(bones);
  compute_bone_normals(rig.bones, rig.bone_normals);
  rig.bone_dqs.resize(bones);
  compute_bone_dual_quaternions(rig.bones, rig.bone_dqs);
  PreparedMesh& m = rig.mesh;
  m.vertex_count = n;
  m.influence_count = kInfluences;
  m.x.resize(n), m.y.resize(n), m.z.resize(n), m.nx.resize(n), m.ny.resize(n), m.nz.resize(n);
  m.joint.resize(n * kInfluences), m.weight.resize(n * kInfluences);
  m.grad_t1.resize(n * kInfluences), m.grad_t2.resize(n * kInfluences);
  for (std::size_t v = 0; v < n; ++v) {
    m.x[v] = u(rng), m.y[v] = u(rng), m.z[v] = u(rng);
    const glm::vec3 nrm = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
    m.nx[v] = nrm.x, m.ny[v] = nrm.y, m.nz[v] = nrm.z;
    float w[kInfluences], sum = 0, sa = 0, sb = 0;
    for (int k = 0; k < kInfluences; ++k) w[k] = pos(rng), sum += w[k];
    for (int k = 0; k < kInfluences; ++k) {
      const std::size_t s = k * n + v;
      m.joint[s] =
          static_cast<uint16_t>(coherent ? (v / 256 + k * 5 + rng() % 3) % bones : rng() % bones);
      m.weight[s] = w[k] / sum;
      m.grad_t1[s] = k < kInfluences - 1 ? u(rng) : -sa;
      m.grad_t2[s] = k < kInfluences - 1 ? u(rng) : -sb;
      sa += m.grad_t1[s], sb += m.grad_t2[s];
    }
  }
  m.tangent_c.resize(n), m.tangent_s.resize(n), m.tangent_w.assign(n, 1.0f);
  for (std::size_t v = 0; v < n; ++v) {
    const float a = 3.14159265f * u(rng);
    m.tangent_c[v] = std::cos(a), m.tangent_s[v] = std::sin(a);
  }
  rig.ox.resize(n), rig.oy.resize(n), rig.oz.resize(n);
  rig.onx.resize(n), rig.ony.resize(n), rig.onz.resize(n);
  rig.otx.resize(n), rig.oty.resize(n), rig.otz.resize(n);
  return rig;
}

BenchRig& rig_of(std::size_t n, int bones, bool coherent) {
  static std::map<std::tuple<std::size_t, int, bool>, BenchRig> rigs;
  auto it = rigs.find({n, bones, coherent});
  if (it == rigs.end())
    it = rigs.emplace(std::tuple(n, bones, coherent), make_rig(n, bones, coherent)).first;
  return it->second;
}

// args: vertex count, threads (0: all hardware threads), bones in the palette, coherent
// joints (1) or random (0). `every_slot`: exact reads all K gradient slots (a capped list).
// `skinning`: linear blend or dual quaternion skinning (the same rig, its bones split).
// `tangents`: also the posed tangent frames (issue 11: exact with tangents at most 1.6x exact).
void BM_Skinning(benchmark::State& state, NormalMethod method, bool every_slot = false,
                 SkinningModel skinning = SkinningModel::kLinearBlend, bool tangents = false) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const int threads = state.range(1) == 0 ? tbb::this_task_arena::max_concurrency()
                                          : static_cast<int>(state.range(1));
  BenchRig& rig = rig_of(n, static_cast<int>(state.range(2)), state.range(3) != 0);
  static const std::optional<SkinningKernel> forced = kernel_from_env();
  if (!forced) {
    state.SkipWithError("SKINRAY_KERNEL names no kernel");
    return;
  }
  SkinningJob job;
  job.skinning = skinning;
  job.method = method;
  job.kernel = *forced;
  job.bones = rig.bones;
  job.bone_normals = rig.bone_normals;
  if (skinning == SkinningModel::kDualQuaternion) job.bone_dqs = rig.bone_dqs;
  job.SetRest(rig.mesh);
  if (!every_slot) {
    job.implied_last_gradient = true;
    job.grad_t1 = job.grad_t1.first((kInfluences - 1) * n);
    job.grad_t2 = job.grad_t2.first((kInfluences - 1) * n);
  }
  job.out_x = rig.ox, job.out_y = rig.oy, job.out_z = rig.oz;
  job.out_nx = rig.onx, job.out_ny = rig.ony, job.out_nz = rig.onz;
  // positions_only: the job with no normal outputs (recomputed's normals come from the mesh).
  if (method == NormalMethod::kRecomputed) job.out_nx = job.out_ny = job.out_nz = {};
  if (tangents) {
    job.out_tx = rig.otx, job.out_ty = rig.oty, job.out_tz = rig.otz;
  } else {
    job.rest_tc = job.rest_td = {};
  }
  std::string why;
  if (!job.Validate(&why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  SkinningCounters counters;
  job.Run(0, std::min<std::size_t>(n, 16), &counters);
  state.SetLabel(std::string(kernel_name(counters.kernel)));
  tbb::task_arena arena(threads);
  for (auto _ : state) {
    if (threads == 1) {
      job.Run();
    } else {
      arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, n, 8192),
            [&](const tbb::blocked_range<std::size_t>& r) { job.Run(r.begin(), r.end()); });
      });
    }
    benchmark::DoNotOptimize(rig.onx.data());
    benchmark::ClobberMemory();
  }
  state.counters["Mvert/s"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}

// 64 bones (a full humanoid: the AVX-512 path's tables in two 32-bone halves), and 24 bones
// (Fox, CesiumMan: one half) on 1M vertices, one thread; and random joints (most groups of 16
// vertices use both halves) as the worst case, in cache (50k) and from memory (1M).
void Args(benchmark::internal::Benchmark* b) {
  for (int64_t n : {50'000, 1'000'000})
    for (int64_t t : {1, 0}) b->Args({n, t, 64, 1});
  b->Args({1'000'000, 1, 24, 1});
  for (int64_t n : {50'000, 1'000'000}) b->Args({n, 1, 64, 0});
  b->ArgNames({"vertices", "threads", "bones", "coherent"})
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
}

// Tangent frames beside their methods without them: 1M and 50k vertices, one thread.
void TangentArgs(benchmark::internal::Benchmark* b) {
  for (int64_t n : {50'000, 1'000'000}) b->Args({n, 1, 64, 1});
  b->ArgNames({"vertices", "threads", "bones", "coherent"})
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
}

BENCHMARK_CAPTURE(BM_Skinning, exact, NormalMethod::kExact)->Apply(Args);
// Every gradient slot stored, as for a mesh with a capped list.
BENCHMARK_CAPTURE(BM_Skinning, exact_every_slot, NormalMethod::kExact, true)->Apply(Args);
BENCHMARK_CAPTURE(BM_Skinning, eq2, NormalMethod::kEq2)->Apply(Args);
BENCHMARK_CAPTURE(BM_Skinning, eq3, NormalMethod::kEq3)->Apply(Args);
BENCHMARK_CAPTURE(BM_Skinning, blended, NormalMethod::kBlended)->Apply(Args);
// Positions only (no normals), for scale against the methods' cost.
BENCHMARK_CAPTURE(BM_Skinning, positions_only, NormalMethod::kRecomputed)->Apply(Args);
// Dual quaternion skinning (issue 15's targets at 1M vertices, one thread: rotation >= 150,
// exact >= 100 M vertices/s): the engines' method and the exact normal.
BENCHMARK_CAPTURE(BM_Skinning, dqs_rotation, NormalMethod::kRotation, false,
                  SkinningModel::kDualQuaternion)
    ->Apply(Args);
BENCHMARK_CAPTURE(BM_Skinning, dqs_exact, NormalMethod::kExact, false,
                  SkinningModel::kDualQuaternion)
    ->Apply(Args);
BENCHMARK_CAPTURE(BM_Skinning, exact_tangents, NormalMethod::kExact, false,
                  SkinningModel::kLinearBlend, true)
    ->Apply(TangentArgs);
BENCHMARK_CAPTURE(BM_Skinning, eq2_tangents, NormalMethod::kEq2, false, SkinningModel::kLinearBlend,
                  true)
    ->Apply(TangentArgs);

// Morph targets (issue 29): a 50k-vertex two-bone sheet with 100 targets, each moving a patch of
// about 1% of the vertices (a face's blend shapes), posed by pose_character with exact and
// blended, with `active` of them at weight 0.5, and without targets at all (active = -1). With no
// active target the cost must be the plain pose's; each active target adds its patch.
void BM_MorphPose(benchmark::State& state) {
  const int active = static_cast<int>(state.range(0));
  constexpr int kSegments = 223;  // 224^2 = 50176 vertices
  RestMesh mesh = testing::grid_mesh(kSegments, -1, 1, -1, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2,
                                     [](double s, double) {
                                       const double w = 0.5 + 0.5 * std::tanh(3.0 * s);
                                       return std::vector<double>{1.0 - w, w};
                                     });
  if (active >= 0) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> centre(-0.9f, 0.9f);
    for (int k = 0; k < 100; ++k) {
      MorphTarget target;
      const glm::vec2 c(centre(rng), centre(rng));
      target.positions.resize(mesh.positions.size(), glm::vec3(0.0f));
      for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        const float r2 =
            glm::dot(glm::vec2(mesh.positions[v]) - c, glm::vec2(mesh.positions[v]) - c);
        if (r2 < 0.01f) target.positions[v] = glm::vec3(0.0f, 0.0f, 0.1f * (0.01f - r2) / 0.01f);
      }
      mesh.morph_targets.push_back(std::move(target));
    }
  }
  Character character =
      testing::matrix_rig(mesh, {glm::dmat4(1.0), testing::rotation(60.0, {0.0, 1.0, 0.0})});
  if (active >= 0) {
    character.nodes.back().morph_weights.assign(100, 0.0f);
    for (int k = 0; k < active; ++k) character.nodes.back().morph_weights[k] = 0.5f;
  }
  const PreparedCharacter prepared = prepare_character(character);
  const FramePose pose = sample_frame_pose(character, -1, 0.0);
  const std::vector<NormalMethod> methods = {NormalMethod::kExact, NormalMethod::kBlended};
  for (auto _ : state) {
    const PosedCharacter posed = pose_character(prepared, pose, methods);
    benchmark::DoNotOptimize(posed.parts[0].normals[0].x.data());
  }
  state.counters["Mvert/s"] = benchmark::Counter(
      static_cast<double>(prepared.parts[0].vertex_count) * double(state.iterations()) * 1e-6,
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MorphPose)
    ->ArgName("active")
    ->Arg(-1)
    ->Arg(0)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace skinray

// Every skinning kernel the CPU can run (cpu_features.h), forced through SkinningJob::kernel,
// against literal double-precision implementations of the math in skinning/README.md.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/cpu_features.h"
#include "skinning/skinning_job.h"
#include "tests/skinning/random_rig.h"

namespace skinray {
namespace {

using job_testing::angle_rad;
using job_testing::from_bone;
using job_testing::jacobian;
using job_testing::JobOutput;
using job_testing::random_rig;
using job_testing::RandomRig;
using job_testing::run;
using job_testing::runnable_kernels;

// The literal oracle inverse(transpose(J)) n', J = A + sum_i (p_i - v) g_i^T; NaN where det J
// is below 0.05 (near singular, float-ill-conditioned) or negative (inverted skin), which are
// not compared.
std::vector<glm::dvec3> exact_oracle(const RandomRig& rig) {
  std::vector<glm::dvec3> normals(rig.n, glm::dvec3(NAN));
  for (std::size_t v = 0; v < rig.n; ++v) {
    const glm::dmat3 j = jacobian(rig, v);
    if (glm::determinant(j) < 0.05) continue;
    normals[v] = glm::inverse(glm::transpose(j)) *
                 glm::dvec3(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]);
  }
  return normals;
}

// Checks a run's exact normals against the oracle: worst angle below 1e-4 rad, unit length,
// more than half the vertices compared, no fallbacks.
void expect_matches_oracle(const std::vector<glm::dvec3>& oracle, const JobOutput& out) {
  std::size_t compared = 0;
  double worst = 0;
  for (std::size_t v = 0; v < oracle.size(); ++v) {
    if (std::isnan(oracle[v].x)) continue;
    const glm::dvec3 got(out.nx[v], out.ny[v], out.nz[v]);
    ASSERT_NEAR(glm::length(got), 1.0, 1e-5) << "vertex " << v;
    worst = std::max(worst, angle_rad(got, oracle[v]));
    ++compared;
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(compared, oracle.size() / 2);
  EXPECT_EQ(out.counters.fallback_vertices, 0u);
}

std::string trace(SkinningKernel kernel, int bones, int k) {
  return std::string(kernel_name(kernel)) + ", " + std::to_string(bones) +
         " bones, K = " + std::to_string(k);
}

// Issue test 1, on every kernel: the exact method equals inverse(transpose(J)) n' within 1e-4
// rad for every influence count and palettes of 11, 40 and 80 bones (the AVX-512 kernel's one-
// and two-half table lookups for <= 32 and <= 64 bones; it does not take 80); 2003 vertices, so
// the masked < 16 tail runs too. Full lists (sum_i g_i = 0) with every gradient stored and with
// the last implied, and capped ones (sum_i g_i != 0, where the -(sum_i a_i) v term matters: the
// oracle computes p_i - v independently).
TEST(SkinningKernels, ExactMatchesInverseTransposeOracle) {
  for (const char* layout : {"full", "implied", "capped"})
    for (int bone_count : {11, 40, 80})
      for (int k = 1; k <= kMaxInfluences; ++k) {
        RandomRig rig =
            random_rig(2003, k, bone_count, 100 + k, 5.0, layout == std::string("capped"));
        if (layout == std::string("implied")) job_testing::imply_last_gradient(rig);
        const std::vector<glm::dvec3> oracle = exact_oracle(rig);
        for (SkinningKernel kernel : runnable_kernels(rig.bones.size())) {
          SCOPED_TRACE(trace(kernel, bone_count, k) + ", " + layout);
          const JobOutput out = run(rig, NormalMethod::kExact, kernel);
          EXPECT_EQ(out.counters.kernel, kernel);
          expect_matches_oracle(oracle, out);
        }
      }
}

// The capped rig's gradients really do not sum to zero, and there the paper's literal form
// differs from the oracle's (so the oracle checks the correction term).
TEST(SkinningKernels, CappedRigNeedsTheCorrectionTerm) {
  const RandomRig rig = random_rig(200, 3, 11, 5, 5.0, true);
  double worst = 0;
  for (std::size_t v = 0; v < rig.n; ++v) {
    glm::dvec3 sum(0.0);
    for (int i = 0; i < rig.k; ++i) sum += rig.g[i * rig.n + v];
    EXPECT_GT(glm::length(sum), 0.4) << "vertex " << v;
    const glm::dmat3 literal = job_testing::paper_jacobian(rig, v), j = jacobian(rig, v);
    for (int c = 0; c < 3; ++c) worst = std::max(worst, glm::length(literal[c] - j[c]));
  }
  EXPECT_GT(worst, 1.0);
}

// Positions are LBS, sum_i w_i M_i v', and the approximations are their formulas literally, on
// every kernel.
TEST(SkinningKernels, PositionsAndApproximationsMatchTheirFormulas) {
  for (int bone_count : {6, 50, 70}) {
    const RandomRig rig = random_rig(501, 4, bone_count, 3, 2.0);
    for (SkinningKernel kernel : runnable_kernels(rig.bones.size())) {
      SCOPED_TRACE(trace(kernel, bone_count, 4));
      const JobOutput eq2 = run(rig, NormalMethod::kEq2, kernel),
                      eq3 = run(rig, NormalMethod::kEq3, kernel),
                      blended = run(rig, NormalMethod::kBlended, kernel),
                      positions = run(rig, NormalMethod::kRecomputed, kernel);
      for (const JobOutput* out : {&eq2, &eq3, &blended, &positions})
        EXPECT_EQ(out->counters.kernel, kernel);
      for (std::size_t v = 0; v < rig.n; ++v) {
        const glm::dvec3 rest(rig.mesh.x[v], rig.mesh.y[v], rig.mesh.z[v]);
        const glm::dvec3 rest_n(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]);
        glm::dvec3 p(0.0);
        glm::dmat3 a(0.0), q(0.0);
        for (int i = 0; i < rig.k; ++i) {
          const std::size_t s = i * rig.n + v;
          const glm::dmat4 m = from_bone(rig.bones[rig.mesh.joint[s]]);
          const double w = rig.mesh.weight[s];
          p += w * glm::dvec3(m * glm::dvec4(rest, 1.0));
          a += w * glm::dmat3(m);
          q += w * glm::inverse(glm::transpose(glm::dmat3(m)));
        }
        for (const JobOutput* out : {&eq2, &positions})
          EXPECT_LT(glm::length(glm::dvec3(out->x[v], out->y[v], out->z[v]) - p), 1e-5);
        const glm::dvec3 n2 = glm::inverse(glm::transpose(a)) * rest_n;
        const glm::dvec3 n2_signed = glm::determinant(a) < 0 ? -n2 : n2;  // cof(A) n' orientation
        EXPECT_LT(angle_rad(glm::dvec3(eq2.nx[v], eq2.ny[v], eq2.nz[v]), n2_signed), 1e-4);
        EXPECT_LT(angle_rad(glm::dvec3(eq3.nx[v], eq3.ny[v], eq3.nz[v]), q * rest_n), 1e-4);
        EXPECT_LT(angle_rad(glm::dvec3(blended.nx[v], blended.ny[v], blended.nz[v]), a * rest_n),
                  1e-4);
      }
    }
  }
}

// Outputs in one 64-byte aligned block, each array starting on a 64-byte boundary: the
// AVX-512 kernel then takes its streaming-store branch for meshes of 2^18 vertices or more.
struct AlignedOutputs {
  explicit AlignedOutputs(std::size_t n) : stride((n + 15) / 16 * 16), storage(6 * stride + 16) {
    const auto address = reinterpret_cast<std::uintptr_t>(storage.data());
    base = storage.data() + ((64 - address % 64) % 64) / sizeof(float);
  }
  std::span<float> array(int i, std::size_t n) { return {base + i * stride, n}; }
  std::size_t stride;
  std::vector<float> storage;
  float* base = nullptr;
};

// Issue test 13: a mesh above 2^18 vertices (streaming stores on the AVX-512 kernel) with a
// capped list, on every kernel, run as two ranges so that the AVX-512 kernel's partial head
// group before the first aligned vertex runs too; exact normals against the oracle, positions
// against LBS.
TEST(SkinningKernels, LargeMeshMatchesOracleOnEveryKernel) {
  const std::size_t n = (std::size_t{1} << 18) + 21;
  const RandomRig rig = random_rig(n, 2, 40, 11, 5.0, true);
  const std::vector<glm::dvec3> oracle = exact_oracle(rig);
  for (SkinningKernel kernel : runnable_kernels(rig.bones.size())) {
    SCOPED_TRACE(kernel_name(kernel));
    AlignedOutputs buffers(n);
    SkinningJob job;
    job.kernel = kernel;
    job.bones = rig.bones;
    job.SetRest(rig.mesh);
    job.out_x = buffers.array(0, n), job.out_y = buffers.array(1, n);
    job.out_z = buffers.array(2, n), job.out_nx = buffers.array(3, n);
    job.out_ny = buffers.array(4, n), job.out_nz = buffers.array(5, n);
    JobOutput out;
    ASSERT_TRUE(job.Run(0, 5, &out.counters));
    ASSERT_TRUE(job.Run(5, n, &out.counters));
    EXPECT_EQ(out.counters.kernel, kernel);
    out.nx.assign(job.out_nx.begin(), job.out_nx.end());
    out.ny.assign(job.out_ny.begin(), job.out_ny.end());
    out.nz.assign(job.out_nz.begin(), job.out_nz.end());
    expect_matches_oracle(oracle, out);
    double worst_position = 0;
    for (std::size_t v = 0; v < n; v += 97) {  // a sample: LBS is checked in full above
      glm::dvec3 p(0.0);
      for (int i = 0; i < rig.k; ++i)
        p += double(rig.mesh.weight[i * n + v]) * job_testing::bone_position(rig, v, i * n + v);
      worst_position = std::max(
          worst_position, glm::length(glm::dvec3(job.out_x[v], job.out_y[v], job.out_z[v]) - p));
    }
    EXPECT_LT(worst_position, 1e-4);
  }
}

// The fallback chain on every kernel: vertices whose every influence is a bone scaled to zero
// get the rest normal (every method in the chain is zero there) and are counted; the others keep
// their own normal.
TEST(SkinningKernels, ZeroBoneFallsBackOnEveryKernel) {
  for (int k : {1, 3}) {
    RandomRig rig = random_rig(1000, k, 10, 21, 2.0);
    rig.bones[0] = job_testing::to_bone(glm::dmat4(0.0));
    std::vector<bool> on_zero(rig.n, true);
    std::size_t expected = 0;
    for (std::size_t v = 0; v < rig.n; ++v) {
      for (int i = 0; i < k; ++i) on_zero[v] = on_zero[v] && rig.mesh.joint[i * rig.n + v] == 0;
      expected += on_zero[v];
    }
    // k = 3: the slots' bones differ, so no vertex is fully on bone 0; put some there.
    for (std::size_t v = 0; k > 1 && v < rig.n; v += 50, ++expected) {
      for (int i = 0; i < k; ++i) rig.mesh.joint[i * rig.n + v] = 0;
      on_zero[v] = true;
    }
    ASSERT_GT(expected, 5u);
    for (SkinningKernel kernel : runnable_kernels(rig.bones.size()))
      for (NormalMethod method :
           {NormalMethod::kExact, NormalMethod::kEq2, NormalMethod::kEq3, NormalMethod::kBlended}) {
        SCOPED_TRACE(trace(kernel, 10, k) + " " + std::string(method_name(method)));
        const JobOutput out = run(rig, method, kernel);
        EXPECT_EQ(out.counters.fallback_vertices, expected);
        for (std::size_t v = 0; v < rig.n; ++v) {
          const glm::dvec3 n(out.nx[v], out.ny[v], out.nz[v]);
          ASSERT_NEAR(glm::length(n), 1.0, 1e-5) << "vertex " << v;
          const glm::dvec3 rest_n(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]);
          if (on_zero[v]) {
            EXPECT_LT(angle_rad(n, rest_n), 1e-6) << "vertex " << v;
          }
        }
      }
  }
}

// kAuto runs what auto_kernel names; a forced kernel the CPU or the palette cannot take fails
// Validate() with a message naming it.
TEST(SkinningKernels, AutoAndUnavailableKernels) {
  for (int bone_count : {64, 65}) {
    const RandomRig rig = random_rig(40, 2, bone_count, 1, 1.0);
    const JobOutput out = run(rig, NormalMethod::kEq2);
    EXPECT_EQ(out.counters.kernel, auto_kernel(rig.bones.size()));
  }
  EXPECT_EQ(auto_kernel(64) == SkinningKernel::kAvx512, cpu_supports(SkinningKernel::kAvx512));
  EXPECT_NE(auto_kernel(65), SkinningKernel::kAvx512);
  EXPECT_TRUE(cpu_supports(SkinningKernel::kBaseline));

  RandomRig rig = random_rig(40, 2, 65, 1, 1.0);
  std::vector<float> buffer(rig.n);
  SkinningJob job;
  job.bones = rig.bones;
  job.SetRest(rig.mesh);
  job.out_x = buffer, job.out_y = buffer, job.out_z = buffer;
  job.out_nx = buffer, job.out_ny = buffer, job.out_nz = buffer;
  std::string why;
  for (SkinningKernel kernel : kAllKernels) {
    job.kernel = kernel;
    if (!cpu_supports(kernel)) {
      EXPECT_FALSE(job.Validate(&why));
      EXPECT_EQ(why,
                "kernel " + std::string(kernel_name(kernel)) + " is not supported by this CPU");
    } else if (kernel == SkinningKernel::kAvx512) {
      EXPECT_FALSE(job.Validate(&why));
      EXPECT_EQ(why, "kernel avx512 takes at most 64 bones, not 65");
      EXPECT_FALSE(job.Run());
    } else {
      EXPECT_TRUE(job.Validate(&why)) << why;
    }
  }
}

TEST(SkinningKernels, NamesAndEnvironment) {
  for (SkinningKernel kernel : kAllKernels) EXPECT_EQ(parse_kernel(kernel_name(kernel)), kernel);
  EXPECT_EQ(kernel_name(SkinningKernel::kAvx2), "avx2");
  EXPECT_EQ(parse_kernel("sse"), std::nullopt);
  const char* saved = std::getenv("SKINRAY_KERNEL");
  const std::string previous = saved ? saved : "";
  setenv("SKINRAY_KERNEL", "baseline", 1);
  EXPECT_EQ(kernel_from_env(), SkinningKernel::kBaseline);
  setenv("SKINRAY_KERNEL", "fast", 1);
  EXPECT_EQ(kernel_from_env(), std::nullopt);
  unsetenv("SKINRAY_KERNEL");
  EXPECT_EQ(kernel_from_env(), SkinningKernel::kAuto);
  if (saved) setenv("SKINRAY_KERNEL", previous.c_str(), 1);
}

}  // namespace
}  // namespace skinray

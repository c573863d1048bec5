// Skinned tangent frames: the rest frame from the input's tangents (Gram-Schmidt against the
// rest normal, degenerate ones counted), and the posed tangent of each linear-blend method
// against literal double-precision formulas on random rigs, on every kernel.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "skinning/rest_preparation.h"
#include "skinning/skinning_job.h"
#include "tests/skinning/random_rig.h"

namespace skinray {
namespace {

using job_testing::add_rest_tangents;
using job_testing::angle_rad;
using job_testing::from_bone;
using job_testing::random_rig;
using job_testing::RandomRig;
using job_testing::runnable_kernels;

glm::dvec3 tangent_of(const job_testing::JobOutput& o, std::size_t v) {
  return {o.tx[v], o.ty[v], o.tz[v]};
}

// The rest tangent t = c t1 + d t2, in double.
glm::dvec3 rest_tangent(const RandomRig& rig, std::size_t v) {
  const TangentFrame f = tangent_frame(glm::vec3(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]));
  return double(rig.mesh.tangent_c[v]) * glm::dvec3(f.t1) +
         double(rig.mesh.tangent_s[v]) * glm::dvec3(f.t2);
}

// A = sum_i w_i Mbar_i, in double.
glm::dmat3 blended_matrix(const RandomRig& rig, std::size_t v) {
  glm::dmat3 a(0.0);
  for (int i = 0; i < rig.k; ++i) {
    const std::size_t s = i * rig.n + v;
    a += double(rig.mesh.weight[s]) * glm::dmat3(from_bone(rig.bones[rig.mesh.joint[s]]));
  }
  return a;
}

// Issue 11, "Skinning the frame": exact's posed tangent is J t (J = A + sum_i (p_i - v) g_i^T,
// literal, in double), which is orthogonal to the exact normal (J t1) x (J t2) by itself; eq2,
// eq3 and blended give A t, orthonormalized against their own normal. On random rigs (every
// gradient stored, the last implied, capped lists), 1 to 8 influences, every kernel; within
// 1e-4 rad, every tangent unit and orthogonal to its normal, and the positions and normals the
// same as a run without tangents.
TEST(TangentFrames, LinearBlendTangentsMatchLiteralFormulasOnEveryKernel) {
  for (const char* layout : {"full", "implied", "capped"})
    for (int k = 1; k <= kMaxInfluences; ++k) {
      const bool capped = layout == std::string("capped");
      RandomRig rig = random_rig(301, k, 13, 40 + k, 2.0, capped);
      if (layout == std::string("implied")) job_testing::imply_last_gradient(rig);
      add_rest_tangents(rig, 7 + k);
      for (SkinningKernel kernel : runnable_kernels(rig.bones.size()))
        for (NormalMethod method : {NormalMethod::kExact, NormalMethod::kEq2, NormalMethod::kEq3,
                                    NormalMethod::kBlended}) {
          SCOPED_TRACE(std::string(layout) + " k " + std::to_string(k) + " " +
                       std::string(kernel_name(kernel)) + " " + std::string(method_name(method)));
          const job_testing::JobOutput o = job_testing::run(rig, method, kernel, true);
          const job_testing::JobOutput plain = job_testing::run(rig, method, kernel);
          EXPECT_EQ(o.x, plain.x);
          // The exact kernels with tangents (skinning_kernel.h, WithTangents) are other
          // instantiations: the compiler may fuse a multiply-add of the normal differently, so
          // the normals agree to float rounding, not always to the bit.
          for (std::size_t v = 0; v < rig.n; ++v)
            ASSERT_LE(glm::length(o.normal(v) - plain.normal(v)), 1e-5) << "vertex " << v;
          EXPECT_EQ(o.counters.tangent_fallback_vertices, 0u);
          // exact's come from the kernel itself, the others' from the scalar pass.
          EXPECT_EQ(o.counters.scalar_tangent_vertices,
                    method == NormalMethod::kExact ? 0u : rig.n);
          double worst = 0.0;
          for (std::size_t v = 0; v < rig.n; ++v) {
            const glm::dvec3 t = rest_tangent(rig, v), n = o.normal(v);
            glm::dvec3 expected = method == NormalMethod::kExact ? job_testing::jacobian(rig, v) * t
                                                                 : blended_matrix(rig, v) * t;
            expected -= glm::dot(expected, n) * n;
            ASSERT_NEAR(glm::length(tangent_of(o, v)), 1.0, 1e-5) << "vertex " << v;
            ASSERT_NEAR(glm::dot(tangent_of(o, v), n), 0.0, 1e-5) << "vertex " << v;
            worst = std::max(worst, angle_rad(tangent_of(o, v), expected));
          }
          EXPECT_LT(worst, 1e-4);
        }
    }
}

// The exact tangent needs no orthonormalization: J t is in the plane of J t1 and J t2, whose
// cross product is the exact normal. Checked on the literal J, not on the job's output.
TEST(TangentFrames, ExactTangentIsOrthogonalToTheExactNormalBeforeProjection) {
  RandomRig rig = random_rig(200, 4, 9, 3, 1.0);
  add_rest_tangents(rig, 5);
  for (std::size_t v = 0; v < rig.n; ++v) {
    const TangentFrame f = tangent_frame(glm::vec3(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]));
    const glm::dmat3 j = job_testing::jacobian(rig, v);
    const glm::dvec3 normal = glm::cross(j * glm::dvec3(f.t1), j * glm::dvec3(f.t2));
    const glm::dvec3 t = j * rest_tangent(rig, v);
    EXPECT_LT(std::abs(glm::dot(glm::normalize(t), glm::normalize(normal))), 1e-12) << v;
  }
}

// The normal-map cofactor (SkinningJob::out_cof_*): cof(J) t, cof(J) s, cof(J) n' with the
// literal J and cof(J) = det(J) J^-T in double, all over |cof(J) n'|, on every kernel and
// layout; the tangents of that run (the scalar pass) agree with the tangent kernel's.
TEST(TangentFrames, CofactorColumnsAreTheLiteralCofactorOfJ) {
  for (const char* layout : {"full", "implied", "capped"})
    for (int k : {1, 2, 4, 8}) {
      RandomRig rig = random_rig(150, k, 11, 70 + k, 2.0, layout == std::string("capped"));
      if (layout == std::string("implied")) job_testing::imply_last_gradient(rig);
      add_rest_tangents(rig, 3 + k);
      for (SkinningKernel kernel : runnable_kernels(rig.bones.size())) {
        SCOPED_TRACE(std::string(layout) + " k " + std::to_string(k) + " " +
                     std::string(kernel_name(kernel)));
        const job_testing::JobOutput o =
            job_testing::run(rig, NormalMethod::kExact, kernel, true, true);
        const job_testing::JobOutput fast =
            job_testing::run(rig, NormalMethod::kExact, kernel, true);
        double worst = 0.0;
        for (std::size_t v = 0; v < rig.n; ++v) {
          const glm::dmat3 j = job_testing::jacobian(rig, v);
          const glm::dmat3 cof = glm::determinant(j) * glm::transpose(glm::inverse(j));
          const glm::dvec3 n(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]);
          const glm::dvec3 t = glm::normalize(rest_tangent(rig, v));
          const glm::dvec3 axes[3] = {t, glm::cross(n, t), n};
          const double scale = glm::length(cof * n);
          for (int c = 0; c < 3; ++c) {
            const glm::dvec3 expected = cof * axes[c] / scale;
            worst = std::max(worst, glm::length(o.cofactor_column(c, v) - expected) /
                                        std::max(1.0, glm::length(expected)));
          }
          // The last column is the unit exact normal the job wrote.
          EXPECT_LT(glm::length(o.cofactor_column(2, v) - o.normal(v)), 1e-5) << v;
          EXPECT_LT(glm::length(tangent_of(o, v) - tangent_of(fast, v)), 1e-5) << v;
        }
        EXPECT_LT(worst, 1e-4);
        EXPECT_EQ(o.counters.tangent_fallback_vertices, fast.counters.tangent_fallback_vertices);
      }
    }
}

// Where the posed frame collapses (every bone zero: J = 0), the tangent kernel leaves the
// tangents to the scalar pass, which gives every vertex the documented fallback and counts it,
// as the scalar pass alone does.
TEST(TangentFrames, TangentKernelFallbacksAreTheScalarPasses) {
  RandomRig rig = random_rig(40, 4, 6, 9, 1.0);
  add_rest_tangents(rig, 2);
  for (BoneMatrix& m : rig.bones)
    for (glm::vec4& row : m.row) row = glm::vec4(0.0f);
  for (SkinningKernel kernel : runnable_kernels(rig.bones.size())) {
    SCOPED_TRACE(kernel_name(kernel));
    const job_testing::JobOutput fast = job_testing::run(rig, NormalMethod::kExact, kernel, true);
    const job_testing::JobOutput scalar =
        job_testing::run(rig, NormalMethod::kExact, kernel, true, true);
    EXPECT_EQ(fast.counters.tangent_fallback_vertices, rig.n);
    EXPECT_EQ(scalar.counters.tangent_fallback_vertices, rig.n);
    EXPECT_EQ(fast.counters.scalar_tangent_vertices, rig.n);  // every one left to the scalar pass
    // With the cofactor, the frame of the fallback normal: a flat texel gives that normal.
    for (std::size_t v = 0; v < rig.n; ++v) {
      EXPECT_EQ(scalar.cofactor_column(2, v), scalar.normal(v)) << v;
      EXPECT_EQ(scalar.cofactor_column(0, v), tangent_of(scalar, v)) << v;
    }
    EXPECT_EQ(fast.tx, scalar.tx);
    EXPECT_EQ(fast.ty, scalar.ty);
    EXPECT_EQ(fast.tz, scalar.tz);
    for (std::size_t v = 0; v < rig.n; ++v)
      EXPECT_NEAR(glm::length(tangent_of(fast, v)), 1.0, 1e-6) << v;
  }
}

// Threads run ranges of one job: the tangents of split ranges are those of a whole run.
TEST(TangentFrames, RangeRunsGiveTheWholeRunsTangents) {
  RandomRig rig = random_rig(301, 4, 13, 11, 2.0);
  add_rest_tangents(rig, 3);
  for (NormalMethod method : {NormalMethod::kExact, NormalMethod::kEq2}) {
    const job_testing::JobOutput whole = job_testing::run(rig, method, SkinningKernel::kAuto, true);
    job_testing::JobOutput split;
    const std::size_t n = rig.n;
    split.x.resize(n), split.y.resize(n), split.z.resize(n);
    split.nx.resize(n), split.ny.resize(n), split.nz.resize(n);
    SkinningJob job;
    job.method = method;
    job.bones = rig.bones;
    job.SetRest(rig.mesh);
    job.out_x = split.x, job.out_y = split.y, job.out_z = split.z;
    job.out_nx = split.nx, job.out_ny = split.ny, job.out_nz = split.nz;
    job_testing::ask_tangents(job, split, n);
    ASSERT_TRUE(job.Run(0, 37));
    ASSERT_TRUE(job.Run(37, 200));
    ASSERT_TRUE(job.Run(200, n));
    // To float rounding: the AVX-512 tangent kernel's masked and full groups are separate
    // instantiations (see above).
    for (std::size_t v = 0; v < n; ++v) {
      const glm::dvec3 a(split.tx[v], split.ty[v], split.tz[v]);
      const glm::dvec3 b(whole.tx[v], whole.ty[v], whole.tz[v]);
      ASSERT_LE(glm::length(a - b), 1e-6) << method_name(method) << " vertex " << v;
    }
  }
}

TEST(TangentFrames, ValidateRefusesRecomputedAndWrongLengths) {
  RandomRig rig = random_rig(10, 2, 3, 1, 1.0);
  add_rest_tangents(rig, 1);
  std::vector<float> x(10), y(10), z(10), nx(10), ny(10), nz(10), tx(10), ty(10), tz(10), short3(3);
  SkinningJob job;
  job.bones = rig.bones;
  job.SetRest(rig.mesh);
  job.out_x = x, job.out_y = y, job.out_z = z;
  job.out_nx = nx, job.out_ny = ny, job.out_nz = nz;
  job.out_tx = tx, job.out_ty = ty, job.out_tz = tz;
  std::string why;
  EXPECT_TRUE(job.Validate(&why)) << why;
  job.method = NormalMethod::kRecomputed;
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_EQ(why, "recomputed normals and tangents come from the posed mesh, not the loop");
  job.method = NormalMethod::kExact;
  job.out_ty = short3;
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_EQ(why, "output tangents are not vertex_count long");
  job.out_ty = ty;
  job.rest_td = {};
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_EQ(why, "rest tangents are not vertex_count long");
  EXPECT_FALSE(job.Run());
}

// Rest preparation: the file's tangent Gram-Schmidt orthonormalized against the rest normal,
// stored as (c, d) in tangent_frame(n) with its sign; zero tangents and tangents along the
// normal take t1, w = +1, and are counted.
TEST(TangentFrames, RestFrameIsTheOrthonormalizedTangentAndDegenerateOnesAreCounted) {
  RestMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  mesh.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  mesh.triangles = {{0, 1, 2}, {2, 1, 3}};
  mesh.tangents = {{2, 0, 1, 1}, {0, 0, 3, -1}, {0, 0, 0, 1}, {1, 1, 0.5f, -1}};
  const PreparedMesh prepared = prepare_rest_mesh(mesh, {}, "quad");
  ASSERT_EQ(prepared.tangent_c.size(), 4u);
  EXPECT_EQ(prepared.report.degenerate_tangents, 2u);
  const TangentFrame f = tangent_frame(glm::vec3(0, 0, 1));
  auto stored = [&](std::size_t v) {
    return prepared.tangent_c[v] * f.t1 + prepared.tangent_s[v] * f.t2;
  };
  const glm::vec3 expected[] = {{1, 0, 0}, f.t1, f.t1, glm::normalize(glm::vec3(1, 1, 0))};
  const float signs[] = {1, 1, 1, -1};
  for (std::size_t v = 0; v < 4; ++v) {
    EXPECT_NEAR(glm::length(stored(v) - expected[v]), 0.0f, 1e-6f) << v;
    EXPECT_EQ(prepared.tangent_w[v], signs[v]) << v;
  }
  // Without tangents there is no rest frame.
  mesh.tangents.clear();
  EXPECT_TRUE(prepare_rest_mesh(mesh, {}, "quad").tangent_c.empty());
}

}  // namespace
}  // namespace skinray

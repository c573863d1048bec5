// The skinning job against literal double-precision implementations of the math in
// skinning/README.md (the same checks on every kernel: skinning_kernels_test.cpp).
#include "skinning/skinning_job.h"

#include <gtest/gtest.h>

#include "skinning/angle_error.h"
#include "tests/skinning/random_rig.h"
#include "tests/skinning/test_rigs.h"

namespace skinray {
namespace {

using job_testing::angle_rad;
using job_testing::JobOutput;
using job_testing::paper_jacobian;
using job_testing::random_rig;
using job_testing::RandomRig;
using job_testing::run;
using job_testing::to_bone;
using testing::cylinder_mesh;
using testing::grid_mesh;
using testing::matrix_rig;
using testing::normal_at;
using testing::pose_all;
using testing::rotation;

// Issue test 3: on a smooth analytic weight field over a plane, central finite differences of
// the skinning map S(x) = sum_i w_i(x) M_i x along t1 and t2 match J t1, J t2 with the
// analytic gradients; the fast job's normal matches the finite-difference normal; and the
// job with gradients estimated by rest preparation on a fine grid approaches it.
TEST(SkinningJob, JacobianMatchesFiniteDifferences) {
  auto weights = [](double s, double t) {
    const double w1 = 0.3 + 0.2 * std::sin(s + 0.5 * t), w2 = 0.3 + 0.2 * std::cos(0.7 * s - t);
    return std::vector<double>{1 - w1 - w2, w1, w2};
  };
  auto gradients = [](double s, double t) {  // d/ds, d/dt of each weight
    const glm::dvec2 g1 = 0.2 * std::cos(s + 0.5 * t) * glm::dvec2(1, 0.5);
    const glm::dvec2 g2 = -0.2 * std::sin(0.7 * s - t) * glm::dvec2(0.7, -1);
    return std::vector<glm::dvec2>{-g1 - g2, g1, g2};
  };
  const std::vector<glm::dmat4> bones = {
      glm::translate(glm::dmat4(1.0), {0.2, 0, 0}) * rotation(10, {0, 0, 1}),
      glm::translate(glm::dmat4(1.0), {0, 1, 0.5}) * rotation(70, {1, 1, 0}) *
          glm::scale(glm::dmat4(1.0), {1.3, 0.8, 1.1}),
      rotation(-40, {0, 1, 1})};
  auto skin = [&](double s, double t) {  // the plane z = 0, (s, t) = (x, y)
    const std::vector<double> w = weights(s, t);
    glm::dvec3 p(0.0);
    for (int i = 0; i < 3; ++i) p += w[i] * glm::dvec3(bones[i] * glm::dvec4(s, t, 0, 1));
    return p;
  };

  // A fine grid; interior vertices are compared.
  const int segments = 64;
  const RestMesh mesh =
      grid_mesh(segments, -1, 1, -1, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 3, weights);
  const PreparedMesh prepared = prepare_rest_mesh(mesh, {}, "plane");
  std::vector<BoneMatrix> palette;
  for (const glm::dmat4& m : bones) palette.push_back(to_bone(m));

  // The same mesh with analytic gradients in the job's (a, b) form.
  PreparedMesh analytic = prepared;
  for (std::size_t v = 0; v < analytic.vertex_count; ++v) {
    const TangentFrame f = tangent_frame(glm::vec3(analytic.nx[v], analytic.ny[v], analytic.nz[v]));
    const std::vector<glm::dvec2> g = gradients(analytic.x[v], analytic.y[v]);
    for (int k = 0; k < analytic.gradient_slots(); ++k) {  // the last one implied
      const std::size_t s = k * analytic.vertex_count + v;
      const glm::dvec3 g3(g[analytic.joint[s]], 0.0);
      analytic.grad_t1[s] = float(glm::dot(g3, glm::dvec3(f.t1)));
      analytic.grad_t2[s] = float(glm::dot(g3, glm::dvec3(f.t2)));
    }
  }
  auto run_exact = [&](const PreparedMesh& m) {
    std::vector<float> out(6 * m.vertex_count);
    const std::size_t n = m.vertex_count;
    SkinningJob job;
    job.bones = palette;
    job.SetRest(m);
    job.out_x = {out.data(), n}, job.out_y = {out.data() + n, n},
    job.out_z = {out.data() + 2 * n, n};
    job.out_nx = {out.data() + 3 * n, n}, job.out_ny = {out.data() + 4 * n, n},
    job.out_nz = {out.data() + 5 * n, n};
    EXPECT_TRUE(job.Run());
    return out;
  };
  const std::vector<float> fast_analytic = run_exact(analytic);
  const std::vector<float> fast_prepared = run_exact(prepared);

  const double h = 1e-5;
  double worst_j = 0, worst_analytic = 0, worst_prepared = 0;
  const std::size_t n = prepared.vertex_count;
  for (std::size_t v = 0; v < n; ++v) {
    const double s = prepared.x[v], t = prepared.y[v];
    if (std::abs(s) > 0.95 || std::abs(t) > 0.95) continue;
    const TangentFrame f = tangent_frame(glm::vec3(prepared.nx[v], prepared.ny[v], prepared.nz[v]));
    const glm::dvec3 t1(f.t1), t2(f.t2);
    const glm::dvec3 fd1 =
        (skin(s + h * t1.x, t + h * t1.y) - skin(s - h * t1.x, t - h * t1.y)) / (2 * h);
    const glm::dvec3 fd2 =
        (skin(s + h * t2.x, t + h * t2.y) - skin(s - h * t2.x, t - h * t2.y)) / (2 * h);
    // Analytic J = A + sum_i (p_i - v) g_i^T.
    const std::vector<double> w = weights(s, t);
    const std::vector<glm::dvec2> g = gradients(s, t);
    const glm::dvec3 pv = skin(s, t);
    glm::dmat3 j(0.0);
    for (int i = 0; i < 3; ++i) {
      const glm::dvec3 p = glm::dvec3(bones[i] * glm::dvec4(s, t, 0, 1));
      j += w[i] * glm::dmat3(bones[i]) + glm::outerProduct(p - pv, glm::dvec3(g[i], 0.0));
    }
    worst_j = std::max({worst_j, glm::length(j * t1 - fd1), glm::length(j * t2 - fd2)});
    const glm::dvec3 fd_normal = glm::cross(fd1, fd2);
    worst_analytic = std::max(
        worst_analytic, angle_rad(glm::dvec3(fast_analytic[3 * n + v], fast_analytic[4 * n + v],
                                             fast_analytic[5 * n + v]),
                                  fd_normal));
    worst_prepared = std::max(
        worst_prepared, angle_rad(glm::dvec3(fast_prepared[3 * n + v], fast_prepared[4 * n + v],
                                             fast_prepared[5 * n + v]),
                                  fd_normal));
  }
  EXPECT_LT(worst_j, 1e-7);
  EXPECT_LT(worst_analytic, 1e-4);
  EXPECT_LT(worst_prepared, glm::radians(0.05));  // discrete gradients, h = 2/64
}

// Issue test 2: every bone the same rotation + uniform scale: all five methods agree;
// every bone the same general affine (shear, non-uniform scale): exact, eq2 and eq3 equal
// its inverse-transpose applied to the rest normal.
TEST(SkinningJob, SameMatrixOnEveryBone) {
  const RestMesh mesh = cylinder_mesh(24, 12, 2.0, 0.4, 0.8);
  const glm::dmat4 similarity = glm::translate(glm::dmat4(1.0), {3, -1, 2}) *
                                rotation(50, {1, 2, 3}) *
                                glm::scale(glm::dmat4(1.0), glm::dvec3(1.7));
  {
    const auto rig = pose_all(matrix_rig(mesh, {similarity, similarity}));
    const glm::dmat3 r(similarity);
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      const PreparedMesh& m = rig.prepared.parts[0];
      const glm::dvec3 expected = r * glm::dvec3(m.nx[v], m.ny[v], m.nz[v]);
      for (NormalMethod method : kLinearBlendMethods)
        EXPECT_LT(angle_rad(normal_at(rig.posed, method, v), expected), 1e-4)
            << method_name(method) << " vertex " << v;
    }
  }
  glm::dmat4 affine = glm::translate(glm::dmat4(1.0), {1, 2, 3}) * rotation(30, {0, 1, 0}) *
                      glm::scale(glm::dmat4(1.0), {2.0, 0.5, 1.2});
  affine[1][0] += 0.7;  // shear
  const auto rig = pose_all(matrix_rig(mesh, {affine, affine}));
  const glm::dmat3 inverse_transpose = glm::inverse(glm::transpose(glm::dmat3(affine)));
  const PreparedMesh& m = rig.prepared.parts[0];
  double worst_blended = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::dvec3 rest_n(m.nx[v], m.ny[v], m.nz[v]);
    const glm::dvec3 expected = inverse_transpose * rest_n;
    for (NormalMethod method : {NormalMethod::kExact, NormalMethod::kEq2, NormalMethod::kEq3})
      EXPECT_LT(angle_rad(normal_at(rig.posed, method, v), expected), 1e-4)
          << method_name(method) << " vertex " << v;
    worst_blended = std::max(worst_blended,
                             angle_rad(normal_at(rig.posed, NormalMethod::kBlended, v), expected));
  }
  EXPECT_GT(worst_blended, glm::radians(10.0));  // A n' is wrong for a general affine map
}

// Issue test 6: a bone with non-uniform scale: eq2 and eq3 differ. All bones rigid
// (rotation + translation): eq3 equals blended (R^{-T} = R), eq2 does not (A is not a rotation).
TEST(SkinningJob, Eq2AndEq3OnScaleAndRigidBones) {
  const RestMesh mesh = cylinder_mesh(32, 16, 2.0, 0.4, 1.0);
  const glm::dmat4 bent = glm::translate(glm::dmat4(1.0), {1, 0, 0}) * rotation(90, {0, 0, 1}) *
                          glm::translate(glm::dmat4(1.0), {-1, 0, 0});
  {
    const glm::dmat4 scaled = bent * glm::scale(glm::dmat4(1.0), {1.0, 2.5, 0.6});
    const auto rig = pose_all(matrix_rig(mesh, {glm::dmat4(1.0), scaled}));
    double worst = 0;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
      worst = std::max(worst, angle_degrees(normal_at(rig.posed, NormalMethod::kEq2, v),
                                            normal_at(rig.posed, NormalMethod::kEq3, v)));
    EXPECT_GT(worst, 5.0);
  }
  // Different axes, so that the blend A is not a similarity.
  const auto rig = pose_all(matrix_rig(mesh, {rotation(60, {1, 0, 0}), bent}));
  double worst_eq3 = 0, worst_eq2 = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::dvec3 blended = normal_at(rig.posed, NormalMethod::kBlended, v);
    worst_eq3 =
        std::max(worst_eq3, angle_rad(normal_at(rig.posed, NormalMethod::kEq3, v), blended));
    worst_eq2 =
        std::max(worst_eq2, angle_rad(normal_at(rig.posed, NormalMethod::kEq2, v), blended));
  }
  EXPECT_LT(worst_eq3, 1e-5);
  EXPECT_GT(worst_eq2, glm::radians(5.0));
}

// Issue test 7 (degenerate bones): a bone scaled to zero gives finite unit normals; vertices
// fully on it fall back down the documented chain to the rest normal, and are counted.
TEST(SkinningJob, BoneScaledToZeroGivesFiniteCountedNormals) {
  const RestMesh mesh = cylinder_mesh(16, 8, 2.0, 0.4, 0.5);
  const glm::dmat4 zero =
      glm::translate(glm::dmat4(1.0), {1, 0, 0}) * glm::scale(glm::dmat4(1.0), glm::dvec3(0.0));
  const auto rig = pose_all(matrix_rig(mesh, {glm::dmat4(1.0), zero}));
  const PreparedMesh& m = rig.prepared.parts[0];
  std::size_t on_zero_bone = 0;
  for (std::size_t v = 0; v < m.vertex_count; ++v) on_zero_bone += mesh.weights[2 * v + 1] == 1.0f;
  ASSERT_GT(on_zero_bone, 0u);
  for (NormalMethod method : kLinearBlendMethods) {
    for (std::size_t v = 0; v < m.vertex_count; ++v) {
      const glm::dvec3 n = normal_at(rig.posed, method, v);
      ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z))
          << method_name(method);
      EXPECT_NEAR(glm::length(n), 1.0, 1e-5) << method_name(method);
      if (mesh.weights[2 * v + 1] == 1.0f && method != NormalMethod::kRecomputed) {
        EXPECT_LT(angle_rad(n, glm::dvec3(m.nx[v], m.ny[v], m.nz[v])), 1e-6)
            << method_name(method);  // A = 0: every method in the chain is zero
      }
    }
    if (method != NormalMethod::kRecomputed) {
      EXPECT_EQ(rig.posed.fallback_vertices[method_index(method)], on_zero_bone)
          << method_name(method);
    }
  }
  // All collapsed vertices sit at one point: their faces have no area.
  EXPECT_GT(rig.posed.fallback_vertices[method_index(NormalMethod::kRecomputed)], 0u);
}

TEST(SkinningJob, ValidateRejectsBadSpans) {
  RandomRig rig = random_rig(10, 2, 3, 1, 1.0);
  std::vector<float> buf(10);
  SkinningJob job;
  job.bones = rig.bones;
  job.SetRest(rig.mesh);
  job.out_x = buf, job.out_y = buf, job.out_z = buf, job.out_nx = buf, job.out_ny = buf,
  job.out_nz = buf;
  std::string why;
  EXPECT_TRUE(job.Validate(&why)) << why;
  job.bones = std::span<const BoneMatrix>(rig.bones).first(2);  // joint 2 now out of range
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_NE(why.find("joint index"), std::string::npos) << why;
  EXPECT_FALSE(job.Run());
  job.bones = rig.bones;
  job.method = NormalMethod::kEq3;  // no bone normals
  EXPECT_FALSE(job.Validate(&why));
  job.method = NormalMethod::kExact;
  std::vector<float> short_buf(9);
  job.out_nz = short_buf;
  EXPECT_FALSE(job.Validate(&why));
  job.out_nz = buf;
  job.implied_last_gradient = true;  // the gradient spans must then be one slot shorter
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_NE(why.find("(influence_count - 1)"), std::string::npos) << why;
  job.grad_t1 = job.grad_t1.first(rig.n), job.grad_t2 = job.grad_t2.first(rig.n);
  EXPECT_TRUE(job.Validate(&why)) << why;
  rig.bones[1].row[2].w = NAN;
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_NE(why.find("not finite"), std::string::npos) << why;
}

// The range overload skins exactly the vertices asked for, with the full run's values (to
// rounding, on a machine where the portable loop handles what the AVX-512 path does here).
TEST(SkinningJob, RangeRunEqualsFullRun) {
  const RandomRig rig = random_rig(300, 5, 7, 9, 3.0);
  const JobOutput full = run(rig, NormalMethod::kExact);
  std::vector<float> x(rig.n, -7.0f), y(rig.n), z(rig.n), nx(rig.n, -7.0f), ny(rig.n), nz(rig.n);
  SkinningJob job;
  job.bones = rig.bones;
  job.SetRest(rig.mesh);
  job.out_x = x, job.out_y = y, job.out_z = z, job.out_nx = nx, job.out_ny = ny, job.out_nz = nz;
  ASSERT_TRUE(job.Run(100, 200));
  for (std::size_t v = 0; v < rig.n; ++v) {
    if (v >= 100 && v < 200) {
      EXPECT_NEAR(x[v], full.x[v], 1e-5f);
      EXPECT_NEAR(nx[v], full.nx[v], 1e-6f);
    } else {
      EXPECT_EQ(x[v], -7.0f);
      EXPECT_EQ(nx[v], -7.0f);
    }
  }
}

// A capped influence list has sum_i g_i != 0; the -(sum_i a_i) v term keeps the exact normal
// independent of where the rig stands: translating every bone leaves it unchanged, while the
// paper's literal form A + sum_i p_i g_i^T (no correction) would change.
TEST(SkinningJob, CappedListStaysTranslationInvariant) {
  RandomRig rig = random_rig(1000, 3, 20, 77, 1.0);
  for (std::size_t v = 0; v < rig.n; ++v) {  // slot 0 of every vertex: sum_i g_i != 0
    rig.mesh.grad_t1[v] += 0.4f, rig.mesh.grad_t2[v] -= 0.3f;
    const TangentFrame f = tangent_frame(glm::vec3(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]));
    rig.g[v] = double(rig.mesh.grad_t1[v]) * glm::dvec3(f.t1) +
               double(rig.mesh.grad_t2[v]) * glm::dvec3(f.t2);
  }
  const JobOutput here = run(rig, NormalMethod::kExact);
  RandomRig moved = rig;
  const glm::vec3 offset(30.0f, -20.0f, 50.0f);
  for (BoneMatrix& b : moved.bones)
    for (int r = 0; r < 3; ++r) b.row[r].w += offset[r];
  const JobOutput there = run(moved, NormalMethod::kExact);
  double worst = 0, worst_uncorrected = 0;
  for (std::size_t v = 0; v < rig.n; ++v) {
    const glm::dvec3 a(here.nx[v], here.ny[v], here.nz[v]),
        b(there.nx[v], there.ny[v], there.nz[v]);
    worst = std::max(worst, angle_rad(a, b));
    // The uncorrected form's change: J t gains (sum_i a_i) offset.
    const TangentFrame f = tangent_frame(glm::vec3(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]));
    const glm::dmat3 j = paper_jacobian(rig, v), jm = paper_jacobian(moved, v);
    worst_uncorrected = std::max(
        worst_uncorrected, angle_rad(glm::cross(j * glm::dvec3(f.t1), j * glm::dvec3(f.t2)),
                                     glm::cross(jm * glm::dvec3(f.t1), jm * glm::dvec3(f.t2))));
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(worst_uncorrected, 0.1);
}

}  // namespace
}  // namespace skinray

namespace skinray {
namespace {

using namespace job_testing;

// A frame skins its positions once (posing.h): the methods after the first run normals-only
// jobs. Those write exactly the normals (and counts) of a job that writes positions too, touch
// no position, and exist for every method but exact, which writes the positions it skins.
TEST(SkinningJob, NormalsOnlyJobsWriteTheSameNormalsAndNoPositions) {
  for (const bool dual_quaternion : {false, true}) {
    const RandomDqRig dq = random_dq_rig(2003, 4, 50, 17, 3.0, true);
    std::vector<BoneNormalMatrix> bone_normals(dq.rig.bones.size());
    compute_bone_normals(dq.rig.bones, bone_normals);
    const SkinningModel skinning =
        dual_quaternion ? SkinningModel::kDualQuaternion : SkinningModel::kLinearBlend;
    for (SkinningKernel kernel : runnable_kernels(dq.rig.bones.size()))
      for (NormalMethod method : skinning_methods(skinning)) {
        if (method_facts(method).source != NormalSource::kSkinningLoop) continue;
        SCOPED_TRACE(std::string(kernel_name(kernel)) + " " + std::string(method_name(method)));
        const std::size_t n = dq.rig.n;
        std::vector<float> x(n), y(n), z(n), nx(n), ny(n), nz(n), mx(n, -7.0f), my(n, -7.0f),
            mz(n, -7.0f);
        SkinningJob job;
        job.skinning = skinning;
        job.method = method;
        job.kernel = kernel;
        job.bones = dq.rig.bones;
        job.bone_normals = bone_normals;
        if (dual_quaternion) job.bone_dqs = dq.dqs;
        job.SetRest(dq.rig.mesh);
        job.out_x = x, job.out_y = y, job.out_z = z;
        job.out_nx = nx, job.out_ny = ny, job.out_nz = nz;
        SkinningCounters both, alone;
        ASSERT_TRUE(job.Run(&both));
        job.out_x = job.out_y = job.out_z = {};
        job.out_nx = mx, job.out_ny = my, job.out_nz = mz;
        std::string why;
        if (method == NormalMethod::kExact) {
          EXPECT_FALSE(job.Validate(&why));
          EXPECT_EQ(why, "exact writes the positions it skins: give out_x, out_y, out_z");
          continue;
        }
        ASSERT_TRUE(job.Validate(&why)) << why;
        ASSERT_TRUE(job.Run(&alone));
        EXPECT_EQ(alone.fallback_vertices, both.fallback_vertices);
        EXPECT_EQ(mx, nx);
        EXPECT_EQ(my, ny);
        EXPECT_EQ(mz, nz);
      }
  }
}

// A frame's positions come from its first job (posing.h): every method of a model, on every
// kernel, with the last gradient stored or implied, skins the same positions to the bit, so
// whichever method comes first, the images and statistics are the same.
TEST(SkinningJob, EveryMethodSkinsTheSamePositions) {
  for (const bool implied : {false, true})
    for (const bool dual_quaternion : {false, true}) {
      RandomDqRig dq = random_dq_rig(2003, 4, 50, 23, 3.0, true);
      if (implied) imply_last_gradient(dq.rig);
      const SkinningModel skinning =
          dual_quaternion ? SkinningModel::kDualQuaternion : SkinningModel::kLinearBlend;
      for (SkinningKernel kernel : runnable_kernels(dq.rig.bones.size())) {
        SCOPED_TRACE(std::string(kernel_name(kernel)) + (dual_quaternion ? " dqs" : " lbs") +
                     (implied ? " implied" : " every slot"));
        std::vector<JobOutput> outputs;
        for (NormalMethod method : skinning_methods(skinning))
          outputs.push_back(dual_quaternion ? run_dqs(dq, method, kernel)
                                            : run(dq.rig, method, kernel));
        for (const JobOutput& out : outputs) {
          EXPECT_EQ(out.x, outputs.front().x);
          EXPECT_EQ(out.y, outputs.front().y);
          EXPECT_EQ(out.z, outputs.front().z);
        }
      }
    }
}

// A job writes what it is given spans for, and needs one of positions and normals.
TEST(SkinningJob, OutputsAreWhatTheSpansAsk) {
  const RandomRig rig = random_rig(40, 3, 5, 2, 1.0);
  std::vector<float> x(40), y(40), z(40), nx(40, -7.0f);
  SkinningJob job;
  job.bones = rig.bones;
  job.SetRest(rig.mesh);
  std::string why;
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_EQ(why, "no outputs: give positions, normals or both");
  job.out_x = x, job.out_y = y, job.out_z = z;  // positions only
  job.method = NormalMethod::kRecomputed;       // not read without normal outputs
  EXPECT_TRUE(job.Validate(&why)) << why;
  ASSERT_TRUE(job.Run());
  const JobOutput with_normals = run(rig, NormalMethod::kBlended);
  EXPECT_EQ(x, with_normals.x);
  EXPECT_EQ(y, with_normals.y);
  EXPECT_EQ(z, with_normals.z);
}

}  // namespace
}  // namespace skinray

// Issue 15: dual quaternion skinning checked independently of skinning/'s helpers, on every
// kernel the CPU has: a literal double-precision DQS (Kavan et al. 2008) with its own quaternion
// algebra as the oracle of positions and of the rotation normal; the bone split
// (compute_bone_dual_quaternions); finite differences of the position map against the exact
// normal; the fallback chain and the methods the model refuses.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/skinning_job.h"
#include "tests/skinning/random_rig.h"

namespace skinray {
namespace {

using job_testing::angle_rad;
using job_testing::DqBoneParts;
using job_testing::JobOutput;
using job_testing::random_dq_rig;
using job_testing::RandomDqRig;
using job_testing::RandomRig;
using job_testing::run_dqs;
using job_testing::runnable_kernels;

// Quaternions (x, y, z, w), written out plainly.
struct Quat {
  double x = 0, y = 0, z = 0, w = 0;
};
Quat quat(glm::dvec4 q) {
  return {q.x, q.y, q.z, q.w};
}
Quat pure(glm::dvec3 v) {
  return {v.x, v.y, v.z, 0.0};
}
glm::dvec3 vec(Quat q) {
  return {q.x, q.y, q.z};
}
Quat operator*(Quat a, Quat b) {  // the Hamilton product
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
Quat operator*(double s, Quat a) {
  return {s * a.x, s * a.y, s * a.z, s * a.w};
}
Quat operator+(Quat a, Quat b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
}
Quat conjugate(Quat a) {
  return {-a.x, -a.y, -a.z, a.w};
}
double dot(Quat a, Quat b) {
  return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}
// q u q* for a unit q: u rotated.
glm::dvec3 rotate(Quat q, glm::dvec3 u) {
  return vec(q * pure(u) * conjugate(q));
}

// One vertex's influences for the oracle: joints and (possibly perturbed) weights.
struct Influences {
  std::vector<int> joint;
  std::vector<double> weight;
};

Influences influences_of(const RandomDqRig& dq, std::size_t v) {
  Influences in;
  for (int i = 0; i < dq.rig.k; ++i) {
    in.joint.push_back(dq.rig.mesh.joint[i * dq.rig.n + v]);
    in.weight.push_back(dq.rig.mesh.weight[i * dq.rig.n + v]);
  }
  return in;
}

struct OracleBlend {
  glm::dmat3 s;     // sum_i w_i S_i
  Quat real, dual;  // normalized by |real|
};

// Kavan et al.'s dual quaternion linear blending, with the scale/shear parts blended linearly:
// each bone's dual quaternion (q_i, (1/2) (t_i, 0) q_i) is flipped to the hemisphere of slot 0's
// real part (`hemispheres` false: blended as given, which the sign-choice check compares to).
OracleBlend blend(const std::vector<DqBoneParts>& parts, const Influences& in,
                  bool hemispheres = true) {
  OracleBlend b{glm::dmat3(0.0), {}, {}};
  const Quat pivot = quat(parts[in.joint[0]].q);
  for (std::size_t i = 0; i < in.joint.size(); ++i) {
    const DqBoneParts& p = parts[in.joint[i]];
    const Quat q = quat(p.q);
    const Quat d = 0.5 * (pure(p.t) * q);
    const double sign = !hemispheres || dot(q, pivot) >= 0.0 ? 1.0 : -1.0;
    b.s += in.weight[i] * p.s;
    b.real = b.real + (sign * in.weight[i]) * q;
    b.dual = b.dual + (sign * in.weight[i]) * d;
  }
  const double length = std::sqrt(dot(b.real, b.real));
  b.real = (1.0 / length) * b.real, b.dual = (1.0 / length) * b.dual;
  return b;
}

// The rigid transform of the normalized blend applied to S v': rotation, then the translation
// 2 vec(e r*).
glm::dvec3 oracle_position(const OracleBlend& b, glm::dvec3 rest) {
  return rotate(b.real, b.s * rest) + 2.0 * vec(b.dual * conjugate(b.real));
}

// What engines do: the blended rotation times S^{-T} n' (as det(S) S^{-T} n', cof(S) n').
glm::dvec3 oracle_rotation_normal(const OracleBlend& b, glm::dvec3 rest_n) {
  return rotate(b.real, glm::determinant(b.s) * glm::inverse(glm::transpose(b.s)) * rest_n);
}

glm::dvec3 rest_position(const RandomDqRig& dq, std::size_t v) {
  return {dq.rig.mesh.x[v], dq.rig.mesh.y[v], dq.rig.mesh.z[v]};
}
glm::dvec3 rest_normal(const RandomDqRig& dq, std::size_t v) {
  return {dq.rig.mesh.nx[v], dq.rig.mesh.ny[v], dq.rig.mesh.nz[v]};
}
glm::dvec3 position_of(const JobOutput& o, std::size_t v) {
  return {o.x[v], o.y[v], o.z[v]};
}

std::string trace(SkinningKernel kernel, int bones, int k, const char* layout) {
  return std::string(kernel_name(kernel)) + ", " + std::to_string(bones) +
         " bones, K = " + std::to_string(k) + ", " + layout;
}

// Issue 15 test 1: positions (of every method's run) within 1e-5 of the posed bounding-box
// diagonal and rotation normals within 1e-5 rad of the literal oracle, 1 to 8 influences,
// palettes of 11, 40 and 80 bones (the AVX-512 kernel's one- and two-half tables; not 80),
// 1003 vertices (a masked tail). Quaternions of either sign (w < 0 for half the bones) and
// about half of the slots more than 180 degrees from slot 0's, so that the hemisphere choice
// matters; random translations and scale/shear: "given" feeds the parts (a symmetric S, signs as
// drawn) to the job, "decomposed" feeds compute_bone_dual_quaternions of the matrices (S
// symmetric).
TEST(DualQuaternionSkinning, MatchesLiteralOracleOnEveryKernel) {
  for (const char* layout : {"given", "decomposed"})
    for (int bone_count : {11, 40, 80})
      for (int k = 1; k <= kMaxInfluences; ++k) {
        const bool decomposed = layout == std::string("decomposed");
        const RandomDqRig dq = random_dq_rig(1003, k, bone_count, 500 + k, 3.0, decomposed);
        const std::size_t n = dq.rig.n;
        std::vector<glm::dvec3> positions(n), normals(n);
        glm::dvec3 lo(1e300), hi(-1e300);
        std::size_t flipped = 0, sign_matters = 0;
        for (std::size_t v = 0; v < n; ++v) {
          const Influences in = influences_of(dq, v);
          const OracleBlend b = blend(dq.parts, in);
          positions[v] = oracle_position(b, rest_position(dq, v));
          normals[v] = oracle_rotation_normal(b, rest_normal(dq, v));
          lo = glm::min(lo, positions[v]), hi = glm::max(hi, positions[v]);
          for (int i = 1; i < k; ++i)
            flipped += glm::dot(dq.parts[in.joint[i]].q, dq.parts[in.joint[0]].q) < 0.0;
          const glm::dvec3 naive =
              oracle_position(blend(dq.parts, in, false), rest_position(dq, v));
          sign_matters += glm::length(naive - positions[v]) > 0.1;
        }
        if (k > 1) {  // the rig exercises the hemisphere choice
          std::printf(
              "%s, %d bones, K = %d: %zu of %zu slots flipped, sign matters at %zu of "
              "%zu vertices\n",
              layout, bone_count, k, flipped, n * (k - 1), sign_matters, n);
          EXPECT_GT(flipped, n * (k - 1) / 10) << "K = " << k;
          EXPECT_GT(sign_matters, n / 10) << "K = " << k;
        }
        const double tolerance = 1e-5 * glm::length(hi - lo);
        for (SkinningKernel kernel : runnable_kernels(dq.parts.size())) {
          SCOPED_TRACE(trace(kernel, bone_count, k, layout));
          const JobOutput rotation = run_dqs(dq, NormalMethod::kRotation, kernel),
                          exact = run_dqs(dq, NormalMethod::kExact, kernel),
                          only = run_dqs(dq, NormalMethod::kRecomputed, kernel);
          EXPECT_EQ(rotation.counters.kernel, kernel);
          EXPECT_EQ(rotation.counters.fallback_vertices, 0u);
          double worst_position = 0, worst_normal = 0;
          for (std::size_t v = 0; v < n; ++v) {
            for (const JobOutput* out : {&rotation, &exact, &only})
              worst_position =
                  std::max(worst_position, glm::length(position_of(*out, v) - positions[v]));
            ASSERT_NEAR(glm::length(rotation.normal(v)), 1.0, 1e-5) << "vertex " << v;
            worst_normal = std::max(worst_normal, angle_rad(rotation.normal(v), normals[v]));
          }
          EXPECT_LT(worst_position, tolerance);
          EXPECT_LT(worst_normal, 1e-5);
        }
      }
}

// Issue 15 test 2 helpers. The float outputs as doubles.
glm::dvec4 real_of(const BoneDualQuaternion& d) {
  return glm::dvec4(d.real);
}
glm::dmat3 scale_shear_of(const BoneDualQuaternion& d) {
  return glm::dmat3(d.scale_shear);
}
// t = 2 vec(dual real*).
glm::dvec3 translation_of(const BoneDualQuaternion& d) {
  return 2.0 * vec(quat(glm::dvec4(d.dual)) * conjugate(quat(glm::dvec4(d.real))));
}
double max_abs(const glm::dmat3& m) {
  double r = 0;
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 3; ++i) r = std::max(r, std::abs(m[c][i]));
  return r;
}

// The orthogonal polar factor by Higham's Newton iteration X <- (X + X^{-T}) / 2 (for det > 0:
// the closest rotation), independent of the eigenvector method under test.
glm::dmat3 polar_rotation(glm::dmat3 x) {
  for (int i = 0; i < 100; ++i) {
    const glm::dmat3 next = 0.5 * (x + glm::inverse(glm::transpose(x)));
    if (max_abs(next - x) < 1e-15) return next;
    x = next;
  }
  return x;
}

struct Split {
  glm::dvec4 q;  // the job's real part
  glm::dmat3 r, s;
  glm::dvec3 t;
};

// Decomposes M = [Mbar | t] and checks what holds for every matrix: a unit real part with
// w >= 0, R(q) a rotation, R S = Mbar and the translation back, all within float precision.
Split split_and_check(const glm::dmat4& m) {
  const std::vector<BoneMatrix> bones = {job_testing::to_bone(m)};
  std::vector<BoneDualQuaternion> out(1);
  compute_bone_dual_quaternions(bones, out);
  Split s{real_of(out[0]), {}, scale_shear_of(out[0]), translation_of(out[0])};
  s.r = job_testing::rotation_matrix(s.q);
  const glm::dmat3 mbar(job_testing::from_bone(bones[0]));
  const double scale = std::max(1.0, max_abs(mbar));
  EXPECT_NEAR(glm::length(s.q), 1.0, 1e-6);
  EXPECT_GE(s.q.w, 0.0);
  EXPECT_LT(max_abs(glm::transpose(s.r) * s.r - glm::dmat3(1.0)), 1e-6);
  EXPECT_NEAR(glm::determinant(s.r), 1.0, 1e-6);
  EXPECT_LT(max_abs(s.r * s.s - mbar), 2e-6 * scale);
  EXPECT_LT(glm::length(s.t - glm::dvec3(m[3])),
            2e-6 * std::max(1.0, glm::length(glm::dvec3(m[3]))));
  return s;
}

glm::dmat3 diagonal(double a, double b, double c) {
  return glm::dmat3(glm::dvec3(a, 0, 0), glm::dvec3(0, b, 0), glm::dvec3(0, 0, c));
}

glm::dmat4 affine(const glm::dmat3& mbar, glm::dvec3 t) {
  glm::dmat4 m(mbar);
  m[3] = glm::dvec4(t, 1.0);
  return m;
}

// Issue 15 test 2: the split M = [R | t] [S | 0]. Rotation with non-uniform scale (S symmetric
// positive definite, the polar factor's: R equals the known rotation and Higham's iteration, S
// the known scale); general matrices against Higham's polar factor; a mirror (det < 0: R the
// closest rotation, S symmetric with the mirror on the smallest axis); a singular matrix (one
// axis scaled to 0) and the zero matrix; pure rotations of 179.9 and 180 degrees (S = I).
TEST(DualQuaternionSkinning, BoneDecompositionReconstructsTheMatrix) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const glm::dvec4 q0 = job_testing::random_quaternion(rng);
    const glm::dmat3 r0 = job_testing::rotation_matrix(q0);
    const glm::dmat3 s0 = job_testing::random_scale_shear(rng, true);
    const glm::dvec3 t(4 * u(rng), 4 * u(rng), 4 * u(rng));
    const Split s = split_and_check(affine(r0 * s0, t));
    EXPECT_LT(max_abs(s.r - r0), 1e-5);
    EXPECT_LT(max_abs(s.r - polar_rotation(r0 * s0)), 1e-5);
    EXPECT_LT(max_abs(s.s - s0), 1e-5);
    EXPECT_LT(max_abs(s.s - glm::transpose(s.s)), 1e-5);
    // Of +-q0, the one with w >= 0.
    EXPECT_LT(glm::length(s.q - (q0.w >= 0 ? q0 : -q0)), 1e-5);
    // A general matrix (S non-symmetric): R is still its polar factor, S = R^T Mbar symmetric.
    const glm::dmat3 general = r0 * job_testing::random_scale_shear(rng, false);
    const Split g = split_and_check(affine(general, t));
    EXPECT_LT(max_abs(g.r - polar_rotation(general)), 1e-5);
    EXPECT_LT(max_abs(g.s - glm::transpose(g.s)), 1e-5);
  }
  const glm::dmat3 turn =
      job_testing::rotation_matrix(glm::normalize(glm::dvec4(0.3, -0.5, 0.2, 0.7)));
  const glm::dmat3 frame =
      job_testing::rotation_matrix(glm::normalize(glm::dvec4(-0.6, 0.1, 0.4, 0.5)));
  {
    SCOPED_TRACE("mirror");
    // Mbar = R0 Q diag(2, 1.5, -0.5) Q^T: the closest rotation is R0 (the mirror goes on the
    // smallest singular value), S = Q diag(2, 1.5, -0.5) Q^T.
    const glm::dmat3 s0 = frame * diagonal(2.0, 1.5, -0.5) * glm::transpose(frame);
    const Split s = split_and_check(affine(turn * s0, glm::dvec3(1, -2, 3)));
    EXPECT_LT(max_abs(s.r - turn), 1e-5);
    EXPECT_LT(max_abs(s.s - s0), 1e-5);
    EXPECT_NEAR(glm::determinant(s.s), -1.5, 1e-5);
    // The closest rotation: no nearby rotation is closer (tr(R^T Mbar) largest).
    const double best = glm::dot(s.r[0], (turn * s0)[0]) + glm::dot(s.r[1], (turn * s0)[1]) +
                        glm::dot(s.r[2], (turn * s0)[2]);
    for (int i = 0; i < 50; ++i) {
      const glm::dmat3 other = s.r * job_testing::rotation_matrix(glm::normalize(glm::dvec4(
                                         0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng), 1.0)));
      const double value = glm::dot(other[0], (turn * s0)[0]) + glm::dot(other[1], (turn * s0)[1]) +
                           glm::dot(other[2], (turn * s0)[2]);
      EXPECT_LE(value, best + 1e-9);
    }
  }
  {
    SCOPED_TRACE("singular");
    const glm::dmat3 s0 = frame * diagonal(2.0, 0.7, 0.0) * glm::transpose(frame);
    const Split s = split_and_check(affine(turn * s0, glm::dvec3(0.5, 0, -1)));
    EXPECT_LT(max_abs(s.r - turn), 1e-5);
    EXPECT_LT(max_abs(s.s - s0), 1e-5);
  }
  {
    SCOPED_TRACE("zero");
    const Split s = split_and_check(affine(glm::dmat3(0.0), glm::dvec3(1, 2, 3)));
    EXPECT_EQ(max_abs(s.s), 0.0);
  }
  for (double degrees : {179.9, 180.0})
    for (glm::dvec3 axis : {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1),
                            glm::dvec3(1, 2, -2) / 3.0, glm::dvec3(-0.48, 0.6, 0.64)}) {
      SCOPED_TRACE(std::to_string(degrees) + " degrees about (" + std::to_string(axis.x) + ", " +
                   std::to_string(axis.y) + ", " + std::to_string(axis.z) + ")");
      const double half = 0.5 * glm::radians(degrees);
      const glm::dvec4 q0(std::sin(half) * axis, std::cos(half));
      const glm::dmat3 r0 = job_testing::rotation_matrix(q0);
      const Split s = split_and_check(affine(r0, glm::dvec3(-1, 0.25, 2)));
      EXPECT_LT(max_abs(s.r - r0), 1e-6);
      EXPECT_LT(max_abs(s.s - glm::dmat3(1.0)), 1e-6);
      if (degrees < 180.0) {
        EXPECT_LT(glm::length(s.q - q0), 1e-6);
      } else {
        EXPECT_LT(std::abs(s.q.w), 1e-6);
        EXPECT_LT(std::min(glm::length(s.q - q0), glm::length(s.q + q0)), 1e-6);
      }
    }
}

// The position map of the oracle at rest point v' + h d with weights w_i + h g_i . d, renormalized
// to sum 1 as rest preparation does (a capped list's gradients do not sum to zero).
glm::dvec3 moved_position(const RandomDqRig& dq, std::size_t v, const std::vector<double>& g_dot_d,
                          glm::dvec3 d, double h) {
  Influences in = influences_of(dq, v);
  double sum = 0.0;
  for (std::size_t i = 0; i < in.weight.size(); ++i) sum += in.weight[i] += h * g_dot_d[i];
  for (double& w : in.weight) w /= sum;
  return oracle_position(blend(dq.parts, in), rest_position(dq, v) + h * d);
}

// J d by central differences of the oracle (d = t1 or t2, g_i . t1 = a_i, g_i . t2 = b_i).
glm::dvec3 finite_jacobian(const RandomDqRig& dq, std::size_t v, bool second) {
  const TangentFrame f = tangent_frame(glm::vec3(rest_normal(dq, v)));
  const glm::dvec3 d = glm::dvec3(second ? f.t2 : f.t1);
  std::vector<double> g;
  for (int i = 0; i < dq.rig.k; ++i) {
    const glm::vec2 ab = slot_gradient(dq.rig.mesh, i, v);
    g.push_back(second ? ab.y : ab.x);
  }
  const double h = 1e-4;
  return (moved_position(dq, v, g, d, h) - moved_position(dq, v, g, d, -h)) / (2.0 * h);
}

// Issue 15 test 3: the exact normal is (J t1) x (J t2) of the DQS position map, J from finite
// differences of the oracle in double (weights varying by their gradients along the rest tangent
// plane), within 1e-4 rad on every kernel; random rigs with translations, scale/shear (given and
// decomposed), 1 to 8 influences, every gradient stored, the last implied, and capped lists (the
// gradients do not sum to zero). Vertices where J t1 and J t2 are within 0.1 rad of parallel
// (a fold: the normal is ill-conditioned in float) are left out; most are compared. The rotation
// normal misses the weight-gradient term: it is far off on the same rigs.
TEST(DualQuaternionSkinning, ExactNormalMatchesFiniteDifferencesOnEveryKernel) {
  for (const char* layout : {"full", "implied", "capped"})
    for (bool decomposed : {false, true})
      for (int bone_count : {11, 40})
        for (int k = 1; k <= kMaxInfluences; ++k) {
          const bool capped = layout == std::string("capped");
          RandomDqRig dq =
              random_dq_rig(503, k, bone_count, 900 + k + 17 * bone_count, 2.0, decomposed, capped);
          if (layout == std::string("implied")) job_testing::imply_last_gradient(dq.rig);
          const std::size_t n = dq.rig.n;
          std::vector<glm::dvec3> fd(n, glm::dvec3(NAN));
          for (std::size_t v = 0; v < n; ++v) {
            const glm::dvec3 j1 = finite_jacobian(dq, v, false), j2 = finite_jacobian(dq, v, true);
            const glm::dvec3 c = glm::cross(j1, j2);
            if (glm::length(c) > std::sin(0.1) * glm::length(j1) * glm::length(j2)) fd[v] = c;
          }
          for (SkinningKernel kernel : runnable_kernels(dq.parts.size())) {
            SCOPED_TRACE(trace(kernel, bone_count, k, layout) +
                         (decomposed ? ", decomposed" : ", given"));
            const JobOutput exact = run_dqs(dq, NormalMethod::kExact, kernel),
                            rotation = run_dqs(dq, NormalMethod::kRotation, kernel);
            EXPECT_EQ(exact.counters.kernel, kernel);
            EXPECT_EQ(exact.counters.fallback_vertices, 0u);
            std::size_t compared = 0;
            double worst = 0, worst_rotation = 0;
            for (std::size_t v = 0; v < n; ++v) {
              ASSERT_NEAR(glm::length(exact.normal(v)), 1.0, 1e-5) << "vertex " << v;
              if (std::isnan(fd[v].x)) continue;
              ++compared;
              worst = std::max(worst, angle_rad(exact.normal(v), fd[v]));
              worst_rotation = std::max(worst_rotation, angle_rad(rotation.normal(v), fd[v]));
            }
            EXPECT_LT(worst, 1e-4);
            EXPECT_GT(compared, n * 3 / 4);
            if (k > 1) {
              EXPECT_GT(worst_rotation, 0.05);
            }
          }
        }
}

// Issue 11 under DQS ("Tangent frames" of issue 15): exact's posed tangent is J t, J from
// finite differences of the oracle (J t = c J t1 + d J t2 for t = c t1 + d t2), orthogonal to
// the exact normal; rotation's is the blended rotation of S t, orthonormalized against its
// normal. Random rigs, 1 to 8 influences, every kernel, within 1e-4 rad where J is not folded.
TEST(DualQuaternionSkinning, ExactTangentMatchesFiniteDifferencesOnEveryKernel) {
  for (int k = 1; k <= kMaxInfluences; ++k) {
    RandomDqRig dq = random_dq_rig(211, k, 11, 300 + k, 2.0, true);
    job_testing::add_rest_tangents(dq.rig, 50 + k);
    const std::size_t n = dq.rig.n;
    std::vector<glm::dvec3> fd(n, glm::dvec3(NAN));
    for (std::size_t v = 0; v < n; ++v) {
      const glm::dvec3 j1 = finite_jacobian(dq, v, false), j2 = finite_jacobian(dq, v, true);
      if (glm::length(glm::cross(j1, j2)) > std::sin(0.1) * glm::length(j1) * glm::length(j2))
        fd[v] = double(dq.rig.mesh.tangent_c[v]) * j1 + double(dq.rig.mesh.tangent_s[v]) * j2;
    }
    for (SkinningKernel kernel : runnable_kernels(dq.parts.size())) {
      SCOPED_TRACE(trace(kernel, 11, k, "full"));
      const JobOutput exact = run_dqs(dq, NormalMethod::kExact, kernel, nullptr, true);
      const JobOutput rotation = run_dqs(dq, NormalMethod::kRotation, kernel, nullptr, true);
      EXPECT_EQ(exact.counters.tangent_fallback_vertices, 0u);
      std::size_t compared = 0;
      double worst = 0, worst_rotation = 0;
      for (std::size_t v = 0; v < n; ++v) {
        const glm::dvec3 t(exact.tx[v], exact.ty[v], exact.tz[v]);
        const glm::dvec3 r(rotation.tx[v], rotation.ty[v], rotation.tz[v]);
        // rotation: the oracle's blended rotation of S t, orthonormalized against its normal.
        const TangentFrame f = tangent_frame(glm::vec3(rest_normal(dq, v)));
        const glm::dvec3 rest_t = double(dq.rig.mesh.tangent_c[v]) * glm::dvec3(f.t1) +
                                  double(dq.rig.mesh.tangent_s[v]) * glm::dvec3(f.t2);
        const OracleBlend b = blend(dq.parts, influences_of(dq, v));
        const glm::dvec3 rn = rotation.normal(v);
        glm::dvec3 expected_r = rotate(b.real, b.s * rest_t);
        expected_r -= glm::dot(expected_r, rn) * rn;
        worst_rotation = std::max(worst_rotation, angle_rad(r, expected_r));
        ASSERT_NEAR(glm::length(t), 1.0, 1e-5) << v;
        ASSERT_NEAR(glm::dot(t, exact.normal(v)), 0.0, 1e-5) << v;
        ASSERT_NEAR(glm::length(r), 1.0, 1e-5) << v;
        ASSERT_NEAR(glm::dot(r, rotation.normal(v)), 0.0, 1e-5) << v;
        if (std::isnan(fd[v].x)) continue;
        ++compared;
        worst = std::max(worst, angle_rad(t, fd[v]));
      }
      EXPECT_LT(worst, 1e-4);
      EXPECT_LT(worst_rotation, 1e-4);
      EXPECT_GT(compared, n * 3 / 4);
    }
  }
}

// The normal-map cofactor under DQS: cof(J) t, cof(J) s, cof(J) n' over |cof(J) n'|, with J t1,
// J t2 and J n' (weights fixed: their gradients have no part along n') by finite differences of
// the oracle; every kernel, where J is not folded.
TEST(DualQuaternionSkinning, NormalMapCofactorMatchesFiniteDifferences) {
  for (int k : {1, 3, 8}) {
    RandomDqRig dq = random_dq_rig(151, k, 11, 700 + k, 2.0, true);
    job_testing::add_rest_tangents(dq.rig, 80 + k);
    const std::size_t n = dq.rig.n;
    std::vector<std::array<glm::dvec3, 3>> expected(n);
    std::vector<bool> compare(n, false);
    const std::vector<double> fixed(dq.rig.k, 0.0);
    for (std::size_t v = 0; v < n; ++v) {
      const glm::dvec3 j1 = finite_jacobian(dq, v, false), j2 = finite_jacobian(dq, v, true);
      const glm::dvec3 normal = rest_normal(dq, v);
      const double h = 1e-4;
      const glm::dvec3 jn =
          (moved_position(dq, v, fixed, normal, h) - moved_position(dq, v, fixed, normal, -h)) /
          (2.0 * h);
      const double c = dq.rig.mesh.tangent_c[v], d = dq.rig.mesh.tangent_s[v];
      const glm::dvec3 jt = c * j1 + d * j2, js = -d * j1 + c * j2;
      const glm::dvec3 cof_n = glm::cross(jt, js);
      compare[v] = glm::length(cof_n) > std::sin(0.1) * glm::length(jt) * glm::length(js);
      const double scale = 1.0 / glm::length(cof_n);
      expected[v] = {scale * glm::cross(js, jn), scale * glm::cross(jn, jt), scale * cof_n};
    }
    for (SkinningKernel kernel : runnable_kernels(dq.parts.size())) {
      SCOPED_TRACE(trace(kernel, 11, k, "full"));
      const JobOutput exact = run_dqs(dq, NormalMethod::kExact, kernel, nullptr, true, true);
      std::size_t compared = 0;
      double worst = 0.0;
      for (std::size_t v = 0; v < n; ++v) {
        if (!compare[v]) continue;
        ++compared;
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, glm::length(exact.cofactor_column(c, v) - expected[v][c]) /
                                      std::max(1.0, glm::length(expected[v][c])));
      }
      EXPECT_LT(worst, 1e-4);
      EXPECT_GT(compared, n * 3 / 4);
    }
  }
}

// Issue 15 test 6: the fallback chain exact -> rotation -> rest normal under DQS, on every
// kernel. Bone 2 is scaled to zero (S = 0): vertices wholly on it have no defined normal by
// either method and get the rest normal. At a "fold" vertex the exact J t1 is exactly zero
// (bones 0 and 1 the same 180-degree turn about x, bone 1 moved by (-2, 0, 0), weights 3/4 and
// 1/4, a_i = -+1/2 along t1 = x: the weight change cancels the motion), so exact falls back to
// rotation, R n' = -n', not to the rest normal. Every normal is unit, no position is NaN, and
// the counters count exactly those vertices.
TEST(DualQuaternionSkinning, ZeroBoneAndFoldFallBackOnEveryKernel) {
  RandomDqRig dq = random_dq_rig(1000, 2, 10, 31, 2.0, false);
  RandomRig& rig = dq.rig;
  PreparedMesh& mesh = rig.mesh;
  const std::size_t n = rig.n;
  const glm::dmat3 identity(1.0);
  dq.parts[0] = {glm::dvec4(1, 0, 0, 0), glm::dvec3(0.0), identity};
  dq.parts[1] = {glm::dvec4(1, 0, 0, 0), glm::dvec3(-2, 0, 0), identity};
  dq.parts[2] = {glm::dvec4(0, 0, 0, 1), glm::dvec3(0.0), glm::dmat3(0.0)};
  for (int b = 0; b < 3; ++b)
    rig.bones[b] = job_testing::to_bone(job_testing::bone_matrix(dq.parts[b]));
  // The rig's other vertices keep off bones 0..2.
  for (std::size_t s = 0; s < mesh.joint.size(); ++s)
    mesh.joint[s] = static_cast<uint16_t>(3 + mesh.joint[s] % 7);
  std::vector<int> kind(n, 0);  // 1: fold, 2: on the zero bone
  for (std::size_t v = 0; v < n; v += 40) {
    kind[v] = 1, kind[v + 20] = 2;
    mesh.x[v] = mesh.y[v] = mesh.z[v] = 0.0f;
    mesh.nx[v] = 0.0f, mesh.ny[v] = 0.0f, mesh.nz[v] = 1.0f;
    mesh.joint[v] = 0, mesh.joint[n + v] = 1;
    mesh.weight[v] = 0.75f, mesh.weight[n + v] = 0.25f;
    mesh.grad_t1[v] = -0.5f, mesh.grad_t1[n + v] = 0.5f;
    mesh.grad_t2[v] = 0.0f, mesh.grad_t2[n + v] = 0.0f;
    mesh.joint[v + 20] = 2, mesh.joint[n + v + 20] = 2;
  }
  for (bool decomposed : {false, true}) {
    dq.dqs = job_testing::given_dual_quaternions(dq.parts);
    if (decomposed) compute_bone_dual_quaternions(rig.bones, dq.dqs);
    for (SkinningKernel kernel : runnable_kernels(dq.parts.size()))
      for (NormalMethod method : {NormalMethod::kExact, NormalMethod::kRotation}) {
        SCOPED_TRACE(std::string(kernel_name(kernel)) + " " + std::string(method_name(method)) +
                     (decomposed ? ", decomposed" : ", given"));
        const JobOutput out = run_dqs(dq, method, kernel);
        std::size_t folds = 0, zeros = 0;
        for (std::size_t v = 0; v < n; ++v) {
          folds += kind[v] == 1, zeros += kind[v] == 2;
          const glm::dvec3 p = position_of(out, v), nrm = out.normal(v);
          ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << v;
          ASSERT_NEAR(glm::length(nrm), 1.0, 1e-5) << "vertex " << v;
          if (kind[v] == 1) {
            EXPECT_LT(glm::length(p - glm::dvec3(-0.5, 0, 0)), 1e-6) << "fold vertex " << v;
            EXPECT_LT(angle_rad(nrm, glm::dvec3(0, 0, -1)), 1e-6) << "fold vertex " << v;
          } else if (kind[v] == 2) {
            EXPECT_LT(glm::length(p), 1e-6) << "vertex " << v;
            EXPECT_LT(angle_rad(nrm, rest_normal(dq, v)), 1e-6) << "vertex " << v;
          }
        }
        EXPECT_EQ(out.counters.fallback_vertices,
                  method == NormalMethod::kExact ? folds + zeros : zeros);
      }
  }
}

// Issue 15 test 6: under DQS the job refuses the linear-blend methods (and LBS refuses
// rotation), and DQS needs one dual quaternion per bone; Run() then does nothing.
TEST(DualQuaternionSkinning, RefusesLinearBlendMethods) {
  const RandomDqRig dq = random_dq_rig(40, 3, 5, 1, 1.0, true);
  std::vector<float> buffer(dq.rig.n, -7.0f);
  SkinningJob job;
  job.skinning = SkinningModel::kDualQuaternion;
  job.bones = dq.rig.bones;
  job.bone_dqs = dq.dqs;
  std::vector<BoneNormalMatrix> bone_normals(dq.rig.bones.size());
  compute_bone_normals(dq.rig.bones, bone_normals);
  job.bone_normals = bone_normals;
  job.SetRest(dq.rig.mesh);
  job.out_x = buffer, job.out_y = buffer, job.out_z = buffer;
  job.out_nx = buffer, job.out_ny = buffer, job.out_nz = buffer;
  std::string why;
  for (NormalMethod method : {NormalMethod::kExact, NormalMethod::kRotation}) {
    job.method = method;
    EXPECT_TRUE(job.Validate(&why)) << why;
  }
  job.out_nx = job.out_ny = job.out_nz = {};  // positions only
  EXPECT_TRUE(job.Validate(&why)) << why;
  job.out_nx = buffer, job.out_ny = buffer, job.out_nz = buffer;
  for (NormalMethod method : {NormalMethod::kEq2, NormalMethod::kEq3, NormalMethod::kBlended}) {
    job.method = method;
    why.clear();
    EXPECT_FALSE(job.Validate(&why)) << method_name(method);
    EXPECT_EQ(why,
              std::string(method_name(method)) + " is not a method of dual quaternion skinning");
    EXPECT_FALSE(job.Run());
  }
  EXPECT_TRUE(std::all_of(buffer.begin(), buffer.end(), [](float x) { return x == -7.0f; }));
  job.method = NormalMethod::kExact;
  job.bone_dqs = {};
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_EQ(why, "dual quaternion skinning needs one bone dual quaternion per bone");
  // The loop reads one triangle of S: a non-symmetric one is refused.
  std::vector<BoneDualQuaternion> sheared = dq.dqs;
  sheared[2].scale_shear[1][0] += 0.01f;
  job.bone_dqs = sheared;
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_EQ(why, "a bone's scale/shear is not symmetric");
  job.skinning = SkinningModel::kLinearBlend;
  job.method = NormalMethod::kRotation;
  EXPECT_FALSE(job.Validate(&why));
  EXPECT_EQ(why, "rotation is not a method of linear blend skinning");
}

}  // namespace
}  // namespace skinray

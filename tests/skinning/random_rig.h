// Random rigs for SkinningJob and literal double-precision implementations of the math in
// skinning/README.md to test it against (skinning_job_test.cpp, skinning_kernels_test.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include "skinning/angle_error.h"
#include "skinning/skinning_job.h"

namespace skinray::job_testing {

inline BoneMatrix to_bone(const glm::dmat4& m) {
  BoneMatrix b;
  for (int r = 0; r < 3; ++r) b.row[r] = glm::vec4(glm::dvec4(m[0][r], m[1][r], m[2][r], m[3][r]));
  return b;
}

inline glm::dmat4 from_bone(const BoneMatrix& b) {
  glm::dmat4 m(1.0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m[c][r] = b.row[r][c];
  return m;
}

inline double angle_rad(glm::dvec3 a, glm::dvec3 b) {
  return glm::radians(angle_degrees(a, b));
}

// Owns the buffers of a hand-built PreparedMesh-like rig for the job.
struct RandomRig {
  std::size_t n = 0;
  int k = 0;
  std::vector<BoneMatrix> bones;
  PreparedMesh mesh;
  std::vector<glm::dvec3> g;  // gradients, slot-major like the mesh
};

// Random bones (identity + perturbation + translation), random weights summing to 1 and
// random tangent-plane gradients g = a t1 + b t2. With sum a = sum b = 0 (a full influence
// list), or, when `capped`, with sums of about +-0.5 (a list capped at k influences, whose
// dropped influences' gradients are missing).
inline RandomRig random_rig(std::size_t n, int k, int bone_count, uint32_t seed, double translation,
                            bool capped = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  RandomRig rig;
  rig.n = n, rig.k = k;
  for (int b = 0; b < bone_count; ++b) {
    glm::dmat4 m(1.0);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) m[c][r] += 0.4 * u(rng);
    m[3] = glm::dvec4(translation * u(rng), translation * u(rng), translation * u(rng), 1.0);
    rig.bones.push_back(to_bone(m));
  }
  PreparedMesh& mesh = rig.mesh;
  mesh.vertex_count = n;
  mesh.influence_count = k;
  mesh.joint.resize(n * k), mesh.weight.resize(n * k);
  mesh.grad_t1.resize(n * k), mesh.grad_t2.resize(n * k);
  rig.g.resize(n * k);
  for (std::size_t v = 0; v < n; ++v) {
    mesh.x.push_back(float(u(rng))), mesh.y.push_back(float(u(rng))),
        mesh.z.push_back(float(u(rng)));
    const glm::vec3 nrm = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
    mesh.nx.push_back(nrm.x), mesh.ny.push_back(nrm.y), mesh.nz.push_back(nrm.z);
    const TangentFrame f = tangent_frame(nrm);
    double wsum = 0, asum = 0, bsum = 0;
    std::vector<double> w(k), a(k), b(k);
    for (int i = 0; i < k; ++i) {
      w[i] = pos(rng), wsum += w[i];
      a[i] = 0.8 * u(rng), asum += a[i];
      b[i] = 0.8 * u(rng), bsum += b[i];
    }
    // The sums the gradients keep: 0, or a capped list's remainder.
    const double a_total = capped ? 0.5 * (u(rng) < 0 ? -1 : 1) : 0.0;
    const double b_total = capped ? -0.4 * (u(rng) < 0 ? -1 : 1) : 0.0;
    for (int i = 0; i < k; ++i) {
      const std::size_t s = i * n + v;
      mesh.joint[s] = static_cast<uint16_t>((v * 7 + i * 3) % bone_count);
      mesh.weight[s] = float(w[i] / wsum);
      mesh.grad_t1[s] = float(a[i] + (a_total - asum) / k);
      mesh.grad_t2[s] = float(b[i] + (b_total - bsum) / k);
      rig.g[s] =
          double(mesh.grad_t1[s]) * glm::dvec3(f.t1) + double(mesh.grad_t2[s]) * glm::dvec3(f.t2);
    }
  }
  return rig;
}

// The rig's gradients stored as rest preparation stores a whole list: the last slot's implied
// (minus the sum of the others, as the loop sums them), the gradient arrays one slot shorter.
// Only for a rig whose gradients sum to zero (not capped).
inline void imply_last_gradient(RandomRig& rig) {
  const std::size_t n = rig.n, last = static_cast<std::size_t>(rig.k - 1) * n;
  rig.mesh.implied_last_gradient = true;
  for (std::size_t v = 0; v < n; ++v) {
    const TangentFrame f = tangent_frame(glm::vec3(rig.mesh.nx[v], rig.mesh.ny[v], rig.mesh.nz[v]));
    const glm::vec2 g = slot_gradient(rig.mesh, rig.k - 1, v);
    rig.g[last + v] = double(g.x) * glm::dvec3(f.t1) + double(g.y) * glm::dvec3(f.t2);
  }
  rig.mesh.grad_t1.resize(last), rig.mesh.grad_t2.resize(last);
}

// Random unit rest tangents (c, d) in each vertex's tangent_frame(n).
inline void add_rest_tangents(RandomRig& rig, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 6.283185307179586);
  PreparedMesh& mesh = rig.mesh;
  mesh.tangent_c.resize(rig.n), mesh.tangent_s.resize(rig.n), mesh.tangent_w.resize(rig.n);
  for (std::size_t v = 0; v < rig.n; ++v) {
    const double a = angle(rng);
    mesh.tangent_c[v] = static_cast<float>(std::cos(a));
    mesh.tangent_s[v] = static_cast<float>(std::sin(a));
    mesh.tangent_w[v] = v % 3 ? 1.0f : -1.0f;
  }
}

struct JobOutput {
  std::vector<float> x, y, z, nx, ny, nz;
  std::vector<float> tx, ty, tz;  // posed tangents, when asked for (the mesh's rest frame)
  // The normal-map cofactor columns (SkinningJob::out_cof_*: t xyz, s xyz, n' xyz), when asked.
  std::array<std::vector<float>, 9> cofactor;
  SkinningCounters counters;
  glm::dvec3 cofactor_column(int c, std::size_t v) const {
    return {cofactor[3 * c][v], cofactor[3 * c + 1][v], cofactor[3 * c + 2][v]};
  }
  glm::dvec3 normal(std::size_t v) const { return {nx[v], ny[v], nz[v]}; }
};

// The job's normal-map cofactor outputs into `o`, sized for `n` vertices.
inline void ask_cofactor(SkinningJob& job, JobOutput& o, std::size_t n) {
  for (std::vector<float>& c : o.cofactor) c.resize(n);
  job.out_cof_tx = o.cofactor[0], job.out_cof_ty = o.cofactor[1], job.out_cof_tz = o.cofactor[2];
  job.out_cof_sx = o.cofactor[3], job.out_cof_sy = o.cofactor[4], job.out_cof_sz = o.cofactor[5];
  job.out_cof_nx = o.cofactor[6], job.out_cof_ny = o.cofactor[7], job.out_cof_nz = o.cofactor[8];
}

// The job's tangent outputs into `o`, sized for `n` vertices.
inline void ask_tangents(SkinningJob& job, JobOutput& o, std::size_t n) {
  o.tx.resize(n), o.ty.resize(n), o.tz.resize(n);
  job.out_tx = o.tx, job.out_ty = o.ty, job.out_tz = o.tz;
}

// Runs `method` on the whole rig with `kernel`, checking that the job is valid; `tangents`: also
// the posed tangents of the mesh's rest frame.
// `cofactor` (exact, with tangents): also the normal-map cofactor columns.
inline JobOutput run(const RandomRig& rig, NormalMethod method,
                     SkinningKernel kernel = SkinningKernel::kAuto, bool tangents = false,
                     bool cofactor = false) {
  JobOutput o;
  const std::size_t n = rig.n;
  o.x.resize(n), o.y.resize(n), o.z.resize(n), o.nx.resize(n), o.ny.resize(n), o.nz.resize(n);
  std::vector<BoneNormalMatrix> bone_normals(rig.bones.size());
  compute_bone_normals(rig.bones, bone_normals);
  SkinningJob job;
  job.method = method;
  job.kernel = kernel;
  job.bones = rig.bones;
  job.bone_normals = bone_normals;
  job.SetRest(rig.mesh);
  job.out_x = o.x, job.out_y = o.y, job.out_z = o.z;
  // recomputed: the loop's positions alone (its normals come from the posed mesh).
  if (method != NormalMethod::kRecomputed) job.out_nx = o.nx, job.out_ny = o.ny, job.out_nz = o.nz;
  if (tangents) ask_tangents(job, o, n);
  if (cofactor) ask_cofactor(job, o, n);
  std::string why;
  EXPECT_TRUE(job.Validate(&why)) << why;
  EXPECT_TRUE(job.Run(&o.counters));
  return o;
}

// p_i = M_i v' for slot s of vertex v.
inline glm::dvec3 bone_position(const RandomRig& rig, std::size_t v, std::size_t s) {
  const glm::dvec3 rest(rig.mesh.x[v], rig.mesh.y[v], rig.mesh.z[v]);
  return glm::dvec3(from_bone(rig.bones[rig.mesh.joint[s]]) * glm::dvec4(rest, 1.0));
}

// J = A + sum_i (p_i - origin) g_i^T, in double.
inline glm::dmat3 jacobian_about(const RandomRig& rig, std::size_t v, glm::dvec3 origin) {
  glm::dmat3 j(0.0);
  for (int i = 0; i < rig.k; ++i) {
    const std::size_t s = i * rig.n + v;
    j += double(rig.mesh.weight[s]) * glm::dmat3(from_bone(rig.bones[rig.mesh.joint[s]])) +
         glm::outerProduct(bone_position(rig, v, s) - origin, rig.g[s]);
  }
  return j;
}

// The paper's literal form A + sum_i p_i g_i^T: right only where sum_i g_i = 0.
inline glm::dmat3 paper_jacobian(const RandomRig& rig, std::size_t v) {
  return jacobian_about(rig, v, glm::dvec3(0.0));
}

// skinning/README.md's form A + sum_i (p_i - v) g_i^T, v = sum_i w_i p_i the posed vertex: right
// for a capped list too.
inline glm::dmat3 jacobian(const RandomRig& rig, std::size_t v) {
  glm::dvec3 posed(0.0);
  for (int i = 0; i < rig.k; ++i)
    posed += double(rig.mesh.weight[i * rig.n + v]) * bone_position(rig, v, i * rig.n + v);
  return jacobian_about(rig, v, posed);
}

// The kernels this CPU can run on a palette of `bone_count` bones (kAuto left out).
inline std::vector<SkinningKernel> runnable_kernels(std::size_t bone_count) {
  std::vector<SkinningKernel> kernels;
  for (SkinningKernel kernel : kAllKernels)
    if (kernel != SkinningKernel::kAuto && cpu_supports(kernel) &&
        (kernel != SkinningKernel::kAvx512 || bone_count <= kAvx512MaxBones))
      kernels.push_back(kernel);
  return kernels;
}

// Dual quaternion skinning (dual_quaternion_test.cpp). One bone by its parts,
// M = [R(q) | t] [S | 0], the unit quaternion q (x, y, z, w) with whichever sign it was given,
// every value representable in float (so that the float inputs the job gets are these).
struct DqBoneParts {
  glm::dvec4 q;
  glm::dvec3 t;
  glm::dmat3 s;  // column-major
};

// R(q) of a unit quaternion (x, y, z, w), column-major, written out.
inline glm::dmat3 rotation_matrix(glm::dvec4 q) {
  const double x = q.x, y = q.y, z = q.z, w = q.w;
  glm::dmat3 r;
  r[0] = glm::dvec3(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y));
  r[1] = glm::dvec3(2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x));
  r[2] = glm::dvec3(2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y));
  return r;
}

inline glm::dvec4 rounded_to_float(glm::dvec4 v) {
  return glm::dvec4(glm::vec4(v));
}

// The 4x4 matrix [R(q) | t] [S | 0].
inline glm::dmat4 bone_matrix(const DqBoneParts& b) {
  glm::dmat4 m(rotation_matrix(b.q) * b.s);
  m[3] = glm::dvec4(b.t, 1.0);
  return m;
}

// A random unit quaternion (x, y, z, w) turning up to 340 degrees either way about a random
// axis, given with a random sign: w < 0 for half of them, and about half of the pairs more than
// 180 degrees apart (q_i . q_j < 0), so that the hemisphere choice matters.
inline glm::dvec4 random_quaternion(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  glm::dvec3 axis;
  do axis = glm::dvec3(u(rng), u(rng), u(rng));
  while (glm::length(axis) < 0.2 || glm::length(axis) > 1.0);
  const double half = 0.5 * glm::radians(340.0 * u(rng));
  glm::dvec4 q(std::sin(half) * glm::normalize(axis), std::cos(half));
  if (u(rng) < 0) q = -q;
  return rounded_to_float(q);
}

// A random scale/shear: symmetric positive definite (Q diag(l) Q^T, l in [0.6, 1.7]: then R(q)
// is the polar factor of M and compute_bone_dual_quaternions must find these parts), or, when
// not `symmetric`, I + a random 0.35 perturbation with det > 0.3 (a shear the polar
// decomposition would split differently; only for parts given to the job directly).
inline glm::dmat3 random_scale_shear(std::mt19937& rng, bool symmetric) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), l(0.6, 1.7);
  glm::dmat3 s;
  if (symmetric) {
    const glm::dmat3 q =
        rotation_matrix(glm::normalize(glm::dvec4(u(rng), u(rng), u(rng), u(rng))));
    s = q *
        glm::dmat3(glm::dvec3(l(rng), 0, 0), glm::dvec3(0, l(rng), 0), glm::dvec3(0, 0, l(rng))) *
        glm::transpose(q);
    s = 0.5 * (s + glm::transpose(s));
  } else {
    do {
      s = glm::dmat3(1.0);
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) s[c][r] += 0.35 * u(rng);
    } while (glm::determinant(s) < 0.3);
  }
  for (int c = 0; c < 3; ++c) s[c] = glm::dvec3(glm::vec3(s[c]));
  return s;
}

struct RandomDqRig {
  RandomRig rig;  // bones: the matrices of `parts`
  std::vector<DqBoneParts> parts;
  std::vector<BoneDualQuaternion> dqs;  // `parts` as given (signs kept), or decomposed
};

// The parts as the job's input directly: real = q (with its sign), dual = (1/2) (t, 0) q
// (written out), S.
inline std::vector<BoneDualQuaternion> given_dual_quaternions(const std::vector<DqBoneParts>& p) {
  std::vector<BoneDualQuaternion> out;
  for (const DqBoneParts& b : p) {
    const glm::dvec3 qv(b.q), t = b.t;
    BoneDualQuaternion d;
    d.real = glm::vec4(b.q);
    d.dual = glm::vec4(glm::dvec4(0.5 * (b.q.w * t + glm::cross(t, qv)), -0.5 * glm::dot(t, qv)));
    d.scale_shear = glm::mat3(b.s);
    out.push_back(d);
  }
  return out;
}

// random_rig's vertices and gradients (the same layouts) on bones built from random parts:
// `k` distinct joints per vertex, weights sorted so that slot 0 has the largest (as rest
// preparation stores them), and joints re-drawn where a slot's quaternion is within 0.02 of
// orthogonal to slot 0's (where float and double could choose different hemispheres).
// `decomposed`: symmetric positive S and dqs from compute_bone_dual_quaternions(bones); else the
// given parts (a symmetric S that is no rotation's polar factor, signs as drawn) directly.
inline RandomDqRig random_dq_rig(std::size_t n, int k, int bone_count, uint32_t seed,
                                 double translation, bool decomposed, bool capped = false) {
  RandomDqRig dq;
  dq.rig = random_rig(n, k, std::max(bone_count, k), seed, translation, capped);
  RandomRig& rig = dq.rig;
  std::mt19937 rng(seed * 7919u + 13u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  rig.bones.clear();
  for (int b = 0; b < std::max(bone_count, k); ++b) {
    DqBoneParts p;
    p.q = random_quaternion(rng);
    p.t = glm::dvec3(glm::vec3(glm::dvec3(u(rng), u(rng), u(rng)) * translation));
    // The job takes a symmetric S (what compute_bone_dual_quaternions gives): the given parts'
    // is the symmetric part of a general shear (not a polar factor of a rotation's scale).
    const glm::dmat3 general = random_scale_shear(rng, false);
    p.s = decomposed ? random_scale_shear(rng, true)
                     : glm::dmat3(glm::mat3(0.5 * (general + glm::transpose(general))));
    dq.parts.push_back(p);
    rig.bones.push_back(to_bone(bone_matrix(p)));
  }
  PreparedMesh& mesh = rig.mesh;
  const int bones = static_cast<int>(dq.parts.size());
  for (std::size_t v = 0; v < n; ++v) {
    std::vector<int> joints;
    for (int attempt = 0; attempt < 1000; ++attempt) {
      joints.clear();
      while (static_cast<int>(joints.size()) < k) {
        const int j = static_cast<int>(rng() % bones);
        if (std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
      }
      bool clear = true;
      for (int i = 1; i < k; ++i)
        clear = clear && std::abs(glm::dot(dq.parts[joints[i]].q, dq.parts[joints[0]].q)) > 0.02;
      if (clear) break;
    }
    std::vector<std::pair<float, int>> slots;  // (weight, slot), largest weight first
    for (int i = 0; i < k; ++i) slots.push_back({mesh.weight[i * n + v], i});
    std::sort(slots.begin(), slots.end(), [](auto a, auto b) { return a.first > b.first; });
    for (int i = 0; i < k; ++i) {
      mesh.weight[i * n + v] = slots[i].first;
      mesh.joint[i * n + v] = static_cast<uint16_t>(joints[i]);
    }
  }
  dq.dqs = given_dual_quaternions(dq.parts);
  if (decomposed) compute_bone_dual_quaternions(rig.bones, dq.dqs);
  return dq;
}

// Runs `method` under dual quaternion skinning with `dqs` (the rig's unless given).
inline JobOutput run_dqs(const RandomDqRig& dq, NormalMethod method,
                         SkinningKernel kernel = SkinningKernel::kAuto,
                         const std::vector<BoneDualQuaternion>* dqs = nullptr,
                         bool tangents = false, bool cofactor = false) {
  JobOutput o;
  const RandomRig& rig = dq.rig;
  const std::size_t n = rig.n;
  o.x.resize(n), o.y.resize(n), o.z.resize(n), o.nx.resize(n), o.ny.resize(n), o.nz.resize(n);
  SkinningJob job;
  job.skinning = SkinningModel::kDualQuaternion;
  job.method = method;
  job.kernel = kernel;
  job.bones = rig.bones;
  job.bone_dqs = dqs ? *dqs : dq.dqs;
  job.SetRest(rig.mesh);
  job.out_x = o.x, job.out_y = o.y, job.out_z = o.z;
  // recomputed: the loop's positions alone (its normals come from the posed mesh).
  if (method != NormalMethod::kRecomputed) job.out_nx = o.nx, job.out_ny = o.ny, job.out_nz = o.nz;
  if (tangents) ask_tangents(job, o, n);
  if (cofactor) ask_cofactor(job, o, n);
  std::string why;
  EXPECT_TRUE(job.Validate(&why)) << why;
  EXPECT_TRUE(job.Run(&o.counters));
  return o;
}

}  // namespace skinray::job_testing

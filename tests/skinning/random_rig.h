// Random rigs for SkinningJob and literal double-precision implementations of the math in
// skinning/README.md to test it against (skinning_job_test.cpp, skinning_kernels_test.cpp).
#pragma once

#include <random>
#include <string>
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

struct JobOutput {
  std::vector<float> x, y, z, nx, ny, nz;
  SkinningCounters counters;
};

// Runs `method` on the whole rig with `kernel`, checking that the job is valid.
inline JobOutput run(const RandomRig& rig, NormalMethod method,
                     SkinningKernel kernel = SkinningKernel::kAuto) {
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
  job.out_nx = o.nx, job.out_ny = o.ny, job.out_nz = o.nz;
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

}  // namespace skinray::job_testing

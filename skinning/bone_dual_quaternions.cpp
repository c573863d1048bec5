// compute_bone_dual_quaternions (skinning_job.h): each bone matrix split into a rigid part, as a
// unit dual quaternion, and the scale/shear that is applied before it.
#include <cmath>
#include <utility>

#include <glm/gtc/quaternion.hpp>

#include "skinning/skinning_job.h"

namespace skinray {
namespace {

// Eigenvector of the largest eigenvalue of a symmetric 4x4 matrix, by cyclic Jacobi rotations
// (converges quadratically; a few sweeps reach double precision for any input).
glm::dvec4 dominant_eigenvector(double a[4][4]) {
  double v[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int sweep = 0; sweep < 32; ++sweep) {
    double off = 0.0, scale = 0.0;
    for (int p = 0; p < 4; ++p)
      for (int q = 0; q < 4; ++q) (p == q ? scale : off) += a[p][q] * a[p][q];
    if (off <= 1e-30 * scale || off == 0.0) break;
    for (int p = 0; p < 3; ++p) {
      for (int q = p + 1; q < 4; ++q) {
        if (a[p][q] == 0.0) continue;
        // The rotation in the (p, q) plane that zeroes a[p][q] (Golub & Van Loan 8.5).
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t =
            (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1.0 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 4; ++k) {  // A <- A J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq, a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 4; ++k) {  // A <- J^T A
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk, a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 4; ++k) {  // V <- V J
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq, v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (a[i][i] > a[best][best]) best = i;
  return {v[0][best], v[1][best], v[2][best], v[3][best]};
}

// The unit quaternion (x, y, z, w), w >= 0, of the rotation R closest to m (largest tr(R^T m)):
// the dominant eigenvector of Bar-Itzhack's symmetric 4x4 matrix (J. Guidance 23(6), 2000),
// which is defined for every m, singular and mirroring ones included.
glm::dquat closest_rotation(const glm::dmat3& m) {
  const auto e = [&m](int r, int c) { return m[c][r]; };
  double k[4][4] = {
      {e(0, 0) - e(1, 1) - e(2, 2), e(1, 0) + e(0, 1), e(2, 0) + e(0, 2), e(2, 1) - e(1, 2)},
      {e(1, 0) + e(0, 1), e(1, 1) - e(0, 0) - e(2, 2), e(2, 1) + e(1, 2), e(0, 2) - e(2, 0)},
      {e(2, 0) + e(0, 2), e(2, 1) + e(1, 2), e(2, 2) - e(0, 0) - e(1, 1), e(1, 0) - e(0, 1)},
      {e(2, 1) - e(1, 2), e(0, 2) - e(2, 0), e(1, 0) - e(0, 1), e(0, 0) + e(1, 1) + e(2, 2)}};
  glm::dvec4 q = dominant_eigenvector(k);
  const double length = glm::length(q);
  q = length > 0.0 ? q / length : glm::dvec4(0, 0, 0, 1);
  if (q.w < 0.0) q = -q;
  return glm::dquat(q.w, q.x, q.y, q.z);
}

}  // namespace

void compute_bone_dual_quaternions(std::span<const BoneMatrix> bones,
                                   std::span<BoneDualQuaternion> out) {
  const std::size_t count = std::min(bones.size(), out.size());
  for (std::size_t i = 0; i < count; ++i) {
    glm::dmat3 m;  // column-major: m[c][r]
    glm::dvec3 t;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m[c][r] = bones[i].row[r][c];
      t[r] = bones[i].row[r][3];
    }
    const glm::dquat q = closest_rotation(m);
    // R^T Mbar = V D Sigma V^T for Mbar = U Sigma V^T, R = U D V^T (D = diag(1, 1, +-1)):
    // symmetric, up to rounding, which is removed so that the loop can read one triangle.
    const glm::dmat3 product = glm::transpose(glm::mat3_cast(q)) * m;
    const glm::dmat3 scale_shear = 0.5 * (product + glm::transpose(product));
    // dual = (1/2) (t, 0) q: vector w t + t x q_vec, scalar -t . q_vec.
    const glm::dvec3 qv(q.x, q.y, q.z);
    const glm::dvec3 dual_v = 0.5 * (q.w * t + glm::cross(t, qv));
    out[i].real = glm::vec4(glm::dvec4(q.x, q.y, q.z, q.w));
    out[i].dual = glm::vec4(glm::dvec4(dual_v, -0.5 * glm::dot(t, qv)));
    out[i].scale_shear = glm::mat3(scale_shear);
  }
}

}  // namespace skinray

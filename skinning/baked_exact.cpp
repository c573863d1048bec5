#include "skinning/baked_exact.h"

#include <cmath>

#include "skinning/rest_preparation.h"

namespace skinray {

std::vector<glm::vec3> baked_exact_normals(const RestMesh& mesh, std::span<const BoneMatrix> bones,
                                           const std::string& what) {
  const BakedExact& baked = *mesh.baked_exact;
  const std::size_t n = mesh.positions.size(), slots = 4 * static_cast<std::size_t>(baked.sets);
  std::vector<glm::vec3> out(n, glm::vec3(0.0f));
  for (std::size_t v = 0; v < n && v < mesh.normals.size(); ++v) {
    const glm::dvec3 rest(mesh.positions[v]);
    glm::dvec3 position(0.0), moment_a(0.0), moment_b(0.0);
    glm::dmat3 blend(0.0);
    double sum_a = 0.0, sum_b = 0.0;
    for (std::size_t k = 0; k < slots; ++k) {
      const std::size_t at = v * slots + k;
      if (baked.joints[at] >= bones.size())
        throw InputError(what + ": baked joint " + std::to_string(baked.joints[at]) +
                         " at vertex " + std::to_string(v) + " is outside the skin's " +
                         std::to_string(bones.size()) + " joints");
      const BoneMatrix& m = bones[baked.joints[at]];
      glm::dmat3 bar;
      glm::dvec3 translation;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) bar[c][r] = m.row[r][c];
        translation[r] = m.row[r][3];
      }
      const glm::dvec3 p = bar * rest + translation;
      const double w = baked.weights[at], a = baked.a[at], b = baked.b[at];
      position += w * p;
      blend += w * bar;
      moment_a += a * p, moment_b += b * p;
      sum_a += a, sum_b += b;
    }
    const glm::vec3 normal = glm::normalize(mesh.normals[v]);
    const TangentFrame f = tangent_frame(normal);
    const glm::dvec3 j1 = blend * glm::dvec3(f.t1) + moment_a - sum_a * position;
    const glm::dvec3 j2 = blend * glm::dvec3(f.t2) + moment_b - sum_b * position;
    const glm::dvec3 cross = glm::cross(j1, j2);
    const double length = glm::length(cross);
    if (length > 0.0 && std::isfinite(length)) out[v] = glm::vec3(cross / length);
  }
  return out;
}

}  // namespace skinray

#include "skinning/angle_error.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skinray {

double angle_degrees(glm::dvec3 a, glm::dvec3 b) {
  return glm::degrees(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

AngleErrorStats summarize_angles(std::span<const double> angles_deg) {
  AngleErrorStats stats;
  stats.count = angles_deg.size();
  if (angles_deg.empty()) return stats;
  std::vector<double> sorted(angles_deg.begin(), angles_deg.end());
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0, sum2 = 0.0;
  std::size_t over5 = 0, over15 = 0, over30 = 0;
  for (double a : sorted) {
    sum += a;
    sum2 += a * a;
    over5 += a > 5.0;
    over15 += a > 15.0;
    over30 += a > 30.0;
  }
  const double n = static_cast<double>(sorted.size());
  stats.mean_deg = sum / n;
  stats.rms_deg = std::sqrt(sum2 / n);
  // Nearest rank: the smallest value with at least 95% of the values at or below it.
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * n));
  stats.p95_deg = sorted[std::max<std::size_t>(rank, 1) - 1];
  stats.max_deg = sorted.back();
  stats.over5 = over5 / n;
  stats.over15 = over15 / n;
  stats.over30 = over30 / n;
  return stats;
}

CharacterErrorStats character_error_stats(const PreparedCharacter& prepared,
                                          const PosedCharacter& posed,
                                          std::span<const NormalMethod> methods) {
  auto normals_of = [&](std::size_t p, NormalMethod m) -> const Vec3Soa& {
    const Vec3Soa& normals = posed.parts.at(p).normals[method_index(m)];
    if (normals.size() != prepared.parts.at(p).vertex_count)
      throw std::invalid_argument("character_error_stats: the posed character has no '" +
                                  std::string(method_name(m)) + "' normals");
    return normals;
  };
  CharacterErrorStats stats;
  for (const PreparedMesh& mesh : prepared.parts) {
    stats.vertices += mesh.vertex_count;
    if (mesh.flat_shaded) {
      stats.flat_shaded_vertices += mesh.vertex_count;
      ++stats.flat_shaded_parts;
      continue;
    }
    for (uint8_t s : mesh.smooth) stats.excluded_from_recomputed += s == 0;
  }
  for (NormalMethod m : methods) {
    std::vector<double> vs_exact, vs_recomputed;
    vs_exact.reserve(stats.vertices);
    vs_recomputed.reserve(stats.vertices);
    for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
      if (prepared.parts[p].flat_shaded) continue;
      const Vec3Soa& normals = normals_of(p, m);
      const Vec3Soa& exact = normals_of(p, NormalMethod::kExact);
      const Vec3Soa& recomputed = normals_of(p, NormalMethod::kRecomputed);
      const std::vector<uint8_t>& smooth = prepared.parts[p].smooth;
      for (std::size_t v = 0; v < normals.size(); ++v) {
        const glm::dvec3 n(normals[v]);
        vs_exact.push_back(angle_degrees(n, glm::dvec3(exact[v])));
        // Hard edges: the authored normal is not a face average, so recomputed is no reference.
        if (smooth[v]) vs_recomputed.push_back(angle_degrees(n, glm::dvec3(recomputed[v])));
      }
    }
    stats.vs_exact[method_index(m)] = summarize_angles(vs_exact);
    stats.vs_recomputed[method_index(m)] = summarize_angles(vs_recomputed);
  }
  return stats;
}

}  // namespace skinray

#include "skinning/angle_error.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "skinning/morph_targets.h"
#include "skinning/normal_map.h"
#include "skinning/texture_sampling.h"

namespace skinray {

double angle_degrees(glm::dvec3 a, glm::dvec3 b) {
  return glm::degrees(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

AngleErrorStats summarize_angles(std::span<const double> angles_deg) {
  AngleErrorStats stats;
  stats.count = angles_deg.size();
  if (angles_deg.empty()) return stats;
  double sum = 0.0, sum2 = 0.0, max = angles_deg.front();
  std::size_t over5 = 0, over15 = 0, over30 = 0, over90 = 0;
  for (double a : angles_deg) {
    sum += a;
    sum2 += a * a;
    max = std::max(max, a);
    over5 += a > 5.0;
    over15 += a > 15.0;
    over30 += a > 30.0;
    over90 += a > 90.0;
  }
  const double n = static_cast<double>(angles_deg.size());
  stats.mean_deg = sum / n;
  stats.rms_deg = std::sqrt(sum2 / n);
  // Nearest rank: the smallest value with at least q of the values at or below it. A
  // selection, not a sort: over-time statistics summarize every method at every sample.
  std::vector<double> values(angles_deg.begin(), angles_deg.end());
  const auto nearest_rank = [&values, n](double q) {
    const std::size_t rank = static_cast<std::size_t>(std::ceil(q * n));
    const auto nth =
        values.begin() + static_cast<std::ptrdiff_t>(std::max<std::size_t>(rank, 1) - 1);
    std::nth_element(values.begin(), nth, values.end());
    return *nth;
  };
  stats.p95_deg = nearest_rank(0.95);
  stats.p99_deg = nearest_rank(0.99);
  stats.max_deg = max;
  stats.over5 = over5 / n;
  stats.over15 = over15 / n;
  stats.over30 = over30 / n;
  stats.over90 = over90 / n;
  return stats;
}

VertexGroups one_group(const PreparedCharacter& prepared) {
  VertexGroups groups;
  groups.count = 1;
  for (const PreparedMesh& mesh : prepared.parts)
    groups.group_of.emplace_back(mesh.vertex_count, 0);
  return groups;
}

std::vector<std::vector<double>> grouped_angles(const PreparedCharacter& prepared,
                                                const PosedCharacter& posed, NormalMethod method,
                                                NormalMethod reference,
                                                const VertexGroups& groups) {
  auto normals_of = [&](std::size_t p, NormalMethod m) -> const Vec3Soa& {
    const Vec3Soa& normals = posed.parts.at(p).normals[method_index(m)];
    if (normals.size() != prepared.parts.at(p).vertex_count)
      throw std::invalid_argument("grouped_angles: the posed character has no '" +
                                  std::string(method_name(m)) + "' normals");
    return normals;
  };
  if (groups.group_of.size() != prepared.parts.size())
    throw std::invalid_argument("grouped_angles: groups are not parallel to the parts");
  std::vector<std::vector<double>> angles(groups.count);
  // Where the reference is not defined: hard edges for recomputed, creases and the like for
  // the limit surface (its rest data's `smooth`).
  const bool smooth_only = reference == NormalMethod::kRecomputed;
  const bool limit_only = reference == NormalMethod::kLimit;
  if (limit_only && prepared.limit_parts.size() != prepared.parts.size())
    throw std::invalid_argument("grouped_angles: the prepared character has no limit surface");
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    const PreparedMesh& mesh = prepared.parts[p];
    if (mesh.flat_shaded) continue;
    const Vec3Soa& normals = normals_of(p, method);
    const Vec3Soa& reference_normals = normals_of(p, reference);
    const std::vector<int>& group_of = groups.group_of[p];
    if (group_of.size() != mesh.vertex_count)
      throw std::invalid_argument("grouped_angles: a part's groups do not match its vertices");
    for (std::size_t v = 0; v < mesh.vertex_count; ++v) {
      if (smooth_only && !mesh.smooth[v]) continue;
      if (limit_only && !prepared.limit_parts[p].smooth[v]) continue;
      angles.at(static_cast<std::size_t>(group_of[v]))
          .push_back(angle_degrees(glm::dvec3(normals[v]), glm::dvec3(reference_normals[v])));
    }
  }
  return angles;
}

bool has_limit_normals(const PreparedCharacter& prepared, const PosedCharacter& posed) {
  return prepared.has_limit() &&
         std::any_of(posed.parts.begin(), posed.parts.end(), [](const PosedPart& part) {
           return !part.normals[method_index(NormalMethod::kLimit)].x.empty();
         });
}

CharacterErrorStats character_error_stats(const PreparedCharacter& prepared,
                                          const PosedCharacter& posed,
                                          std::span<const NormalMethod> methods) {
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
  stats.has_limit = has_limit_normals(prepared, posed);
  stats.limit = prepared.limit_report;
  const VertexGroups everything = one_group(prepared);
  for (NormalMethod m : methods) {
    const int i = method_index(m);
    stats.vs_exact[i] =
        summarize_angles(grouped_angles(prepared, posed, m, NormalMethod::kExact, everything)[0]);
    stats.vs_recomputed[i] = summarize_angles(
        grouped_angles(prepared, posed, m, NormalMethod::kRecomputed, everything)[0]);
    if (stats.has_limit)
      stats.vs_limit[i] =
          summarize_angles(grouped_angles(prepared, posed, m, NormalMethod::kLimit, everything)[0]);
  }
  std::vector<double> morph_angles;
  for (std::size_t p = 0; p < prepared.parts.size() && p < posed.part_morph_weights.size(); ++p) {
    const PreparedMesh& mesh = prepared.parts[p];
    if (mesh.flat_shaded || !morph_active(mesh.morph_targets, posed.part_morph_weights[p]))
      continue;
    stats.has_morphs = true;
    const std::vector<double> angles =
        morph_normal_errors(mesh, morph_rest(mesh, posed.part_morph_weights[p]));
    morph_angles.insert(morph_angles.end(), angles.begin(), angles.end());
  }
  if (stats.has_morphs) stats.morph_normal_error = summarize_angles(morph_angles);
  // Tangents: the parts whose exact tangents were posed (rest frame, not flat).
  const int exact = method_index(NormalMethod::kExact);
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    const std::size_t n = posed.parts[p].tangents[exact].size();
    if (n == 0) continue;
    stats.has_tangents = true;
    stats.tangent_vertices += n;
    ++stats.tangent_parts;
  }
  for (NormalMethod m : methods) {
    if (!stats.has_tangents) break;
    const int i = method_index(m);
    std::vector<double> angles;
    for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
      const Vec3Soa& reference = posed.parts[p].tangents[exact];
      const Vec3Soa& tangents = posed.parts[p].tangents[i];
      if (reference.size() == 0 || tangents.size() != reference.size()) continue;
      for (std::size_t v = 0; v < reference.size(); ++v)
        angles.push_back(angle_degrees(glm::dvec3(tangents[v]), glm::dvec3(reference[v])));
    }
    stats.tangents_vs_exact[i] = summarize_angles(angles);
  }
  // Normal-mapped normals: the parts with a decoded map and posed tangents.
  std::vector<std::vector<glm::vec3>> texels(prepared.parts.size());
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    texels[p] = vertex_normal_map_texels(prepared, p);
    if (texels[p].empty()) continue;
    if (posed.parts[p].tangents[exact].size() != texels[p].size()) {
      texels[p].clear();
      continue;
    }
    stats.has_mapped = true;
    stats.mapped_vertices += texels[p].size();
    ++stats.mapped_parts;
  }
  auto mapped_normal = [&](std::size_t p, int m, std::size_t v) {
    const PosedPart& part = posed.parts[p];
    const float w = prepared.parts[p].tangent_w[v];
    if (m == exact && part.has_exact_cofactor()) {
      const auto& [ct, cs, cn] = part.exact_cofactor;
      return cofactor_normal(texels[p][v], {ct[v], cs[v], cn[v]}, w);
    }
    return tbn_normal(texels[p][v], part.normals[m][v], part.tangents[m][v], w);
  };
  for (NormalMethod m : methods) {
    if (!stats.has_mapped) break;
    const int i = method_index(m);
    std::vector<double> angles;
    for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
      if (texels[p].empty() || posed.parts[p].tangents[i].size() != texels[p].size()) continue;
      for (std::size_t v = 0; v < texels[p].size(); ++v)
        angles.push_back(angle_degrees(glm::dvec3(mapped_normal(p, i, v)),
                                       glm::dvec3(mapped_normal(p, exact, v))));
    }
    stats.mapped_vs_exact[i] = summarize_angles(angles);
  }
  return stats;
}

}  // namespace skinray

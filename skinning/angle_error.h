// Angle between normals and its statistics, per method, against a reference method.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// atan2(|a x b|, a . b) in degrees: accurate near 0, unlike acos. Inputs need not be unit.
double angle_degrees(glm::dvec3 a, glm::dvec3 b);

struct AngleErrorStats {
  std::size_t count = 0;  // vertices included
  double mean_deg = 0, rms_deg = 0, p95_deg = 0, p99_deg = 0, max_deg = 0;
  // Share of vertices (0..1) above 5/15/30 degrees, and above 90 (flipped: facing away).
  double over5 = 0, over15 = 0, over30 = 0, over90 = 0;
};

// Statistics of the per-vertex angles; p95 and p99 by the nearest-rank method.
AngleErrorStats summarize_angles(std::span<const double> angles_deg);

// Groups of vertices whose angles are summarized together: per part (parallel to
// prepared.parts), per prepared vertex, a group index in [0, count). The whole character is one
// group; per-joint statistics use one group per joint.
struct VertexGroups {
  std::vector<std::vector<int>> group_of;
  std::size_t count = 0;
};
// Every vertex of `prepared` in group 0.
VertexGroups one_group(const PreparedCharacter& prepared);

// The per-vertex angles (degrees) of `method` against `reference`, gathered per group, under the
// rules of every statistic here: flat-shaded parts are left out (every method gives the face
// normal there), and against kRecomputed so are vertices that are not smooth (hard edges: the
// authored normal is no face average), against kLimit the vertices where the limit normal is
// not defined (limit_parts' `smooth`). `posed` must hold both methods' normals; throws
// std::invalid_argument otherwise.
std::vector<std::vector<double>> grouped_angles(const PreparedCharacter& prepared,
                                                const PosedCharacter& posed, NormalMethod method,
                                                NormalMethod reference, const VertexGroups& groups);

// True when `prepared` has a limit surface and `posed` holds its kLimit normals.
bool has_limit_normals(const PreparedCharacter& prepared, const PosedCharacter& posed);

// Per-method statistics over every part of a posed character.
struct CharacterErrorStats {
  std::size_t vertices = 0;
  std::array<AngleErrorStats, kMethodCount> vs_exact;
  std::array<AngleErrorStats, kMethodCount> vs_recomputed;
  // Vertices left out of vs_recomputed: authored normal far from the face average (hard edges).
  std::size_t excluded_from_recomputed = 0;
  // Against the posed limit surface, when `posed` holds kLimit normals (has_limit); vertices
  // where the limit normal is not defined (LimitSurfaceReport::excluded) are left out.
  bool has_limit = false;
  std::array<AngleErrorStats, kMethodCount> vs_limit;
  LimitSurfaceReport limit;  // prepared.limit_report (empty without a limit surface)
  // Vertices of flat-shaded parts, left out of both: every method gives the face normal there.
  std::size_t flat_shaded_vertices = 0;
  std::size_t flat_shaded_parts = 0;
  // When `posed` holds tangents (pose_character's `tangents`): the angle of each method's posed
  // tangent to exact's (J t), over the vertices of the parts with a rest tangent frame.
  bool has_tangents = false;
  std::size_t tangent_vertices = 0;
  std::size_t tangent_parts = 0;
  std::array<AngleErrorStats, kMethodCount> tangents_vs_exact;
  // With tangents and decoded normal maps (part_normal_map): the angle of each method's
  // normal-mapped normal to exact's, the map sampled at the vertices' texture coordinates.
  // Each method poses the texel in its own frame (tbn); exact by cof(J) m' (the default
  // transform; --normal-map-transform does not apply here).
  bool has_mapped = false;
  std::size_t mapped_vertices = 0;
  std::size_t mapped_parts = 0;
  std::array<AngleErrorStats, kMethodCount> mapped_vs_exact;
  // Where the pose's morph weights are active (non-flat parts): the angle between the morphed
  // rest normal the approximations start from and the true normal of the morphed rest surface
  // (morph_normal_errors), over the morphing vertices. How much of the error the blend shapes'
  // normal deltas bring before any skinning.
  bool has_morphs = false;
  AngleErrorStats morph_normal_error;
  // vs_exact, vs_recomputed or vs_limit.
  const std::array<AngleErrorStats, kMethodCount>& against(NormalMethod reference) const {
    if (reference == NormalMethod::kRecomputed) return vs_recomputed;
    if (reference == NormalMethod::kLimit) return vs_limit;
    return vs_exact;
  }
};

// `posed` must hold exact and recomputed normals, plus every method in `methods` (and kLimit
// for vs_limit). `vertices`
// counts every part; the per-vertex statistics leave flat-shaded parts out.
CharacterErrorStats character_error_stats(const PreparedCharacter& prepared,
                                          const PosedCharacter& posed,
                                          std::span<const NormalMethod> methods);

}  // namespace skinray

// Where on the character each method goes wrong: the angle-error statistics of each joint's
// region (the vertices whose largest weight is on that joint, skinning/joint_regions.h).
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "skinning/angle_error.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

struct JointErrorStats {
  int node = -1;             // index into Character::nodes; -1: parts with no node
  std::string name;          // joint_label(): the node's name from the file, or "node N"
  std::size_t vertices = 0;  // every prepared vertex of the region, flat-shaded ones too,
                             // so that the regions' counts sum to CharacterErrorStats::vertices
  // Indexed by method_index; filled for the methods asked for, under the inclusion rules of
  // grouped_angles() (their `count` is the vertices included).
  std::array<AngleErrorStats, kMethodCount> vs_exact, vs_recomputed;
  // Against the posed limit surface, when `posed` holds it (has_limit_normals()).
  bool has_limit = false;
  std::array<AngleErrorStats, kMethodCount> vs_limit;
};

// One entry per joint that is the dominant joint of at least one vertex, worst first: by the
// p95 of `rank_by` against exact, then by its mean, then by node index. `posed` must hold exact,
// recomputed and every method in `methods` (rank_by among them).
std::vector<JointErrorStats> joint_error_stats(const PreparedCharacter& prepared,
                                               const PosedCharacter& posed,
                                               std::span<const NormalMethod> methods,
                                               NormalMethod rank_by);

}  // namespace skinray

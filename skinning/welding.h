// Welding: which vertices of a primitive are one surface point. Separate from the rest of the
// rest preparation because it must stay fast on adversarial input (many vertices at one point).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace skinray {

// One influence of a vertex after normalization: joints ascending, weights > 0, sum 1.
struct Influence {
  uint16_t joint;
  double weight;
};

// Two influence lists are the same when they name the same joints and every weight differs by
// at most this much.
inline constexpr double kWeldWeightTolerance = 1e-6;

struct WeldResult {
  std::vector<uint32_t> group;  // vertex -> group, numbered in order of first vertex
  std::size_t group_count = 0;
};

// Welds vertices with the same position (within `epsilon`, Euclidean; 0: equal values, -0 = +0)
// and the same influences. A vertex joins the group whose first vertex matches it, looking at
// the position cells around it in a fixed order and, within a cell, at the earliest group.
// Expected time O(n): candidates are found by hashing the position cell and the joints, then
// through a trie of quantized weights, never by scanning every group at one point.
// `influences` must hold 1..kMaxInfluences entries per vertex.
WeldResult weld_vertices(const std::vector<glm::vec3>& positions,
                         const std::vector<std::vector<Influence>>& influences, float epsilon);

}  // namespace skinray

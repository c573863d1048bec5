#include "skinning/welding.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

#include "skinning/character.h"

namespace skinray {
namespace {

struct Cell {
  int64_t x, y, z;
};

// The position cell and the joint list: vertices can only weld within one such key.
struct RootKey {
  Cell cell;
  std::array<uint16_t, kMaxInfluences> joints{};
  uint8_t count = 0;
  bool operator==(const RootKey& o) const {
    return cell.x == o.cell.x && cell.y == o.cell.y && cell.z == o.cell.z && count == o.count &&
           joints == o.joints;
  }
};

uint64_t mix(uint64_t h, uint64_t v) {
  h ^= v * 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  return h;
}

struct RootKeyHash {
  std::size_t operator()(const RootKey& k) const {
    uint64_t h = mix(mix(mix(k.count, uint64_t(k.cell.x)), uint64_t(k.cell.y)), uint64_t(k.cell.z));
    for (int i = 0; i < k.count; ++i) h = mix(h, k.joints[i]);
    return static_cast<std::size_t>(h);
  }
};

struct U64Hash {
  std::size_t operator()(uint64_t v) const { return static_cast<std::size_t>(mix(0, v)); }
};

// Weight quantum of the trie: twice the tolerance, so that two weights within the tolerance
// are in the same or adjacent quanta even after rounding.
constexpr double kQuantum = 2.0 * kWeldWeightTolerance;

uint32_t quantize(double weight) {
  return static_cast<uint32_t>(std::floor(weight / kQuantum));  // weights are in (0, 1]
}

int64_t floor_cell(float value, float epsilon) {
  // In float, as cells always were; clamped so that a huge position over a tiny epsilon does
  // not overflow the conversion.
  const double q = std::floor(value / epsilon);
  return static_cast<int64_t>(std::clamp(q, -9e18, 9e18));
}

}  // namespace

WeldResult weld_vertices(const std::vector<glm::vec3>& positions,
                         const std::vector<std::vector<Influence>>& influences, float epsilon) {
  auto cell_of = [epsilon](glm::vec3 p) -> Cell {
    if (epsilon == 0.0f) {
      auto bits = [](float f) {
        f = f == 0.0f ? 0.0f : f;  // -0 welds with +0
        uint32_t u;
        std::memcpy(&u, &f, sizeof u);
        return static_cast<int64_t>(u);
      };
      return {bits(p.x), bits(p.y), bits(p.z)};
    }
    return {floor_cell(p.x, epsilon), floor_cell(p.y, epsilon), floor_cell(p.z, epsilon)};
  };
  auto same_influences = [&](std::size_t a, std::size_t b) {
    const auto &ia = influences[a], &ib = influences[b];
    if (ia.size() != ib.size()) return false;
    for (std::size_t i = 0; i < ia.size(); ++i)
      if (ia[i].joint != ib[i].joint ||
          std::abs(ia[i].weight - ib[i].weight) > kWeldWeightTolerance)
        return false;
    return true;
  };

  // A trie per root key over the quantized weights, one level per influence. Inner levels map
  // (node, quantum) to a node; the last level maps to the newest group of that leaf, and
  // `next_in_leaf` chains a leaf's groups (newest first).
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  std::unordered_map<RootKey, uint32_t, RootKeyHash> roots;
  std::unordered_map<uint64_t, uint32_t, U64Hash> children;
  uint32_t node_count = 0;
  auto edge = [](uint32_t node, uint32_t quantum) { return uint64_t(node) << 32 | quantum; };

  WeldResult result;
  result.group.resize(positions.size());
  std::vector<uint32_t> representative;  // group -> first vertex
  std::vector<uint32_t> next_in_leaf;    // group -> older group in the same leaf

  std::array<uint32_t, kMaxInfluences> quanta{};
  // Earliest group under `node` at `level` whose representative matches vertex v.
  auto earliest_match = [&](auto&& self, uint32_t node, std::size_t level, std::size_t count,
                            std::size_t v, bool exact_position) -> uint32_t {
    uint32_t best = kNone;
    const uint32_t q = quanta[level];
    for (uint32_t c = q == 0 ? 0 : q - 1; c <= q + 1; ++c) {
      const auto it = children.find(edge(node, c));
      if (it == children.end()) continue;
      if (level + 1 < count) {
        best = std::min(best, self(self, it->second, level + 1, count, v, exact_position));
        continue;
      }
      for (uint32_t g = it->second; g != kNone; g = next_in_leaf[g]) {
        const std::size_t r = representative[g];
        const bool near = exact_position || glm::length(positions[r] - positions[v]) <= epsilon;
        if (g < best && near && same_influences(r, v)) best = g;
      }
    }
    return best;
  };

  const int reach = epsilon == 0.0f ? 0 : 1;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const std::vector<Influence>& list = influences[v];
    if (list.empty() || list.size() > kMaxInfluences)
      throw std::invalid_argument("weld_vertices: a vertex has " + std::to_string(list.size()) +
                                  " influences");
    RootKey key;
    key.count = static_cast<uint8_t>(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      key.joints[i] = list[i].joint;
      quanta[i] = quantize(list[i].weight);
    }
    const Cell c = cell_of(positions[v]);
    uint32_t found = kNone;
    for (int dx = -reach; dx <= reach && found == kNone; ++dx)
      for (int dy = -reach; dy <= reach && found == kNone; ++dy)
        for (int dz = -reach; dz <= reach && found == kNone; ++dz) {
          key.cell = {c.x + dx, c.y + dy, c.z + dz};
          const auto root = roots.find(key);
          if (root != roots.end())
            found = earliest_match(earliest_match, root->second, 0, list.size(), v, reach == 0);
        }
    if (found == kNone) {
      found = static_cast<uint32_t>(representative.size());
      representative.push_back(static_cast<uint32_t>(v));
      next_in_leaf.push_back(kNone);
      key.cell = c;
      const auto [root, new_root] = roots.try_emplace(key, node_count);
      if (new_root) ++node_count;
      uint32_t node = root->second;
      for (std::size_t level = 0; level + 1 < list.size(); ++level) {
        const auto [it, added] = children.try_emplace(edge(node, quanta[level]), node_count);
        if (added) ++node_count;
        node = it->second;
      }
      const auto [leaf, added] = children.try_emplace(edge(node, quanta[list.size() - 1]), found);
      if (!added) next_in_leaf[found] = std::exchange(leaf->second, found);
    }
    result.group[v] = found;
  }
  result.group_count = representative.size();
  return result;
}

}  // namespace skinray

// Welding: the same groups as the literal pairwise scan it replaced, and near-linear cost when
// many vertices share one position (issue 3: 150,000 took over a minute).
#include "skinning/welding.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "skinning/rest_preparation.h"
#include "tests/skinning/bounded_cost.h"

namespace skinray {
namespace {

// The former weld(), literally: every vertex compares itself with the representative of every
// group in its position cell and the neighbouring ones, in creation order.
WeldResult slow_reference_weld(const std::vector<glm::vec3>& positions,
                               const std::vector<std::vector<Influence>>& infl, float epsilon) {
  auto same_influences = [&](std::size_t a, std::size_t b) {
    const auto &ia = infl[a], &ib = infl[b];
    if (ia.size() != ib.size()) return false;
    for (std::size_t i = 0; i < ia.size(); ++i)
      if (ia[i].joint != ib[i].joint || std::abs(ia[i].weight - ib[i].weight) > 1e-6) return false;
    return true;
  };
  auto cell = [&](glm::vec3 p) {
    if (epsilon == 0.0f)
      return glm::dvec3(p.x == 0.0f ? 0.0f : p.x, p.y == 0.0f ? 0.0f : p.y,
                        p.z == 0.0f ? 0.0f : p.z);
    return glm::dvec3(glm::floor(p / epsilon));
  };
  WeldResult result;
  result.group.resize(positions.size());
  std::vector<std::size_t> representative;
  const int reach = epsilon == 0.0f ? 0 : 1;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const glm::dvec3 c = cell(positions[v]);
    std::size_t found = SIZE_MAX;
    for (int dx = -reach; dx <= reach && found == SIZE_MAX; ++dx)
      for (int dy = -reach; dy <= reach && found == SIZE_MAX; ++dy)
        for (int dz = -reach; dz <= reach && found == SIZE_MAX; ++dz)
          for (std::size_t g = 0; g < representative.size(); ++g) {
            const std::size_t r = representative[g];
            if (cell(positions[r]) != c + glm::dvec3(dx, dy, dz)) continue;
            const bool near =
                epsilon == 0.0f || glm::length(positions[r] - positions[v]) <= epsilon;
            if (near && same_influences(r, v)) {
              found = g;
              break;
            }
          }
    if (found == SIZE_MAX) {
      found = representative.size();
      representative.push_back(v);
    }
    result.group[v] = static_cast<uint32_t>(found);
  }
  result.group_count = representative.size();
  return result;
}

// Few distinct points and weights, with offsets around the tolerance and the epsilon so that
// the order-dependent cases (a vertex near two groups) occur too.
struct RandomVertices {
  std::vector<glm::vec3> positions;
  std::vector<std::vector<Influence>> influences;
};
RandomVertices random_vertices(unsigned seed, std::size_t count, float spread) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> point(0, 5), joints(1, 3), joint(0, 4), choice(0, 6);
  const double offsets[] = {0.0, 0.0, 0.0, 4e-7, -9e-7, 1.4e-6, 2.5e-6};
  const float position_offsets[] = {0.0f, 0.0f, 0.0f, 0.3f, -0.7f, 1.2f, -0.0f};
  RandomVertices out;
  for (std::size_t v = 0; v < count; ++v) {
    const int p = point(rng);
    glm::vec3 position(float(p % 2), float(p / 2 % 2), float(p / 4));
    position.x += spread * position_offsets[choice(rng)];
    position.y += spread * position_offsets[choice(rng)];
    out.positions.push_back(position);
    std::vector<Influence> list;
    const int n = joints(rng);
    for (int k = 0; k < n; ++k) list.push_back({uint16_t(2 * k + (joint(rng) > 3)), 0.0});
    double sum = 0.0;
    for (int k = 0; k + 1 < n; ++k) {
      list[k].weight = (k + 1) * 0.5 / n + offsets[choice(rng)];
      sum += list[k].weight;
    }
    list[n - 1].weight = 1.0 - sum;
    out.influences.push_back(list);
  }
  return out;
}

TEST(Welding, SameGroupsAsTheLiteralPairwiseScan) {
  for (unsigned seed = 1; seed <= 20; ++seed)
    for (float epsilon : {0.0f, 0.05f, 0.5f}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " epsilon " + std::to_string(epsilon));
      const RandomVertices r = random_vertices(seed, 300, epsilon == 0.0f ? 0.0f : epsilon);
      const WeldResult expected = slow_reference_weld(r.positions, r.influences, epsilon);
      const WeldResult actual = weld_vertices(r.positions, r.influences, epsilon);
      EXPECT_EQ(actual.group_count, expected.group_count);
      EXPECT_EQ(actual.group, expected.group);
      EXPECT_GT(expected.group_count, 10u);
      EXPECT_LT(expected.group_count, 290u);
    }
}

TEST(Welding, NegativeZeroWeldsWithPositiveZero) {
  const WeldResult r =
      weld_vertices({{0.0f, -0.0f, 1.0f}, {-0.0f, 0.0f, 1.0f}}, {{{0, 1.0}}, {{0, 1.0}}}, 0.0f);
  EXPECT_EQ(r.group_count, 1u);
}

// 150,000 vertices at one point, each with its own weights (and every tenth a copy of the one
// before): the pairwise scan took over a minute.
TEST(Welding, CoincidentVerticesWithDistinctWeightsCostNearLinearTime) {
  constexpr std::size_t kCount = 150000;
  RestMesh mesh;
  mesh.influences_per_vertex = 2;
  for (std::size_t v = 0; v < kCount; ++v) {
    const std::size_t id = v % 10 == 9 ? v - 1 : v;
    const float w = 0.1f + 0.8f * float(id) / float(kCount);
    mesh.positions.push_back({1.0f, 2.0f, 3.0f});
    mesh.joints.insert(mesh.joints.end(), {0, 1});
    mesh.weights.insert(mesh.weights.end(), {w, 1.0f - w});
  }
  for (uint32_t v = 0; v + 2 < kCount; v += 3) mesh.triangles.push_back({v, v + 1, v + 2});
  PreparedMesh prepared;
  const double seconds =
      testing::seconds_of([&] { prepared = prepare_rest_mesh(mesh, {}, "pile"); });
  EXPECT_EQ(prepared.weld_group_count, kCount - kCount / 10);
  EXPECT_EQ(prepared.weld_group[9], prepared.weld_group[8]);
  EXPECT_NE(prepared.weld_group[8], prepared.weld_group[7]);
  EXPECT_EQ(prepared.report.degenerate_triangles, mesh.triangles.size());
  EXPECT_LT(seconds, testing::kBoundSeconds);
  EXPECT_LT(testing::peak_resident_bytes(), testing::kBoundBytes);
}

}  // namespace
}  // namespace skinray

// Rest preparation: welding, rest normals, tangent frames, weight gradients, extended lists,
// the cap, weight normalization and bad input (skinning/README.md, "Rest normals and weight
// gradients").
#include "skinning/rest_preparation.h"

#include <random>

#include <gtest/gtest.h>

#include "tests/skinning/test_rigs.h"

namespace skinray {
namespace {

using testing::grid_mesh;

glm::dvec3 gradient_of(const PreparedMesh& m, std::size_t v, int k) {
  const TangentFrame f = tangent_frame(glm::vec3(m.nx[v], m.ny[v], m.nz[v]));
  const glm::vec2 g = slot_gradient(m, k, v);
  return double(g.x) * glm::dvec3(f.t1) + double(g.y) * glm::dvec3(f.t2);
}

// Slot of `joint` at vertex v, or -1.
int slot_of(const PreparedMesh& m, std::size_t v, uint16_t joint) {
  for (int k = 0; k < m.influence_count; ++k) {
    const std::size_t s = k * m.vertex_count + v;
    if (m.joint[s] == joint && (m.weight[s] > 0 || slot_gradient(m, k, v) != glm::vec2(0.0f)))
      return k;
  }
  return -1;
}

TEST(TangentFrame, RightHandedOrthonormalForAnyNormal) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  std::vector<glm::vec3> normals = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, 1e-7f, -1}, {0, -1, 0}};
  for (int i = 0; i < 1000; ++i)
    normals.push_back(glm::normalize(glm::vec3(g(rng), g(rng), g(rng))));
  for (glm::vec3 n : normals) {
    n = glm::normalize(n);
    const TangentFrame f = tangent_frame(n);
    EXPECT_NEAR(glm::length(f.t1), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(f.t2), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(f.t1, f.t2), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(f.t1, n), 0.0f, 1e-5f);
    EXPECT_LT(glm::length(glm::cross(f.t1, f.t2) - n), 1e-5f);  // t1 x t2 = n, not -n
  }
}

// A linear weight field on a tilted plane: every face gradient, hence every vertex gradient
// (boundary included), is exactly the field's gradient 0.3 u - 0.2 v.
TEST(RestPreparation, LinearWeightFieldHasExactGradient) {
  const glm::dvec3 u = glm::normalize(glm::dvec3(1, 2, 0.5));
  const glm::dvec3 v = glm::normalize(glm::cross(glm::dvec3(0.3, -1, 2), u));
  const RestMesh mesh = grid_mesh(6, -1, 1, -1, 1, {0.5, -2, 3}, u, v, 2, [](double s, double t) {
    const double w1 = 0.5 + 0.3 * s - 0.2 * t;
    return std::vector<double>{1 - w1, w1};
  });
  const PreparedMesh m = prepare_rest_mesh(mesh, {}, "plane");
  const glm::dvec3 expected = 0.3 * u - 0.2 * v;
  const glm::dvec3 normal = glm::cross(u, v);
  ASSERT_EQ(m.influence_count, 2);
  for (std::size_t i = 0; i < m.vertex_count; ++i) {
    EXPECT_LT(glm::length(glm::dvec3(m.nx[i], m.ny[i], m.nz[i]) - normal), 1e-5);
    const int k1 = slot_of(m, i, 1), k0 = slot_of(m, i, 0);
    ASSERT_GE(k1, 0);
    ASSERT_GE(k0, 0);
    EXPECT_LT(glm::length(gradient_of(m, i, k1) - expected), 2e-5) << "vertex " << i;
    EXPECT_LT(glm::length(gradient_of(m, i, k0) + expected), 2e-5) << "vertex " << i;
  }
  EXPECT_TRUE(m.report.normals_computed);
  EXPECT_EQ(m.report.degenerate_triangles, 0u);
  EXPECT_EQ(m.report.isolated_vertices, 0u);
}

// A non-indexed copy (one vertex per triangle corner) welds back to the indexed surface and
// every copy gets the indexed vertex's normal and gradients.
TEST(RestPreparation, WeldsCornerCopiesToTheIndexedSurface) {
  const RestMesh indexed =
      grid_mesh(4, 0, 1, 0, 2, {0, 0, 0}, {1, 0, 0}, {0, 0.8, 0.6}, 2, [](double s, double t) {
        const double w1 = 0.5 + 0.4 * std::sin(2 * s + t);
        return std::vector<double>{1 - w1, w1};
      });
  RestMesh corners;
  corners.influences_per_vertex = 2;
  std::vector<uint32_t> origin;
  for (const glm::uvec3& t : indexed.triangles) {
    glm::uvec3 tri;
    for (int c = 0; c < 3; ++c) {
      tri[c] = static_cast<unsigned>(corners.positions.size());
      corners.positions.push_back(indexed.positions[t[c]]);
      for (int k = 0; k < 2; ++k) {
        corners.joints.push_back(indexed.joints[2 * t[c] + k]);
        corners.weights.push_back(indexed.weights[2 * t[c] + k]);
      }
      origin.push_back(t[c]);
    }
    corners.triangles.push_back(tri);
  }
  const PreparedMesh a = prepare_rest_mesh(indexed, {}, "indexed");
  const PreparedMesh b = prepare_rest_mesh(corners, {}, "corners");
  EXPECT_EQ(b.weld_group_count, indexed.positions.size());
  EXPECT_EQ(b.report.welded_groups, indexed.positions.size());
  EXPECT_EQ(b.report.input_vertices, corners.positions.size());
  for (std::size_t i = 0; i < b.vertex_count; ++i) {
    const std::size_t o = origin[i];
    EXPECT_NEAR(b.nx[i], a.nx[o], 1e-6f);
    EXPECT_NEAR(b.ny[i], a.ny[o], 1e-6f);
    EXPECT_NEAR(b.nz[i], a.nz[o], 1e-6f);
    for (uint16_t j = 0; j < 2; ++j) {
      const int ka = slot_of(a, o, j), kb = slot_of(b, i, j);
      ASSERT_GE(ka, 0);
      ASSERT_GE(kb, 0);
      EXPECT_LT(glm::length(gradient_of(a, o, ka) - gradient_of(b, i, kb)), 1e-5);
    }
  }
  // Same position but different weights: not welded.
  RestMesh two = corners;
  two.weights[0] = 0.123f, two.weights[1] = 0.877f;
  EXPECT_EQ(prepare_rest_mesh(two, {}, "two").weld_group_count, indexed.positions.size() + 1);
}

// A fan: the centre belongs to bone 0 only, each of 6 rim vertices to its own bone. The
// centre's extended list holds bone 0 (weight 1) and six zero-weight bones whose gradients
// sum with bone 0's to zero; a cap of 4 drops the three smallest and reports them.
TEST(RestPreparation, ExtendedListAndCapReportDroppedGradients) {
  RestMesh fan;
  fan.influences_per_vertex = 1;
  fan.positions.push_back({0, 0, 0});
  fan.joints.push_back(0), fan.weights.push_back(1);
  for (int i = 0; i < 6; ++i) {
    const double phi = i * std::numbers::pi / 3, r = 1.0 + 0.15 * i;
    fan.positions.push_back(glm::vec3(glm::dvec3(r * std::cos(phi), r * std::sin(phi), 0)));
    fan.joints.push_back(static_cast<uint16_t>(i + 1)), fan.weights.push_back(1);
  }
  for (unsigned i = 0; i < 6; ++i) fan.triangles.push_back({0, 1 + i, 1 + (i + 1) % 6});

  const PreparedMesh full = prepare_rest_mesh(fan, {}, "fan");
  ASSERT_EQ(full.influence_count, 7);
  glm::dvec3 sum(0.0);
  std::vector<double> zero_weight_magnitudes;
  for (int k = 0; k < 7; ++k) {
    const std::size_t s = k * full.vertex_count;
    sum += gradient_of(full, 0, k);
    if (k == 0) {
      EXPECT_EQ(full.joint[s], 0);
      EXPECT_FLOAT_EQ(full.weight[s], 1.0f);
    } else {
      EXPECT_EQ(full.weight[s], 0.0f);
      zero_weight_magnitudes.push_back(glm::length(gradient_of(full, 0, k)));
      EXPECT_GT(zero_weight_magnitudes.back(), 0.1);
    }
  }
  EXPECT_LT(glm::length(sum), 1e-5);  // sum_i g_i = 0 for a complete list
  EXPECT_EQ(full.report.capped_vertices, 0u);
  // No list capped: the last slot's gradient is implied, and equals the one computed.
  EXPECT_TRUE(full.implied_last_gradient);
  EXPECT_EQ(full.grad_t1.size(), 6 * full.vertex_count);
  EXPECT_EQ(full.grad_t2.size(), 6 * full.vertex_count);
  EXPECT_GT(glm::length(gradient_of(full, 0, 6)), 0.1);

  PrepareOptions capped_options;
  capped_options.max_influences = 4;
  const PreparedMesh capped = prepare_rest_mesh(fan, capped_options, "fan");
  std::sort(zero_weight_magnitudes.begin(), zero_weight_magnitudes.end());
  EXPECT_EQ(capped.influence_count, 4);
  EXPECT_EQ(capped.report.capped_vertices, 1u);  // rim vertices have exactly 4 entries
  EXPECT_FALSE(capped.implied_last_gradient);    // the hub's gradients do not sum to zero
  EXPECT_EQ(capped.grad_t1.size(), 4 * capped.vertex_count);
  EXPECT_NEAR(capped.report.dropped_gradient_sum,
              zero_weight_magnitudes[0] + zero_weight_magnitudes[1] + zero_weight_magnitudes[2],
              1e-5);
  EXPECT_NEAR(capped.report.dropped_gradient_max, zero_weight_magnitudes[2], 1e-5);
  for (int k = 1; k < 4; ++k)
    EXPECT_GE(glm::length(gradient_of(capped, 0, k)), zero_weight_magnitudes[3] - 1e-5);
}

TEST(RestPreparation, NormalizesWeights) {
  RestMesh mesh =
      grid_mesh(3, 0, 1, 0, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, [](double s, double) {
        return std::vector<double>{1 - s, s};
      });
  RestMesh scaled = mesh;
  for (float& w : scaled.weights) w *= 1.004f;
  const PreparedMesh a = prepare_rest_mesh(mesh, {}, "a");
  const PreparedMesh b = prepare_rest_mesh(scaled, {}, "b");
  EXPECT_EQ(b.report.renormalized_weights, b.vertex_count);
  ASSERT_EQ(a.weight.size(), b.weight.size());
  for (std::size_t v = 0; v < b.vertex_count; ++v) {
    float sum = 0;
    for (int k = 0; k < b.influence_count; ++k) sum += b.weight[k * b.vertex_count + v];
    EXPECT_NEAR(sum, 1.0f, 1e-6f);
  }
  for (std::size_t s = 0; s < a.weight.size(); ++s) {
    EXPECT_NEAR(a.weight[s], b.weight[s], 1e-6f);
    const int k = static_cast<int>(s / a.vertex_count);
    const std::size_t v = s % a.vertex_count;
    EXPECT_NEAR(slot_gradient(a, k, v).x, slot_gradient(b, k, v).x, 1e-5f);
    EXPECT_NEAR(slot_gradient(a, k, v).y, slot_gradient(b, k, v).y, 1e-5f);
  }
}

// A zero-area triangle contributes nothing; an isolated vertex keeps g = 0 and is counted.
TEST(RestPreparation, DegenerateTriangleAndIsolatedVertex) {
  RestMesh mesh =
      grid_mesh(2, 0, 1, 0, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, [](double s, double) {
        return std::vector<double>{1 - s, s};
      });
  const PreparedMesh clean = prepare_rest_mesh(mesh, {}, "clean");
  mesh.triangles.push_back({0, 1, 2});  // collinear: zero area
  mesh.triangles.push_back({4, 4, 5});  // repeated corner
  mesh.positions.push_back({5, 5, 5});  // isolated
  mesh.joints.push_back(0), mesh.joints.push_back(1);
  mesh.weights.push_back(0.5f), mesh.weights.push_back(0.5f);
  const PreparedMesh m = prepare_rest_mesh(mesh, {}, "dirty");
  EXPECT_EQ(m.report.degenerate_triangles, 2u);
  EXPECT_EQ(m.report.isolated_vertices, 1u);
  const std::size_t iso = m.vertex_count - 1;
  EXPECT_EQ(m.smooth[iso], 0);
  for (int k = 0; k < m.influence_count; ++k) EXPECT_EQ(slot_gradient(m, k, iso), glm::vec2(0.0f));
  EXPECT_EQ(m.nz[iso], 1.0f);                             // no face, no file normal: (0, 0, 1)
  for (std::size_t v = 0; v < clean.vertex_count; ++v) {  // the rest is unchanged
    EXPECT_EQ(m.nz[v], clean.nz[v]);
    for (int k = 0; k < 2; ++k)
      EXPECT_NEAR(slot_gradient(m, k, v).x, slot_gradient(clean, k, v).x, 1e-6f);
  }
}

// Authored normals are kept; one tilted 45 degrees is a hard-edge vertex (not smooth).
TEST(RestPreparation, AuthoredNormalsAndHardEdges) {
  RestMesh mesh =
      grid_mesh(2, 0, 1, 0, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, [](double s, double) {
        return std::vector<double>{1 - s, s};
      });
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 0, 2));  // normalized on load
  mesh.normals[4] = glm::vec3(1, 0, 1);
  const PreparedMesh m = prepare_rest_mesh(mesh, {}, "authored");
  EXPECT_FALSE(m.report.normals_computed);
  EXPECT_EQ(m.report.hard_edge_vertices, 1u);
  EXPECT_EQ(m.smooth[4], 0);
  EXPECT_EQ(m.smooth[0], 1);
  EXPECT_NEAR(m.nx[4], std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(m.nz[0], 1.0f, 1e-6f);
}

TEST(RestPreparation, RigidMeshHasOneSlot) {
  RestMesh mesh = grid_mesh(2, 0, 1, 0, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0,
                            [](double, double) { return std::vector<double>{}; });
  const PreparedMesh m = prepare_rest_mesh(mesh, {}, "rigid");
  ASSERT_EQ(m.influence_count, 1);
  for (std::size_t v = 0; v < m.vertex_count; ++v) {
    EXPECT_EQ(m.joint[v], 0);
    EXPECT_EQ(m.weight[v], 1.0f);
    EXPECT_EQ(slot_gradient(m, 0, v), glm::vec2(0.0f));
  }
}

TEST(RestPreparation, BadInputThrowsInputErrorNamingTheSource) {
  const RestMesh good =
      grid_mesh(2, 0, 1, 0, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, [](double s, double) {
        return std::vector<double>{1 - s, s};
      });
  auto expect_error = [](const RestMesh& mesh, const std::string& fragment) {
    try {
      prepare_rest_mesh(mesh, {}, "model.glb: mesh 'arm'");
      ADD_FAILURE() << "no error for " << fragment;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("model.glb: mesh 'arm'"), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  RestMesh m = good;
  m.triangles[1][2] = 99;
  expect_error(m, "uses vertex 99");
  m = good;
  m.positions[3].y = std::nanf("");
  expect_error(m, "non-finite position");
  m = good;
  m.normals.assign(m.positions.size(), glm::vec3(0, 0, 1));
  m.normals[2].x = INFINITY;
  expect_error(m, "non-finite normal");
  m = good;
  m.weights[5] = -0.5f;
  expect_error(m, "invalid weight");
  m = good;
  m.weights[6] = std::nanf("");
  expect_error(m, "invalid weight");
  m = good;
  m.weights[2] = m.weights[3] = 0.0f;
  expect_error(m, "all zero");
  m = good;
  m.weights.pop_back();
  expect_error(m, "joints/weights");
}

}  // namespace
}  // namespace skinray

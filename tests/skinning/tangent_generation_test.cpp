// The MikkTSpace generator against the reference code's output on the same floats
// (tests/reference/mikktspace_tangents.js makes the JSON), and the vertex splitting that gives
// each vertex one frame.
#include "skinning/tangent_generation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tests/reference/mikktspace_reference.h"

namespace skinray {
namespace {

using test::expect_reference_tangents;
using test::reference_meshes;
using test::ReferenceMesh;
using test::rest_mesh;

TEST(MikkTSpace, MatchesTheReferenceCodeOnUnindexedAndIndexedTriangles) {
  const auto meshes = reference_meshes();
  ASSERT_EQ(meshes.size(), 5u);
  for (const ReferenceMesh& reference : meshes)
    for (bool indexed : {false, true}) {
      const RestMesh mesh = rest_mesh(reference, indexed);
      const CornerTangents tangents =
          mikktspace_corner_tangents({mesh.positions, mesh.normals, mesh.uvs, mesh.triangles});
      expect_reference_tangents(reference, tangents.corners, indexed ? "indexed" : "unindexed");
    }
}

TEST(MikkTSpace, CountsTheCornersLeftWithTheDefaultFrame) {
  for (const ReferenceMesh& reference : reference_meshes()) {
    const RestMesh mesh = rest_mesh(reference, true);
    const CornerTangents tangents =
        mikktspace_corner_tangents({mesh.positions, mesh.normals, mesh.uvs, mesh.triangles});
    // The reference leaves exactly (1, 0, 0, +1) at those corners, a frame no computed corner
    // of these meshes has: 20 at the sphere's poles (triangles with two corners at the pole,
    // or with no area), 6 in the degenerate set (collinear UVs, one UV for all three corners).
    const std::size_t expected = static_cast<std::size_t>(
        std::count(reference.tangents.begin(), reference.tangents.end(), glm::vec4(1, 0, 0, 1)));
    EXPECT_EQ(tangents.default_corners, expected) << reference.name;
    EXPECT_EQ(expected, reference.name == "uv_sphere"    ? 20u
                        : reference.name == "degenerate" ? 6u
                                                         : 0u)
        << reference.name;
  }
}

TEST(MikkTSpace, UnitTangentsOrthogonalToTheNormalWhereTheUvsArePlanar) {
  // A flat sheet with u along x and v = 1 - y (the image's top row at y = 1): t = +x, and the
  // bitangent w (n x t) = w (+y) must point up the image, towards decreasing v: w = +1.
  RestMesh mesh;
  mesh.positions = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  mesh.normals.assign(4, glm::vec3(0, 0, 1));
  mesh.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  const CornerTangents tangents =
      mikktspace_corner_tangents({mesh.positions, mesh.normals, mesh.uvs, mesh.triangles});
  for (const glm::vec4& t : tangents.corners) {
    EXPECT_NEAR(t.x, 1.0f, 1e-6f);
    EXPECT_NEAR(t.y, 0.0f, 1e-6f);
    EXPECT_NEAR(t.z, 0.0f, 1e-6f);
    EXPECT_EQ(t.w, 1.0f);
  }
}

TEST(GenerateTangents, SplitsTheVerticesWhereMirroredUvsMeet) {
  const auto meshes = reference_meshes();
  const auto sheet = std::find_if(meshes.begin(), meshes.end(), [](const ReferenceMesh& m) {
    return m.name == "mirrored_sheet";
  });
  ASSERT_NE(sheet, meshes.end());
  RestMesh mesh = rest_mesh(*sheet, true);
  const std::size_t vertices = mesh.positions.size();
  mesh.influences_per_vertex = 1;
  mesh.joints.assign(vertices, 0);
  for (std::size_t v = 0; v < vertices; ++v) mesh.joints[v] = static_cast<uint16_t>(v % 3);
  mesh.weights.assign(vertices, 1.0f);
  const TangentGenerationReport report = generate_tangents(&mesh);
  // The mirror line x = 0 has 5 vertices, each shared by both handednesses.
  EXPECT_EQ(report.split_vertices, 5u);
  EXPECT_EQ(report.default_corners, 0u);
  ASSERT_EQ(mesh.positions.size(), vertices + 5);
  ASSERT_EQ(mesh.tangents.size(), mesh.positions.size());
  ASSERT_EQ(mesh.joints.size(), mesh.positions.size());
  EXPECT_EQ(mesh.tangent_source, RestMesh::TangentSource::kGenerated);
  // Every corner now reads the reference's frame through its vertex, and the copies carry
  // their vertex's attributes.
  std::vector<glm::vec4> corners;
  for (const glm::uvec3& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) corners.push_back(mesh.tangents[t[k]]);
  expect_reference_tangents(*sheet, corners, "per vertex");
  for (std::size_t c = 0; c < corners.size(); ++c) {
    const uint32_t v = mesh.triangles[c / 3][c % 3];
    EXPECT_EQ(mesh.positions[v], sheet->positions[c]);
    EXPECT_EQ(mesh.uvs[v], sheet->uvs[c]);
  }
  for (std::size_t copy = vertices; copy < mesh.positions.size(); ++copy) {
    const auto original =
        std::find(mesh.positions.begin(), mesh.positions.begin() + vertices, mesh.positions[copy]);
    ASSERT_NE(original, mesh.positions.begin() + vertices);
    EXPECT_EQ(mesh.joints[copy], mesh.joints[original - mesh.positions.begin()]);
    EXPECT_NE(mesh.tangents[copy].w, mesh.tangents[original - mesh.positions.begin()].w);
  }
}

TEST(MikkTSpace, AHugeFanTakesLinearTime) {
  // 200000 triangles around one vertex: the reference's subgroup search would cost 4e10 steps.
  RestMesh mesh;
  const int n = 200000;
  mesh.positions.push_back({0, 0, 0});
  mesh.uvs.push_back({0.5f, 0.5f});
  for (int i = 0; i <= n; ++i) {
    const float a = 6.2831853f * static_cast<float>(i) / n;
    mesh.positions.push_back({std::cos(a), std::sin(a), 0});
    mesh.uvs.push_back({0.5f + 0.5f * std::cos(a), 0.5f - 0.5f * std::sin(a)});
  }
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 0, 1));
  for (int i = 0; i < n; ++i)
    mesh.triangles.emplace_back(0, static_cast<uint32_t>(i + 1), static_cast<uint32_t>(i + 2));
  const CornerTangents tangents =
      mikktspace_corner_tangents({mesh.positions, mesh.normals, mesh.uvs, mesh.triangles});
  ASSERT_EQ(tangents.corners.size(), 3u * n);
  // The fan is planar with u along x: every tangent is +x.
  for (const glm::vec4& t : tangents.corners) ASSERT_NEAR(t.x, 1.0f, 1e-5f);
}

TEST(MikkTSpace, ManyTrianglesOnOneEdgeTakeLinearTime) {
  // 100000 triangles on the edge (0, 1), all wound the same way: none has an opposite edge, and
  // pairing them by scanning (as the reference does) would take 5e9 steps. Alternate ones are
  // reversed in a second fan so that half of them pair.
  RestMesh mesh;
  const int n = 100000;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}};
  mesh.uvs = {{0, 0}, {1, 0}};
  for (int i = 0; i < n; ++i) {
    const float a = 3.0f * static_cast<float>(i) / n;
    mesh.positions.push_back({0.5f, std::cos(a), std::sin(a)});
    mesh.uvs.push_back({0.5f, 1.0f + a});
    const uint32_t apex = static_cast<uint32_t>(i + 2);
    mesh.triangles.push_back(i % 4 == 3 ? glm::uvec3(1, 0, apex) : glm::uvec3(0, 1, apex));
  }
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 0, 1));
  const CornerTangents tangents =
      mikktspace_corner_tangents({mesh.positions, mesh.normals, mesh.uvs, mesh.triangles});
  ASSERT_EQ(tangents.corners.size(), 3u * n);
  // Unit, or zero where (as in the reference) the corner angles in the plane of the given normal
  // vanish: the triangles standing on edge to it, near the fan's middle.
  std::size_t zero = 0;
  for (const glm::vec4& t : tangents.corners) {
    const float length = glm::length(glm::vec3(t));
    ASSERT_TRUE(std::abs(length - 1.0f) < 1e-4f || length == 0.0f) << length;
    zero += length == 0.0f;
  }
  EXPECT_LT(zero, 100u);
}

}  // namespace
}  // namespace skinray

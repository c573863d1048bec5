// glTF 2.0: a primitive without NORMAL is flat shaded. Prepared unwelded, every method's posed
// normal is the posed face normal, statistics leave it out; --smooth-missing-normals (the
// option) and procedural parts keep welded smooth normals.
#include <algorithm>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "skinning/angle_error.h"
#include "skinning/posing.h"
#include "tests/skinning/test_rigs.h"

namespace skinray {
namespace {

using testing::cylinder_mesh;
using testing::pose_all;

// A sleeve bent 100 degrees at x = 1, as a file's primitive (source_mesh 0) without normals:
// indexed, so that every vertex is shared by several triangles.
Character bent_sleeve_from_a_file() {
  Character c;
  c.source = "generated sleeve";
  c.nodes.resize(3);
  c.nodes[0].name = "upper";
  c.nodes[1].name = "lower";
  c.nodes[1].parent = 0;
  c.nodes[1].rest.translation = {1, 0, 0};
  c.nodes[1].rest.rotation = glm::angleAxis(glm::radians(100.0), glm::dvec3(0, 0, 1));
  c.nodes[2].name = "mesh";
  Skin skin;
  skin.joints = {0, 1};
  skin.inverse_bind = {glm::dmat4(1.0), glm::translate(glm::dmat4(1.0), {-1, 0, 0})};
  c.skins.push_back(skin);
  Part part;
  part.name = "sleeve";
  part.node = 2;
  part.skin = 0;
  part.mesh = cylinder_mesh(16, 12, 2.0, 0.3, 0.6);
  part.source_mesh = 0;
  part.source_primitive = 0;
  c.parts.push_back(part);
  return c;
}

glm::dvec3 face_normal(const Vec3Soa& p, glm::uvec3 t) {
  return glm::normalize(glm::cross(glm::dvec3(p[t[1]]) - glm::dvec3(p[t[0]]),
                                   glm::dvec3(p[t[2]]) - glm::dvec3(p[t[0]])));
}

TEST(FlatShading, EveryMethodGivesThePosedFaceNormal) {
  const Character c = bent_sleeve_from_a_file();
  const RestMesh& input = c.parts[0].mesh;
  ASSERT_TRUE(flat_shaded(c.parts[0], {}));
  const auto rig = pose_all(c);
  const PreparedMesh& mesh = rig.prepared.parts[0];
  EXPECT_TRUE(mesh.flat_shaded);
  EXPECT_TRUE(mesh.report.flat_shaded);
  EXPECT_EQ(rig.prepared.flat_shaded_parts(), 1u);
  ASSERT_EQ(mesh.vertex_count, 3 * input.triangles.size());
  EXPECT_EQ(rig.prepared.flat_shaded_vertices(), mesh.vertex_count);
  EXPECT_EQ(mesh.weld_group_count, mesh.vertex_count);
  EXPECT_EQ(mesh.report.input_vertices, input.positions.size());
  ASSERT_EQ(mesh.source_vertex.size(), mesh.vertex_count);

  // The input's vertices keep their indices; each further use of one is a copy after them.
  for (std::size_t v = 0; v < input.positions.size(); ++v) EXPECT_EQ(mesh.source_vertex[v], v);
  std::vector<int> uses(mesh.vertex_count, 0);
  // Positions of each corner are those of its source vertex in the smooth (welded) posing.
  PrepareOptions smooth;
  smooth.smooth_missing_normals = true;
  const auto welded = pose_all(c, smooth);
  const Vec3Soa& positions = rig.posed.parts[0].positions;
  for (std::size_t t = 0; t < input.triangles.size(); ++t) {
    const glm::uvec3 corners = mesh.triangles[t];
    const glm::dvec3 expected = face_normal(positions, corners);
    for (int k = 0; k < 3; ++k) {
      ++uses[corners[k]];
      EXPECT_EQ(mesh.source_vertex[corners[k]], input.triangles[t][k]);
      EXPECT_LT(glm::length(glm::dvec3(positions[corners[k]]) -
                            glm::dvec3(welded.posed.parts[0].positions[input.triangles[t][k]])),
                1e-6);
      for (NormalMethod m : kLinearBlendMethods)
        EXPECT_LT(glm::length(testing::normal_at(rig.posed, m, corners[k]) - expected), 1e-5)
            << method_name(m) << " triangle " << t;
    }
  }
  EXPECT_EQ(std::count(uses.begin(), uses.end(), 1), std::ptrdiff_t(mesh.vertex_count));
  for (std::size_t f : rig.posed.fallback_vertices) EXPECT_EQ(f, 0u);

  // Under dual quaternion skinning too, every method's normal is the DQS-posed face normal.
  const PosedCharacter dqs =
      pose_character(rig.prepared, sample_frame_pose(c, -1, 0.0, SkinningModel::kDualQuaternion),
                     kDualQuaternionMethods);
  for (std::size_t t = 0; t < input.triangles.size(); ++t) {
    const glm::uvec3 corners = mesh.triangles[t];
    const glm::dvec3 expected = face_normal(dqs.parts[0].positions, corners);
    for (int k = 0; k < 3; ++k)
      for (NormalMethod m : kDualQuaternionMethods)
        EXPECT_LT(glm::length(testing::normal_at(dqs, m, corners[k]) - expected), 1e-5)
            << method_name(m) << " triangle " << t;
  }
}

TEST(FlatShading, StatisticsLeaveFlatPartsOutAndSayHowMany) {
  Character c = bent_sleeve_from_a_file();
  Part smooth_part = c.parts[0];
  smooth_part.source_mesh = -1;  // procedural: smooth by design
  c.parts.push_back(smooth_part);
  const auto rig = pose_all(c);
  EXPECT_FALSE(rig.prepared.parts[1].flat_shaded);
  const CharacterErrorStats stats =
      character_error_stats(rig.prepared, rig.posed, kLinearBlendMethods);
  const std::size_t flat = 3 * c.parts[0].mesh.triangles.size();
  const std::size_t smooth = c.parts[1].mesh.positions.size();
  EXPECT_EQ(stats.vertices, flat + smooth);
  EXPECT_EQ(stats.flat_shaded_vertices, flat);
  EXPECT_EQ(stats.flat_shaded_parts, 1u);
  EXPECT_EQ(stats.excluded_from_recomputed, 0u);
  for (NormalMethod m : kLinearBlendMethods) {
    EXPECT_EQ(stats.vs_exact[method_index(m)].count, smooth);
    EXPECT_EQ(stats.vs_recomputed[method_index(m)].count, smooth);
  }
  // The smooth copy still separates the methods (it is the bent sleeve).
  EXPECT_GT(stats.vs_exact[method_index(NormalMethod::kEq2)].mean_deg, 1.0);
}

TEST(FlatShading, SmoothMissingNormalsWeldsAsProceduralPartsDo) {
  const Character file = bent_sleeve_from_a_file();
  Character procedural = file;
  procedural.parts[0].source_mesh = -1;
  PrepareOptions smooth;
  smooth.smooth_missing_normals = true;
  EXPECT_FALSE(flat_shaded(file.parts[0], smooth));
  EXPECT_FALSE(flat_shaded(procedural.parts[0], {}));
  const auto a = pose_all(file, smooth), b = pose_all(procedural);
  const PreparedMesh& mesh = a.prepared.parts[0];
  EXPECT_FALSE(mesh.flat_shaded);
  EXPECT_TRUE(mesh.source_vertex.empty());
  EXPECT_EQ(mesh.vertex_count, file.parts[0].mesh.positions.size());
  EXPECT_EQ(mesh.weld_group_count, b.prepared.parts[0].weld_group_count);
  for (NormalMethod m : kLinearBlendMethods)
    for (std::size_t v = 0; v < mesh.vertex_count; ++v)
      EXPECT_EQ(testing::normal_at(a.posed, m, v), testing::normal_at(b.posed, m, v));
}

// The command line unwelds the Character itself (texture coordinates and mesh export index
// its vertices); preparing it then keeps that layout and gives the same normals.
TEST(FlatShading, UnweldingTheCharacterFirstGivesTheSamePreparedMesh) {
  const Character c = bent_sleeve_from_a_file();
  Character unwelded = c;
  unweld_flat_shaded_parts(unwelded, {});
  ASSERT_EQ(unwelded.parts[0].mesh.positions.size(), 3 * c.parts[0].mesh.triangles.size());
  const auto a = pose_all(c), b = pose_all(unwelded);
  EXPECT_TRUE(b.prepared.parts[0].flat_shaded);
  EXPECT_TRUE(b.prepared.parts[0].source_vertex.empty());
  ASSERT_EQ(b.prepared.parts[0].vertex_count, a.prepared.parts[0].vertex_count);
  for (NormalMethod m : kLinearBlendMethods)
    for (std::size_t v = 0; v < a.prepared.parts[0].vertex_count; ++v)
      EXPECT_EQ(testing::normal_at(a.posed, m, v), testing::normal_at(b.posed, m, v));
  Character smooth = c;
  PrepareOptions options;
  options.smooth_missing_normals = true;
  unweld_flat_shaded_parts(smooth, options);
  EXPECT_EQ(smooth.parts[0].mesh.positions.size(), c.parts[0].mesh.positions.size());
}

}  // namespace
}  // namespace skinray

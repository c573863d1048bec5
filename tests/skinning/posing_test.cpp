// The whole-character path: prepare_character, sample_frame_pose, pose_character.
#include "skinning/posing.h"

#include <gtest/gtest.h>

#include "skinning/angle_error.h"
#include "tests/skinning/test_rigs.h"

namespace skinray {
namespace {

using testing::cylinder_mesh;
using testing::matrix_rig;
using testing::normal_at;
using testing::pose_all;
using testing::rotation;

// An elbow: root -> upper -> lower, the lower bone bent 100 degrees about z at x = 1 in the
// rest pose, bound in the straight pose (inverse binds of the unbent chain).
Character elbow(glm::dvec3 root_translation) {
  Character c;
  c.name = "elbow";
  c.source = "generated elbow";
  Node root, upper, lower, mesh_node;
  root.name = "root";
  root.rest.translation = root_translation;
  upper.name = "upper";
  upper.parent = 0;
  lower.name = "lower";
  lower.parent = 1;
  lower.rest.translation = {1, 0, 0};
  lower.rest.rotation = glm::angleAxis(glm::radians(100.0), glm::dvec3(0, 0, 1));
  mesh_node.name = "mesh";
  mesh_node.parent = 0;
  c.nodes = {root, upper, lower, mesh_node};
  Skin skin;
  skin.name = "arm";
  skin.joints = {1, 2};
  skin.inverse_bind = {glm::dmat4(1.0), glm::translate(glm::dmat4(1.0), {-1, 0, 0})};
  c.skins.push_back(skin);
  Part part;
  part.name = "sleeve";
  part.node = 3;
  part.skin = 0;
  part.mesh = cylinder_mesh(48, 48, 2.0, 0.3, 0.6);
  c.parts.push_back(part);
  return c;
}

// Issue test 5: moving the whole rig 1e4 units away changes exact normals by < 1e-3 rad (the
// pose is relative to a frame origin near the character), and moves positions by the offset.
TEST(Posing, TranslationInvariance) {
  const glm::dvec3 offset(1e4, -1e4, 1e4);
  const Character near = elbow({0, 0, 0}), far = elbow(offset);
  const auto a = pose_all(near), b = pose_all(far);
  double worst_exact = 0;
  for (std::size_t v = 0; v < near.parts[0].mesh.positions.size(); ++v) {
    worst_exact = std::max(
        worst_exact, glm::radians(angle_degrees(normal_at(a.posed, NormalMethod::kExact, v),
                                                normal_at(b.posed, NormalMethod::kExact, v))));
    // Relative to each pose's origin the poses are the same to the float precision of the arm's
    // size (not of 1e4); in the world they are `offset` apart.
    const glm::dvec3 pa(a.posed.parts[0].positions[v]), pb(b.posed.parts[0].positions[v]);
    EXPECT_LT(glm::length(pb - pa), 1e-5);
    EXPECT_LT(glm::length(b.posed.world_position(0, v) - a.posed.world_position(0, v) - offset),
              1e-5);
  }
  EXPECT_LT(worst_exact, 1e-3);
  EXPECT_NEAR(b.pose.origin.x, a.pose.origin.x + offset.x, 1e-9);
  EXPECT_EQ(b.posed.origin, b.pose.origin);
  EXPECT_NEAR(b.posed.world_bounds().lo.y, a.posed.world_bounds().lo.y + offset.y, 2e-3);
}

// The bent elbow: the exact method is far closer to recomputed normals than eq2/eq3, and the
// pose put the lower bone where its node says (the tip of the sleeve at x = 2 goes to
// (1 + cos 100, sin 100)).
TEST(Posing, ElbowPoseAndMethodsOrdering) {
  const Character c = elbow({0, 0, 0});
  const auto rig = pose_all(c);
  const std::size_t last_ring = c.parts[0].mesh.positions.size() - 48;
  glm::dvec3 centre(0.0);
  for (std::size_t v = last_ring; v < last_ring + 48; ++v)
    centre += rig.posed.world_position(0, v) / 48.0;
  const double a = glm::radians(100.0);
  EXPECT_LT(glm::length(centre - glm::dvec3(1 + std::cos(a), std::sin(a), 0)), 1e-5);

  const CharacterErrorStats stats =
      character_error_stats(rig.prepared, rig.posed, kLinearBlendMethods);
  EXPECT_EQ(stats.vertices, c.parts[0].mesh.positions.size());
  EXPECT_EQ(stats.excluded_from_recomputed, 0u);
  const auto& exact = stats.vs_recomputed[method_index(NormalMethod::kExact)];
  const auto& eq2 = stats.vs_recomputed[method_index(NormalMethod::kEq2)];
  const auto& eq3 = stats.vs_recomputed[method_index(NormalMethod::kEq3)];
  EXPECT_LT(exact.mean_deg * 3, eq2.mean_deg);
  EXPECT_LT(exact.mean_deg * 3, eq3.mean_deg);
  EXPECT_GT(eq2.max_deg, 10.0);
  EXPECT_EQ(stats.vs_exact[method_index(NormalMethod::kExact)].max_deg, 0.0);
  for (std::size_t f : rig.posed.fallback_vertices) EXPECT_EQ(f, 0u);
}

// Issue test 7 (end to end): weights summing to 1.004 pose exactly like normalized ones; a
// zero-area triangle and an isolated vertex still give finite normals for every method.
TEST(Posing, UnnormalizedWeightsDegenerateTriangleIsolatedVertex) {
  const std::vector<glm::dmat4> bones = {rotation(20, {0, 1, 0}),
                                         glm::translate(glm::dmat4(1.0), {1, 0, 0}) *
                                             rotation(80, {0, 0, 1}) *
                                             glm::translate(glm::dmat4(1.0), {-1, 0, 0})};
  RestMesh mesh = cylinder_mesh(24, 12, 2.0, 0.4, 0.8);
  RestMesh heavy = mesh;
  for (float& w : heavy.weights) w *= 1.004f;
  const auto a = pose_all(matrix_rig(mesh, bones)), b = pose_all(matrix_rig(heavy, bones));
  for (NormalMethod m : kLinearBlendMethods)
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
      EXPECT_LT(angle_degrees(normal_at(a.posed, m, v), normal_at(b.posed, m, v)), 1e-3)
          << method_name(m);

  mesh.triangles.push_back({0, 0, 1});  // zero area
  mesh.positions.push_back({7, 7, 7});  // isolated
  mesh.joints.push_back(0), mesh.joints.push_back(1);
  mesh.weights.push_back(0.3f), mesh.weights.push_back(0.7f);
  const auto c = pose_all(matrix_rig(mesh, bones));
  EXPECT_EQ(c.prepared.parts[0].report.degenerate_triangles, 1u);
  EXPECT_EQ(c.prepared.parts[0].report.isolated_vertices, 1u);
  for (NormalMethod m : kLinearBlendMethods)
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      const glm::dvec3 n = normal_at(c.posed, m, v);
      ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
      EXPECT_NEAR(glm::length(n), 1.0, 1e-5);
    }
  // The isolated vertex has no posed face: recomputed falls back (counted) to its rest normal.
  EXPECT_EQ(c.posed.fallback_vertices[method_index(NormalMethod::kRecomputed)], 1u);
  const CharacterErrorStats stats = character_error_stats(c.prepared, c.posed, kLinearBlendMethods);
  EXPECT_EQ(stats.excluded_from_recomputed, 1u);
  EXPECT_EQ(stats.vs_recomputed[0].count, mesh.positions.size() - 1);
}

// A rigid part is placed by its node's world matrix; joints in it are ignored.
TEST(Posing, RigidPartFollowsItsNode) {
  Character c = elbow({0, 0, 0});
  Part hat;
  hat.name = "hat";
  hat.node = 2;  // the lower bone's node
  hat.mesh = cylinder_mesh(8, 2, 0.5, 0.1, 0.1);
  hat.mesh.influences_per_vertex = 0;
  hat.mesh.joints.clear(), hat.mesh.weights.clear();
  c.parts.push_back(hat);
  const auto rig = pose_all(c);
  const glm::dmat4 world = glm::translate(glm::dmat4(1.0), {1, 0, 0}) *
                           glm::dmat4(glm::angleAxis(glm::radians(100.0), glm::dvec3(0, 0, 1)));
  for (std::size_t v = 0; v < hat.mesh.positions.size(); ++v) {
    const glm::dvec3 expected =
        glm::dvec3(world * glm::dvec4(glm::dvec3(hat.mesh.positions[v]), 1));
    EXPECT_LT(glm::length(rig.posed.world_position(1, v) - expected), 1e-5);
    for (NormalMethod m : kLinearBlendMethods)
      EXPECT_LT(angle_degrees(normal_at(rig.posed, m, v, 1),
                              normal_at(rig.posed, NormalMethod::kExact, v, 1)),
                1e-3);
  }
  // Under dual quaternion skinning a rigid part (one bone, weight 1) is placed the same way,
  // and every DQS method gives the rigidly moved normal.
  const PosedCharacter dqs =
      pose_character(rig.prepared, sample_frame_pose(c, -1, 0.0, SkinningModel::kDualQuaternion),
                     kDualQuaternionMethods);
  for (std::size_t v = 0; v < hat.mesh.positions.size(); ++v) {
    EXPECT_LT(glm::length(glm::dvec3(dqs.parts[1].positions[v]) -
                          glm::dvec3(rig.posed.parts[1].positions[v])),
              1e-5);
    for (NormalMethod m : kDualQuaternionMethods)
      EXPECT_LT(
          angle_degrees(normal_at(dqs, m, v, 1), normal_at(rig.posed, NormalMethod::kExact, v, 1)),
          1e-3)
          << method_name(m);
  }
}

TEST(Posing, BadCharactersThrowInputError) {
  Character c = elbow({0, 0, 0});
  c.parts[0].mesh.joints[10] = 5;  // the skin has 2 joints
  try {
    prepare_character(c);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("generated elbow"), std::string::npos) << what;
    EXPECT_NE(what.find("sleeve"), std::string::npos) << what;
    EXPECT_NE(what.find("joint index 5"), std::string::npos) << what;
  }
  c = elbow({0, 0, 0});
  c.parts[0].mesh.positions[3].x = NAN;
  EXPECT_THROW(prepare_character(c), InputError);
  c = elbow({0, 0, 0});
  c.skins[0].inverse_bind[1][0][0] = INFINITY;
  EXPECT_THROW(sample_frame_pose(c, -1, 0.0), InputError);
}

}  // namespace
}  // namespace skinray

// A vertex belongs to the joint with its largest weight, named by the joint's node.
#include <gtest/gtest.h>

#include "skinning/joint_regions.h"

namespace skinray {
namespace {

// Nodes 0..3; the skin's palette is nodes {3, 1}; one skinned triangle and one rigid triangle
// on node 2.
Character two_triangles() {
  Character c;
  c.nodes.resize(4);
  c.nodes[1].name = "elbow";
  c.nodes[3].name = "shoulder";
  c.skins.push_back(Skin{"", {3, 1}, {glm::dmat4(1.0), glm::dmat4(1.0)}});
  Part skinned;
  skinned.node = 0;
  skinned.skin = 0;
  skinned.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  skinned.mesh.triangles = {{0, 1, 2}};
  skinned.mesh.influences_per_vertex = 2;
  skinned.mesh.joints = {0, 1, 0, 1, 1, 0};
  skinned.mesh.weights = {0.7f, 0.3f, 0.2f, 0.8f, 0.1f, 0.9f};
  Part rigid = skinned;
  rigid.node = 2;
  rigid.skin = -1;
  rigid.mesh.influences_per_vertex = 0;
  rigid.mesh.joints.clear();
  rigid.mesh.weights.clear();
  c.parts = {skinned, rigid};
  return c;
}

TEST(JointRegions, EachVertexGoesToItsLargestWeightsJointNode) {
  const Character character = two_triangles();
  const PreparedCharacter prepared = prepare_character(character);
  const std::vector<std::vector<int>> nodes = dominant_joint_nodes(prepared);
  ASSERT_EQ(nodes.size(), 2u);
  // Weights 0.7 on palette 0 (node 3), 0.8 on palette 1 (node 1), 0.9 on palette 0 (node 3).
  EXPECT_EQ(nodes[0], (std::vector<int>{3, 1, 3}));
  EXPECT_EQ(nodes[1], (std::vector<int>{2, 2, 2}));
}

TEST(JointRegions, LabelsAreNodeNamesOrNumbers) {
  const Character character = two_triangles();
  EXPECT_EQ(joint_label(character, 3), "shoulder");
  EXPECT_EQ(joint_label(character, 2), "node 2");
  EXPECT_EQ(joint_label(character, -1), "(none)");
  EXPECT_EQ(joint_label(character, 9), "(none)");
}

}  // namespace
}  // namespace skinray

// Per-joint errors on a chain whose joints bend by known angles: the region of the joint that
// bends most is worst, and the regions are the rings the weights give to each joint.
#include "skinning/joint_error_stats.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "tests/skinning/test_rigs.h"

namespace skinray {
namespace {

using testing::chain_mesh;
using testing::matrix_rig;
using testing::rotation;

constexpr int kAround = 16;
constexpr double kSpacing = 0.025, kFirstJoint = 0.5, kSecondJoint = 2.5;
// 20 rings before the first joint, 80 between, 10 after.
constexpr int kRings = 110;

glm::dmat4 bend_about(double degrees, double x) {
  const glm::dvec3 pivot(x, 0.0, 0.0);
  return glm::translate(glm::dmat4(1.0), pivot) * rotation(degrees, {0, 0, 1}) *
         glm::translate(glm::dmat4(1.0), -pivot);
}

// The first joint bends 10 degrees, the second 90 more; bones 0, 1, 2 are nodes 0, 1, 2.
Character bent_chain() {
  const glm::dmat4 first = bend_about(10.0, kFirstJoint);
  const glm::dmat4 second = first * bend_about(90.0, kSecondJoint);
  return matrix_rig(chain_mesh(kAround, kRings, kSpacing, 0.2, kFirstJoint, kSecondJoint, 0.05),
                    {glm::dmat4(1.0), first, second});
}

TEST(JointErrorStats, TheJointThatBendsMostIsWorstAndRegionsFollowTheWeights) {
  const Character chain = bent_chain();
  const testing::PosedRig rig = testing::pose_all(chain);
  const std::vector<JointErrorStats> joints =
      joint_error_stats(rig.prepared, rig.posed, kLinearBlendMethods, NormalMethod::kEq2);
  ASSERT_EQ(joints.size(), 3u);
  std::string ranking;
  for (const JointErrorStats& joint : joints)
    ranking += joint.name + " eq2 p95 " +
               std::to_string(joint.vs_exact[method_index(NormalMethod::kEq2)].p95_deg) + "; ";
  SCOPED_TRACE(ranking);
  // Worst first: the 90-degree joint, then the others by eq2 p95.
  EXPECT_EQ(joints[0].node, 2);
  EXPECT_EQ(joints[0].name, "bone2");
  const int eq2 = method_index(NormalMethod::kEq2);
  EXPECT_GT(joints[0].vs_exact[eq2].p95_deg, 3.0 * joints[1].vs_exact[eq2].p95_deg);
  EXPECT_GE(joints[1].vs_exact[eq2].p95_deg, joints[2].vs_exact[eq2].p95_deg);
  // Region sizes: 20, 80 and 10 rings.
  std::size_t by_node[3] = {};
  for (const JointErrorStats& joint : joints) by_node[joint.node] = joint.vertices;
  EXPECT_EQ(by_node[0], 20u * kAround);
  EXPECT_EQ(by_node[1], 80u * kAround);
  EXPECT_EQ(by_node[2], 10u * kAround);
  std::size_t total = 0;
  for (const JointErrorStats& joint : joints) {
    total += joint.vertices;
    // Nothing is flat shaded or a hard edge here: every vertex is in every statistic.
    EXPECT_EQ(joint.vs_exact[eq2].count, joint.vertices);
    EXPECT_EQ(joint.vs_recomputed[eq2].count, joint.vertices);
    EXPECT_EQ(joint.vs_exact[method_index(NormalMethod::kExact)].max_deg, 0.0);
  }
  EXPECT_EQ(total, rig.prepared.parts[0].vertex_count);
  EXPECT_EQ(total, std::size_t{kRings} * kAround);
}

TEST(JointErrorStats, EachRegionHoldsTheAnglesOfItsOwnVertices) {
  const Character chain = bent_chain();
  const testing::PosedRig rig = testing::pose_all(chain);
  const std::vector<JointErrorStats> joints =
      joint_error_stats(rig.prepared, rig.posed, kLinearBlendMethods, NormalMethod::kBlended);
  // Oracle: the angles of the rings of each region, computed here vertex by vertex.
  for (const JointErrorStats& joint : joints) {
    const int first_ring = joint.node == 0 ? 0 : joint.node == 1 ? 20 : 100;
    std::vector<double> eq2;
    for (std::size_t v = first_ring * kAround; v < first_ring * kAround + joint.vertices; ++v)
      eq2.push_back(angle_degrees(testing::normal_at(rig.posed, NormalMethod::kEq2, v),
                                  testing::normal_at(rig.posed, NormalMethod::kExact, v)));
    const AngleErrorStats expected = summarize_angles(eq2);
    const AngleErrorStats& got = joint.vs_exact[method_index(NormalMethod::kEq2)];
    EXPECT_DOUBLE_EQ(got.p95_deg, expected.p95_deg) << joint.name;
    EXPECT_DOUBLE_EQ(got.max_deg, expected.max_deg) << joint.name;
    EXPECT_NEAR(got.mean_deg, expected.mean_deg, 1e-12) << joint.name;
  }
  // Ranked by blended: worst first by its p95.
  for (std::size_t j = 1; j < joints.size(); ++j)
    EXPECT_GE(joints[j - 1].vs_exact[method_index(NormalMethod::kBlended)].p95_deg,
              joints[j].vs_exact[method_index(NormalMethod::kBlended)].p95_deg);
}

}  // namespace
}  // namespace skinray

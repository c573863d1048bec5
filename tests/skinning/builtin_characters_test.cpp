// The built-in characters: closed-form tessellation counts, a closed outward-facing capsule,
// weights that sum to one, and animations that reach the advertised bend, twist and scale.
#include "scenes/builtin_characters.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "skinning/animation.h"

namespace skinray {
namespace {

// The shape the built-ins share (scenes/builtin_characters.cpp): radius 0.25, two bones of
// length 1 along +y, centred on the origin, the elbow at y = 0.
constexpr double kRadius = 0.25;
constexpr double kHalfLength = 1.0;

// Segments around n, 2n rings along the cylinder, c = max(1, (n + 2) / 4) segments along each
// quarter-circle cap, one vertex at each pole:
//   vertices = n (2n + 2c - 1) + 2,  triangles = 2n (2n + 2c - 1)  (so V - E + F = 2).
std::size_t expected_vertices(int n) {
  const int c = std::max(1, (n + 2) / 4);
  return std::size_t(n) * (2 * n + 2 * c - 1) + 2;
}
std::size_t expected_triangles(int n) {
  const int c = std::max(1, (n + 2) / 4);
  return 2 * std::size_t(n) * (2 * n + 2 * c - 1);
}

TEST(BuiltinCharacters, ClosedFormCounts) {
  // The formula at the two levels the issue names, written out.
  EXPECT_EQ(expected_vertices(16), 626u);
  EXPECT_EQ(expected_triangles(16), 1248u);
  EXPECT_EQ(expected_vertices(128), 40834u);
  EXPECT_EQ(expected_triangles(128), 81664u);
  for (const std::string& name : builtin_character_names())
    for (int n : {16, 17, 128}) {
      SCOPED_TRACE(name + " at " + std::to_string(n));
      const Character character = make_builtin_character(name, n);
      ASSERT_EQ(character.parts.size(), 1u);
      const RestMesh& mesh = character.parts[0].mesh;
      EXPECT_EQ(mesh.positions.size(), expected_vertices(n));
      EXPECT_EQ(mesh.triangles.size(), expected_triangles(n));
      EXPECT_TRUE(mesh.normals.empty()) << "rest normals are computed by preparation";
    }
}

TEST(BuiltinCharacters, ClosedOutwardFacingCapsule) {
  for (const std::string& name : builtin_character_names())
    for (int n : {16, 128}) {
      SCOPED_TRACE(name + " at " + std::to_string(n));
      const Character character = make_builtin_character(name, n);
      const RestMesh& mesh = character.parts[0].mesh;
      // Watertight and consistently oriented: every directed edge once, its reverse once.
      std::map<std::pair<uint32_t, uint32_t>, int> edges;
      double volume = 0.0;
      std::size_t inward = 0, degenerate = 0;
      for (const glm::uvec3& t : mesh.triangles) {
        for (int k = 0; k < 3; ++k) {
          ASSERT_LT(t[k], mesh.positions.size());
          ++edges[{t[k], t[(k + 1) % 3]}];
        }
        const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
        const glm::dvec3 cross = glm::cross(b - a, c - a);
        volume += glm::dot(a, glm::cross(b, c)) / 6.0;
        if (glm::length(cross) < 1e-12) ++degenerate;
        // Outward: away from the nearest point of the axis segment.
        const glm::dvec3 centroid = (a + b + c) / 3.0;
        const glm::dvec3 axis_point(0.0, std::clamp(centroid.y, -kHalfLength, kHalfLength), 0.0);
        if (glm::dot(cross, centroid - axis_point) <= 0.0) ++inward;
      }
      for (const auto& [edge, count] : edges) {
        ASSERT_EQ(count, 1) << "edge " << edge.first << "-" << edge.second;
        ASSERT_EQ(edges.count({edge.second, edge.first}), 1u)
            << "open edge " << edge.first << "-" << edge.second;
      }
      EXPECT_EQ(inward, 0u);
      EXPECT_EQ(degenerate, 0u);
      // Every vertex on the capsule surface, finite.
      for (const glm::vec3& p : mesh.positions) {
        ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
        const glm::dvec3 q(p);
        const glm::dvec3 axis_point(0.0, std::clamp(q.y, -kHalfLength, kHalfLength), 0.0);
        EXPECT_NEAR(glm::length(q - axis_point), kRadius, 1e-6);
      }
      // The inscribed polyhedron's volume approaches pi r^2 L + 4/3 pi r^3 from below.
      const double pi = std::numbers::pi;
      const double capsule =
          pi * kRadius * kRadius * 2.0 * kHalfLength + 4.0 / 3.0 * pi * kRadius * kRadius * kRadius;
      EXPECT_LT(volume, capsule);
      EXPECT_GT(volume, capsule * (n >= 128 ? 0.999 : 0.96));  // ~(2 pi / n)^2 / 6 short
    }
}

TEST(BuiltinCharacters, WeightsSumToOneAndBlendSmoothlyAcrossTheElbow) {
  for (const std::string& name : builtin_character_names()) {
    SCOPED_TRACE(name);
    const Character character = make_builtin_character(name, 32);
    const RestMesh& mesh = character.parts[0].mesh;
    ASSERT_EQ(mesh.influences_per_vertex, 2);
    ASSERT_EQ(mesh.weights.size(), 2 * mesh.positions.size());
    ASSERT_EQ(mesh.joints.size(), 2 * mesh.positions.size());
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      const float w0 = mesh.weights[2 * v], w1 = mesh.weights[2 * v + 1];
      EXPECT_EQ(mesh.joints[2 * v], 0);
      EXPECT_EQ(mesh.joints[2 * v + 1], 1);
      EXPECT_NEAR(w0 + w1, 1.0f, 1e-6f);
      EXPECT_GE(w1, 0.0f);
      EXPECT_LE(w1, 1.0f);
      const float y = mesh.positions[v].y;
      // Smootherstep over [-r, r] around the elbow: rigid outside, 1/2 at the elbow, and the
      // closed form 6x^5 - 15x^4 + 10x^3 in between.
      const double x = std::clamp((y + kRadius) / (2.0 * kRadius), 0.0, 1.0);
      EXPECT_NEAR(w1, x * x * x * (x * (6 * x - 15) + 10), 1e-6) << "y = " << y;
      if (std::abs(y) < 1e-7) {
        EXPECT_NEAR(w1, 0.5f, 1e-6f);
      }
    }
  }
}

TEST(BuiltinCharacters, InverseBindMatricesAreTheInverseRestPose) {
  for (const std::string& name : builtin_character_names()) {
    SCOPED_TRACE(name);
    const Character character = make_builtin_character(name, 16);
    ASSERT_EQ(character.skins.size(), 1u);
    const Skin& skin = character.skins[0];
    ASSERT_EQ(skin.joints.size(), 2u);
    ASSERT_EQ(skin.inverse_bind.size(), 2u);
    EXPECT_EQ(character.parts[0].skin, 0);
    ASSERT_GE(character.parts[0].material, 0);
    const std::vector<glm::dmat4> world =
        world_matrices(character, sample_local_transforms(character, -1, 0.0));
    for (std::size_t j = 0; j < 2; ++j) {
      const glm::dmat4 bone = world[skin.joints[j]] * skin.inverse_bind[j];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(bone[c][r], c == r ? 1.0 : 0.0, 1e-12);
    }
    // The elbow joint sits at the elbow of the mesh (y = 0), not at the origin of its parent.
    const glm::dvec4 elbow = world[skin.joints[1]] * glm::dvec4(0, 0, 0, 1);
    EXPECT_NEAR(glm::length(glm::dvec3(elbow)), 0.0, 1e-12);
  }
}

struct PoseAtShowcase {
  glm::dmat4 upper, lower;  // world matrices of the two joints
  double time;
};

PoseAtShowcase pose_at_showcase(const Character& character) {
  EXPECT_TRUE(character.showcase_time.has_value());
  const double time = character.showcase_time.value_or(0.0);
  const std::vector<glm::dmat4> world =
      world_matrices(character, sample_local_transforms(character, 0, time));
  return {world[character.skins[0].joints[0]], world[character.skins[0].joints[1]], time};
}

double angle_deg(glm::dvec3 a, glm::dvec3 b) {
  return glm::degrees(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

TEST(BuiltinCharacters, ArmBendsTo120DegreesAtTheShowcaseTime) {
  const Character arm = make_builtin_character("arm", 16);
  ASSERT_EQ(arm.animations.size(), 1u);
  EXPECT_EQ(arm.animations[0].name, "bend");
  EXPECT_EQ(arm.animations[0].start_time(), 0.0);
  EXPECT_EQ(arm.animations[0].end_time(), 2.0);
  const PoseAtShowcase pose = pose_at_showcase(arm);
  EXPECT_NEAR(pose.time, 1.0, 1e-9);
  // Angle between the bone axes (+y of each joint).
  EXPECT_NEAR(angle_deg(glm::dvec3(pose.upper[1]), glm::dvec3(pose.lower[1])), 120.0, 0.01);
  // Straight at the start and the end.
  for (double t : {0.0, 2.0}) {
    const std::vector<glm::dmat4> world = world_matrices(arm, sample_local_transforms(arm, 0, t));
    EXPECT_NEAR(angle_deg(glm::dvec3(world[1][1]), glm::dvec3(world[2][1])), 0.0, 1e-6);
  }
}

TEST(BuiltinCharacters, TwistTurns150DegreesAboutTheAxis) {
  const Character twist = make_builtin_character("twist", 16);
  const PoseAtShowcase pose = pose_at_showcase(twist);
  EXPECT_NEAR(pose.time, 1.0, 1e-9);
  // The axes stay parallel; the forearm's x axis turns 150 degrees about them.
  EXPECT_NEAR(angle_deg(glm::dvec3(pose.upper[1]), glm::dvec3(pose.lower[1])), 0.0, 1e-6);
  EXPECT_NEAR(angle_deg(glm::dvec3(pose.upper[0]), glm::dvec3(pose.lower[0])), 150.0, 0.01);
}

TEST(BuiltinCharacters, ScaleFlattensTheForearmNonUniformly) {
  const Character scale = make_builtin_character("scale", 16);
  const PoseAtShowcase pose = pose_at_showcase(scale);
  EXPECT_NEAR(pose.time, 1.0, 1e-9);
  EXPECT_NEAR(glm::length(glm::dvec3(pose.lower[0])), 1.8, 1e-6);
  EXPECT_NEAR(glm::length(glm::dvec3(pose.lower[1])), 1.0, 1e-6);
  EXPECT_NEAR(glm::length(glm::dvec3(pose.lower[2])), 0.5, 1e-6);
  EXPECT_NEAR(angle_deg(glm::dvec3(pose.upper[1]), glm::dvec3(pose.lower[1])), 45.0, 0.01);
}

TEST(BuiltinCharacters, BadNameOrResolutionIsAnInputErrorListingTheNames) {
  for (auto make :
       {+[] { make_builtin_character("leg", 32); }, +[] { make_builtin_character("arm", 2); },
        +[] { make_builtin_character("arm", 1025); }}) {
    try {
      make();
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("arm, twist, scale"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(builtin_character_names(), (std::vector<std::string>{"arm", "twist", "scale"}));
}

}  // namespace
}  // namespace skinray

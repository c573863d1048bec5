// The built-in characters: closed-form tessellation counts, a closed outward-facing capsule,
// weights that sum to one, and animations that reach the advertised bend, twist and scale; the
// figures' joints, bends and what a front view sees of them; the rigid skin's equal normals.
#include "scenes/builtin_characters.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "skinning/angle_error.h"
#include "skinning/animation.h"
#include "skinning/joint_regions.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

// The shape the built-ins share (scenes/builtin_characters.cpp): radius 0.25, two bones of
// length 1 along +y, centred on the origin, the elbow at y = 0.
constexpr double kRadius = 0.25;
constexpr double kHalfLength = 1.0;

// The built-ins that are that one capsule, and those of them on two bones blended at the elbow.
const std::vector<std::string> kCapsules = {"arm", "twist", "scale", "rigid"};
const std::vector<std::string> kTwoBoneCapsules = {"arm", "twist", "scale"};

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
  for (const std::string& name : kCapsules)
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
  for (const std::string& name : kCapsules)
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
  for (const std::string& name : kTwoBoneCapsules) {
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
    ASSERT_EQ(skin.inverse_bind.size(), skin.joints.size());
    for (const Part& part : character.parts) {
      EXPECT_EQ(part.skin, 0);
      ASSERT_GE(part.material, 0);
    }
    const std::vector<glm::dmat4> world =
        world_matrices(character, sample_local_transforms(character, -1, 0.0));
    for (std::size_t j = 0; j < skin.joints.size(); ++j) {
      const glm::dmat4 bone = world[skin.joints[j]] * skin.inverse_bind[j];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(bone[c][r], c == r ? 1.0 : 0.0, 1e-12);
    }
  }
  for (const std::string& name : kTwoBoneCapsules) {
    SCOPED_TRACE(name);
    const Character character = make_builtin_character(name, 16);
    const Skin& skin = character.skins[0];
    ASSERT_EQ(skin.joints.size(), 2u);
    // The elbow joint sits at the elbow of the mesh (y = 0), not at the origin of its parent.
    const std::vector<glm::dmat4> world =
        world_matrices(character, sample_local_transforms(character, -1, 0.0));
    const glm::dvec4 elbow = world[skin.joints[1]] * glm::dvec4(0, 0, 0, 1);
    EXPECT_NEAR(glm::length(glm::dvec3(elbow)), 0.0, 1e-12);
  }
}

TEST(BuiltinCharacters, EveryBuiltinsWeightsSumToOneOnItsSkinsJoints) {
  for (const std::string& name : builtin_character_names()) {
    SCOPED_TRACE(name);
    const Character character = make_builtin_character(name, 16);
    for (const Part& part : character.parts) {
      SCOPED_TRACE(part.name);
      const RestMesh& mesh = part.mesh;
      const std::size_t k = std::size_t(mesh.influences_per_vertex);
      ASSERT_GE(k, 1u);
      ASSERT_EQ(mesh.weights.size(), k * mesh.positions.size());
      ASSERT_EQ(mesh.joints.size(), k * mesh.positions.size());
      for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        double sum = 0.0;
        for (std::size_t i = 0; i < k; ++i) {
          EXPECT_LT(mesh.joints[v * k + i], character.skins[0].joints.size());
          EXPECT_GE(mesh.weights[v * k + i], 0.0f);
          EXPECT_LE(mesh.weights[v * k + i], 1.0f);
          sum += mesh.weights[v * k + i];
        }
        EXPECT_NEAR(sum, 1.0, 1e-6) << "vertex " << v;
      }
    }
  }
  // The rigid skin: one influence per vertex, weight exactly 1, on its only joint.
  const Character rigid = make_builtin_character("rigid", 16);
  ASSERT_EQ(rigid.parts.size(), 1u);
  const RestMesh& mesh = rigid.parts[0].mesh;
  EXPECT_EQ(mesh.influences_per_vertex, 1);
  EXPECT_EQ(rigid.skins[0].joints.size(), 1u);
  EXPECT_EQ(std::count(mesh.weights.begin(), mesh.weights.end(), 1.0f),
            std::ptrdiff_t(mesh.positions.size()));
  EXPECT_EQ(std::count(mesh.joints.begin(), mesh.joints.end(), 0),
            std::ptrdiff_t(mesh.positions.size()));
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
  EXPECT_EQ(arm.animations[0].first_key_time(), 0.0);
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
      EXPECT_NE(std::string(e.what()).find("arm, twist, scale, arms, arms-back, rigid, bulge"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(builtin_character_names(), (std::vector<std::string>{"arm", "twist", "scale", "arms",
                                                                 "arms-back", "rigid", "bulge"}));
}

// The figures (scenes/builtin_characters.h): a box torso 1.4 x 2 x 0.7 centred on the origin,
// shoulders at y = 0.6, the arms' capsules a hair (0.01) from the torso; parts torso, left arm,
// right arm; skin joints root, left shoulder and elbow, right shoulder and elbow.
const std::vector<std::string> kFigures = {"arms", "arms-back"};
constexpr std::size_t kTorso = 0, kLeftArm = 1, kRightArm = 2;
constexpr int kLeftElbow = 2, kRightElbow = 4;
const glm::dvec3 kTorsoHalf(0.7, 1.0, 0.35);
constexpr double kShoulderY = 0.6, kGap = 0.01;

// Bone matrices world(joint) * inverse_bind of skin 0 at `time` of animation 0.
std::vector<glm::dmat4> bones_at(const Character& character, double time) {
  const std::vector<glm::dmat4> world =
      world_matrices(character, sample_local_transforms(character, 0, time));
  std::vector<glm::dmat4> bones;
  for (std::size_t j = 0; j < character.skins[0].joints.size(); ++j)
    bones.push_back(world[character.skins[0].joints[j]] * character.skins[0].inverse_bind[j]);
  return bones;
}

// The angle (degrees) and unit axis of a bone's rotation (its linear part, a rotation here).
double rotation_degrees(const glm::dmat4& bone) {
  const glm::dquat q = glm::quat_cast(glm::dmat3(bone));
  return glm::degrees(2.0 * std::atan2(glm::length(glm::dvec3(q.x, q.y, q.z)), std::abs(q.w)));
}
glm::dvec3 rotation_axis(const glm::dmat4& bone) {
  const glm::dquat q = glm::quat_cast(glm::dmat3(bone));
  return glm::normalize(glm::dvec3(q.x, q.y, q.z));
}

// Every vertex of `part` posed at `time` of animation 0, in world space.
std::vector<glm::dvec3> posed_part(const PreparedCharacter& prepared, std::size_t part,
                                   double time) {
  const PosedCharacter posed = pose_at(prepared, 0, time, {});
  std::vector<glm::dvec3> points;
  for (std::size_t v = 0; v < posed.parts[part].positions.size(); ++v)
    points.push_back(posed.world_position(part, v));
  return points;
}

struct Box {
  glm::dvec3 lo{1e300}, hi{-1e300};
};
Box bounds_of(const std::vector<glm::dvec3>& points) {
  Box box;
  for (const glm::dvec3& p : points) box.lo = glm::min(box.lo, p), box.hi = glm::max(box.hi, p);
  return box;
}

TEST(BuiltinFigures, NameTheirJointsAndEachVertexGoesToItsPartsJoints) {
  const std::vector<std::string> joints = {"root", "left_shoulder", "left_elbow", "right_shoulder",
                                           "right_elbow"};
  for (const std::string& name : kFigures) {
    SCOPED_TRACE(name);
    const Character character = make_builtin_character(name, 16);
    ASSERT_EQ(character.skins.size(), 1u);
    const Skin& skin = character.skins[0];
    ASSERT_EQ(skin.joints.size(), joints.size());
    for (std::size_t j = 0; j < joints.size(); ++j)
      EXPECT_EQ(joint_label(character, skin.joints[j]), joints[j]);
    ASSERT_EQ(character.parts.size(), 3u);
    EXPECT_EQ(character.parts[kTorso].name, "torso");
    EXPECT_EQ(character.parts[kLeftArm].name, "left arm");
    EXPECT_EQ(character.parts[kRightArm].name, "right arm");
    // What a close-up groups by: the torso is all root's, each arm its own shoulder's and elbow's.
    const PreparedCharacter prepared = prepare_character(character);
    const std::vector<std::vector<int>> dominant = dominant_joint_nodes(prepared);
    const std::vector<std::set<std::string>> expected = {
        {"root"}, {"left_shoulder", "left_elbow"}, {"right_shoulder", "right_elbow"}};
    for (std::size_t p = 0; p < 3; ++p) {
      std::set<std::string> labels;
      for (int node : dominant[p]) labels.insert(joint_label(character, node));
      EXPECT_EQ(labels, expected[p]) << character.parts[p].name;
    }
  }
}

TEST(BuiltinFigures, ABoxTorsoAndTheCapsuleFromEachShoulder) {
  for (const std::string& name : kFigures)
    for (int n : {16, 17}) {
      SCOPED_TRACE(name + " at " + std::to_string(n));
      const Character character = make_builtin_character(name, n);
      ASSERT_EQ(character.parts.size(), 3u);
      // The torso: six faces of four vertices, each with its face's normal, all on root.
      const RestMesh& torso = character.parts[kTorso].mesh;
      EXPECT_EQ(torso.positions.size(), 24u);
      EXPECT_EQ(torso.triangles.size(), 12u);
      ASSERT_EQ(torso.normals.size(), 24u);
      EXPECT_EQ(torso.influences_per_vertex, 1);
      for (std::size_t v = 0; v < torso.positions.size(); ++v) {
        for (int a = 0; a < 3; ++a)
          EXPECT_EQ(std::abs(torso.positions[v][a]), float(kTorsoHalf[a]));
        const glm::dvec3 n(torso.normals[v]);
        // The normal is the axis of the face the vertex is on, pointing out.
        EXPECT_NEAR(glm::dot(n, glm::dvec3(torso.positions[v]) / kTorsoHalf), 1.0, 1e-6);
        EXPECT_EQ(torso.joints[v], 0);
        EXPECT_EQ(torso.weights[v], 1.0f);
      }
      for (const glm::uvec3& t : torso.triangles) {  // counter-clockwise seen from outside
        const glm::dvec3 a(torso.positions[t[0]]), b(torso.positions[t[1]]),
            c(torso.positions[t[2]]);
        EXPECT_GT(glm::dot(glm::cross(b - a, c - a), glm::dvec3(torso.normals[t[0]])), 0.0);
      }
      // Each arm: the capsule in its shoulder's frame (inverse bind), weighted to its shoulder
      // and elbow.
      const Skin& skin = character.skins[0];
      for (std::size_t part : {kLeftArm, kRightArm}) {
        const RestMesh& arm = character.parts[part].mesh;
        const uint16_t shoulder = uint16_t(2 * part - 1);
        EXPECT_EQ(arm.positions.size(), expected_vertices(n));
        EXPECT_EQ(arm.triangles.size(), expected_triangles(n));
        ASSERT_EQ(arm.influences_per_vertex, 2);
        for (std::size_t v = 0; v < arm.positions.size(); ++v) {
          const glm::dvec3 q(skin.inverse_bind[shoulder] *
                             glm::dvec4(glm::dvec3(arm.positions[v]), 1));
          const glm::dvec3 axis_point(0.0, std::clamp(q.y, 0.0, 2.0), 0.0);
          EXPECT_NEAR(glm::length(q - axis_point), kRadius, 1e-6);
          EXPECT_EQ(arm.joints[2 * v], shoulder);
          EXPECT_EQ(arm.joints[2 * v + 1], shoulder + 1);
        }
      }
      // Where the shoulders are: out sideways a hair from the torso's sides, or (the left arm of
      // "arms-back") a hair behind its upper back, left of centre.
      const std::vector<glm::dmat4> world =
          world_matrices(character, sample_local_transforms(character, -1, 0.0));
      const double side = kTorsoHalf.x + kRadius + kGap;
      const glm::dvec3 left = name == "arms"
                                  ? glm::dvec3(side, kShoulderY, 0.0)
                                  : glm::dvec3(0.35, kShoulderY, -(kTorsoHalf.z + kRadius + kGap));
      EXPECT_NEAR(glm::length(glm::dvec3(world[skin.joints[1]][3]) - left), 0.0, 1e-12);
      EXPECT_NEAR(
          glm::length(glm::dvec3(world[skin.joints[3]][3]) - glm::dvec3(-side, kShoulderY, 0.0)),
          0.0, 1e-12);
    }
}

TEST(BuiltinFigures, BendTheLeftElbow120AndTheRight30Degrees) {
  const double pi = std::numbers::pi;
  const double side = kTorsoHalf.x + kRadius + kGap;
  for (const std::string& name : kFigures) {
    SCOPED_TRACE(name);
    const Character character = make_builtin_character(name, 16);
    ASSERT_EQ(character.animations.size(), 1u);
    const Animation& bend = character.animations[0];
    EXPECT_EQ(bend.name, "bend");
    EXPECT_EQ(bend.first_key_time(), 0.0);
    EXPECT_EQ(bend.end_time(), 1.0);
    ASSERT_EQ(bend.channels.size(), 2u);
    for (const AnimationChannel& channel : bend.channels) {
      EXPECT_EQ(channel.interpolation, Interpolation::kLinear);
      EXPECT_EQ(channel.path, AnimatedPath::kRotation);
    }
    EXPECT_EQ(character.showcase_time, std::optional<double>(1.0));
    const PreparedCharacter prepared = prepare_character(character);
    // Straight at 0; at the end the elbows' bones turn 120 and 30 degrees, nothing else turns;
    // LINEAR slerps at a constant rate, half way at 0.5 s. Every bend is about x (in the yz
    // plane).
    for (const auto& [time, share] : {std::pair{0.0, 0.0}, {0.5, 0.5}, {1.0, 1.0}}) {
      SCOPED_TRACE(time);
      const std::vector<glm::dmat4> bones = bones_at(character, time);
      EXPECT_NEAR(rotation_degrees(bones[kLeftElbow]), 120.0 * share, 1e-4);
      EXPECT_NEAR(rotation_degrees(bones[kRightElbow]), 30.0 * share, 1e-4);
      for (int j : {0, 1, 3}) EXPECT_NEAR(rotation_degrees(bones[j]), 0.0, 1e-9);
      if (time > 0.0) {
        EXPECT_NEAR(std::abs(rotation_axis(bones[kLeftElbow]).x), 1.0, 1e-6);
        EXPECT_NEAR(std::abs(rotation_axis(bones[kRightElbow]).x), 1.0, 1e-6);
      }
      // Where the forearms' far poles go (1.25 from the elbow). A hanging arm's elbow is a bone
      // below its shoulder, (+-0.96, -0.4, 0); its forearm turns from straight down (-y) back by
      // the angle a: (0, -cos a, -sin a). The backward arm's elbow is a bone behind its
      // shoulder, (0.35, 0.6, -1.61); its forearm turns from straight back (-z) down: (0, -sin a,
      // -cos a).
      const double left_angle = 2 * pi / 3 * share, right_angle = pi / 6 * share;
      const glm::dvec3 right_pole =
          glm::dvec3(-side, kShoulderY - 1.0, 0.0) +
          1.25 * glm::dvec3(0.0, -std::cos(right_angle), -std::sin(right_angle));
      const glm::dvec3 left_pole =
          name == "arms" ? glm::dvec3(side, kShoulderY - 1.0, 0.0) +
                               1.25 * glm::dvec3(0.0, -std::cos(left_angle), -std::sin(left_angle))
                         : glm::dvec3(0.35, kShoulderY, -(kTorsoHalf.z + kRadius + kGap) - 1.0) +
                               1.25 * glm::dvec3(0.0, -std::sin(left_angle), -std::cos(left_angle));
      const std::vector<glm::dvec3> left = posed_part(prepared, kLeftArm, time);
      const std::vector<glm::dvec3> right = posed_part(prepared, kRightArm, time);
      // make_capsule_mesh's last vertex is the far (forearm's) pole.
      EXPECT_NEAR(glm::length(left.back() - left_pole), 0.0, 1e-5);
      EXPECT_NEAR(glm::length(right.back() - right_pole), 0.0, 1e-5);
      // At the end, written out to four places (1.25 cos 30 = 1.08253...): the right pole
      // (-0.96, -1.4825, -0.625) and, hanging, the left one (0.96, 0.225, -1.0825).
      if (time == 1.0) {
        EXPECT_NEAR(glm::length(right.back() - glm::dvec3(-0.96, -1.4825, -0.625)), 0.0, 1e-4);
        if (name == "arms") {
          EXPECT_NEAR(glm::length(left.back() - glm::dvec3(0.96, 0.225, -1.0825)), 0.0, 1e-4);
        }
      }
    }
  }
}

TEST(BuiltinFigures, ArmsBendInTheYzPlaneOfTheirShoulders) {
  // Turns about x at the elbows keep every arm vertex's x: each arm bends in the yz plane
  // through its shoulder. The hanging arms bend back: the forearm reaches out behind (-z), while
  // nothing goes more than a little in front of the straight arm (the outside of the bend, just
  // above the elbow, bulges by less than 0.01).
  for (const std::string& name : kFigures) {
    SCOPED_TRACE(name);
    const Character character = make_builtin_character(name, 24);
    const PreparedCharacter prepared = prepare_character(character);
    for (std::size_t part : {kLeftArm, kRightArm}) {
      SCOPED_TRACE(character.parts[part].name);
      const bool hanging = name == "arms" || part == kRightArm;
      const std::vector<glm::dvec3> rest = posed_part(prepared, part, 0.0);
      for (double time : {0.25, 0.5, 1.0}) {
        SCOPED_TRACE(time);
        const std::vector<glm::dvec3> posed = posed_part(prepared, part, time);
        ASSERT_EQ(posed.size(), rest.size());
        double moved = 0.0, off_plane = 0.0;
        for (std::size_t v = 0; v < rest.size(); ++v) {
          moved = std::max(moved, glm::length(posed[v] - rest[v]));
          off_plane = std::max(off_plane, std::abs(posed[v].x - rest[v].x));
        }
        EXPECT_GT(moved, 0.1);
        EXPECT_LT(off_plane, 1e-5);
        if (hanging) {
          const Box box = bounds_of(posed);
          EXPECT_LT(box.lo.z, -kRadius - 0.05);
          EXPECT_LT(box.hi.z, kRadius + 0.01);
        }
      }
    }
  }
}

TEST(BuiltinFigures, ArmsBackHidesTheWholeLeftArmBehindTheTorsoFromTheFront) {
  const Character character = make_builtin_character("arms-back", 32);
  const PreparedCharacter prepared = prepare_character(character);
  for (double time : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    SCOPED_TRACE(time);
    // The torso is rigid on the unanimated root: its silhouette along -z is the rectangle
    // |x| < 0.7, |y| < 1, its back at z = -0.35.
    const Box torso = bounds_of(posed_part(prepared, kTorso, time));
    EXPECT_NEAR(glm::length(torso.hi - kTorsoHalf), 0.0, 1e-6);
    EXPECT_NEAR(glm::length(torso.lo + kTorsoHalf), 0.0, 1e-6);
    const std::vector<glm::dvec3> left = posed_part(prepared, kLeftArm, time);
    std::size_t hidden = 0;
    for (const glm::dvec3& p : left)
      if (p.x > torso.lo.x && p.x < torso.hi.x && p.y > torso.lo.y && p.y < torso.hi.y &&
          p.z < torso.lo.z)
        ++hidden;
    EXPECT_EQ(hidden, left.size());
    // With margins: the whole arm is well inside the rectangle, and behind the back.
    const Box arm = bounds_of(left);
    EXPECT_GT(arm.lo.x, torso.lo.x + 0.5);
    EXPECT_LT(arm.hi.x, torso.hi.x - 0.05);
    EXPECT_GT(arm.lo.y, torso.lo.y + 0.3);
    EXPECT_LT(arm.hi.y, torso.hi.y - 0.1);
    EXPECT_LT(arm.hi.z, torso.lo.z - 0.005);
    // From the back and the sides it reaches well beyond the torso's back: its elbow is a bone
    // behind the shoulder, 1.61 behind the centre, and the arm's outline around it further.
    EXPECT_LT(arm.lo.z, torso.lo.z - 1.0);
  }
}

TEST(BuiltinFigures, ArmsHangBesideTheTorsoAndTheLeftForearmReachesBack) {
  for (const std::string& name : kFigures) {
    SCOPED_TRACE(name);
    const Character character = make_builtin_character(name, 32);
    const PreparedCharacter prepared = prepare_character(character);
    for (double time : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      SCOPED_TRACE(time);
      const Box torso = bounds_of(posed_part(prepared, kTorso, time));
      // Outside the torso's silhouette along -z (|x| beyond its half width 0.7), on the
      // character's left (+x) and right (-x); "arms-back" has only the right arm hanging.
      // Hanging from the shoulder: the top of the arm is the shoulder's pole, 0.25 above it.
      const Box right = bounds_of(posed_part(prepared, kRightArm, time));
      EXPECT_LT(right.hi.x, torso.lo.x);
      EXPECT_LT(right.hi.x, -kTorsoHalf.x);
      EXPECT_NEAR(right.hi.y, kShoulderY + kRadius, 1e-5);
      if (name == "arms") {
        const Box left = bounds_of(posed_part(prepared, kLeftArm, time));
        EXPECT_GT(left.lo.x, torso.hi.x);
        EXPECT_GT(left.lo.x, kTorsoHalf.x);
        EXPECT_NEAR(left.hi.y, kShoulderY + kRadius, 1e-5);
      }
    }
    if (name != "arms") continue;
    // Bent 120 degrees, the forearm's far pole (the last vertex) is behind the torso's back,
    // beside it and within its height: (0.96, 0.225, -1.0825). A camera in front sees the outside
    // of the bend, the forearm reaching away behind the upper arm.
    const glm::dvec3 pole = posed_part(prepared, kLeftArm, 1.0).back();
    EXPECT_LT(pole.z, -kTorsoHalf.z - 0.5);
    EXPECT_GT(pole.x, kTorsoHalf.x);
    EXPECT_GT(pole.y, -kTorsoHalf.y);
    EXPECT_LT(pole.y, kTorsoHalf.y);
  }
}

// The methods' float normals agree to their rounding on a rigid skin: a few units in the last
// place, up to ~1e-5 degrees (the exact method's cross product of posed tangents rounds
// otherwise than eq2's A^{-T} n; 1e-6 degrees is below float's resolution, neighbouring unit
// floats being ~3e-6 degrees apart). On the blended "arm" they differ by degrees.
constexpr double kRoundingDegrees = 1e-4;

TEST(BuiltinCharacters, RigidNormalsAreTheSameByEveryMethod) {
  const Character rigid = make_builtin_character("rigid", 32);
  ASSERT_EQ(rigid.animations.size(), 1u);
  EXPECT_EQ(rigid.animations[0].name, "swing");
  EXPECT_EQ(rigid.showcase_time, std::optional<double>(1.0));
  EXPECT_EQ(joint_label(rigid, rigid.skins[0].joints[0]), "shoulder");
  EXPECT_NEAR(rotation_degrees(bones_at(rigid, 1.0)[0]), 90.0, 1e-4);
  const PreparedCharacter prepared = prepare_character(rigid);
  const std::vector<NormalMethod> methods = {NormalMethod::kExact, NormalMethod::kEq2,
                                             NormalMethod::kEq3, NormalMethod::kBlended};
  for (double time : {0.5, 1.0, 1.3}) {
    SCOPED_TRACE(time);
    const PosedCharacter posed = pose_at(prepared, 0, time, methods);
    const PosedPart& part = posed.parts[0];
    const Vec3Soa& exact = part.normals[method_index(NormalMethod::kExact)];
    ASSERT_EQ(exact.size(), prepared.parts[0].vertex_count);
    // The rest normal turned by the swing's angle about z, as every method must give it.
    const double angle = glm::radians(90.0 * (time <= 1.0 ? time : 2.0 - time));
    const glm::dmat3 turn(glm::angleAxis(angle, glm::dvec3(0.0, 0.0, 1.0)));
    double worst = 0.0, worst_turn = 0.0;
    for (std::size_t v = 0; v < exact.size(); ++v) {
      const PreparedMesh& rest = prepared.parts[0];
      const glm::dvec3 turned = turn * glm::dvec3(rest.nx[v], rest.ny[v], rest.nz[v]);
      worst_turn = std::max(worst_turn, angle_degrees(glm::dvec3(exact[v]), turned));
      for (NormalMethod m : methods)
        worst = std::max(worst, angle_degrees(glm::dvec3(part.normals[method_index(m)][v]),
                                              glm::dvec3(exact[v])));
    }
    EXPECT_LE(worst, kRoundingDegrees);
    EXPECT_LT(worst_turn, 1e-4);
  }
  // It moves: at 1 s the far pole has swung from straight up to the left about the shoulder.
  const PosedCharacter posed = pose_at(prepared, 0, 1.0, {});
  const glm::dvec3 pole = posed.world_position(0, posed.parts[0].positions.size() - 1);
  EXPECT_NEAR(glm::length(pole - glm::dvec3(-2.25, -1.0, 0.0)), 0.0, 1e-5);
  // The same comparison tells a blended skin: the bent "arm" at the same time.
  const Character arm = make_builtin_character("arm", 32);
  const PreparedCharacter arm_prepared = prepare_character(arm);
  const PosedCharacter arm_posed = pose_at(arm_prepared, 0, 1.0, methods);
  const PosedPart& arm_part = arm_posed.parts[0];
  for (NormalMethod m : {NormalMethod::kEq2, NormalMethod::kEq3, NormalMethod::kBlended}) {
    double worst = 0.0;
    for (std::size_t v = 0; v < arm_prepared.parts[0].vertex_count; ++v)
      worst = std::max(
          worst,
          angle_degrees(glm::dvec3(arm_part.normals[method_index(m)][v]),
                        glm::dvec3(arm_part.normals[method_index(NormalMethod::kExact)][v])));
    EXPECT_GT(worst, 1.0) << method_name(m);
  }
}

}  // namespace
}  // namespace skinray

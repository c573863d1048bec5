// Animation sampling (glTF 2.0 rules) and the node hierarchy, against hand-computed values.
#include "skinning/animation.h"

#include <cmath>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>

namespace skinray {
namespace {

constexpr double kTolerance = 1e-6;

AnimationChannel make_channel(AnimatedPath path, Interpolation interpolation,
                              std::vector<float> times, std::vector<glm::vec4> values) {
  AnimationChannel channel;
  channel.node = 0;
  channel.path = path;
  channel.interpolation = interpolation;
  channel.times = std::move(times);
  channel.values = std::move(values);
  return channel;
}

glm::vec4 rotation_xyzw(glm::dvec3 axis, double degrees) {
  const glm::dquat q = glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
  return glm::vec4(float(q.x), float(q.y), float(q.z), float(q.w));
}

void expect_vec4_near(glm::dvec4 actual, glm::dvec4 expected, double tolerance = kTolerance) {
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(actual[i], expected[i], tolerance) << "component " << i;
}

// The rotation a sampled xyzw quaternion applies to a vector (sign-independent).
glm::dvec3 rotate(glm::dvec4 xyzw, glm::dvec3 v) {
  return glm::dquat(xyzw.w, xyzw.x, xyzw.y, xyzw.z) * v;
}

TEST(SampleChannel, LinearTranslationInterpolatesAndClamps) {
  const AnimationChannel channel =
      make_channel(AnimatedPath::kTranslation, Interpolation::kLinear, {1.0f, 3.0f, 4.0f},
                   {{0, 0, 0, 9}, {2, 4, -6, 9}, {3, 4, -2, 9}});
  expect_vec4_near(sample_channel(channel, 2.0), {1, 2, -3, 0});    // w is 0 for xyz paths
  expect_vec4_near(sample_channel(channel, 3.5), {2.5, 4, -4, 0});  // second interval
  expect_vec4_near(sample_channel(channel, 0.0), {0, 0, 0, 0});     // before the first key
  expect_vec4_near(sample_channel(channel, 9.0), {3, 4, -2, 0});    // after the last key
  expect_vec4_near(sample_channel(channel, 3.0), {2, 4, -6, 0});    // exactly on a key
}

TEST(SampleChannel, StepHoldsThePreviousKey) {
  const AnimationChannel channel =
      make_channel(AnimatedPath::kScale, Interpolation::kStep, {0.0f, 1.0f, 2.0f},
                   {{1, 1, 1, 0}, {2, 3, 4, 0}, {5, 6, 7, 0}});
  expect_vec4_near(sample_channel(channel, -1.0), {1, 1, 1, 0});
  expect_vec4_near(sample_channel(channel, 0.999), {1, 1, 1, 0});
  expect_vec4_near(sample_channel(channel, 1.0), {2, 3, 4, 0});
  expect_vec4_near(sample_channel(channel, 1.999), {2, 3, 4, 0});
  expect_vec4_near(sample_channel(channel, 2.5), {5, 6, 7, 0});
}

TEST(SampleChannel, LinearRotationSlerpsNotNlerps) {
  const AnimationChannel channel =
      make_channel(AnimatedPath::kRotation, Interpolation::kLinear, {0.0f, 1.0f},
                   {rotation_xyzw({0, 0, 1}, 0.0), rotation_xyzw({0, 0, 1}, 90.0)});
  // Slerp at a quarter: 22.5 degrees (nlerp would give 2 atan(0.1768 / 0.9268) = 21.6).
  const double half = glm::radians(22.5) / 2.0;
  expect_vec4_near(sample_channel(channel, 0.25), {0, 0, std::sin(half), std::cos(half)});
}

TEST(SampleChannel, LinearRotationTakesTheShortestPath) {
  // The second key is the same rotation (90 degrees about z) with the opposite sign.
  const glm::vec4 negated = -rotation_xyzw({0, 0, 1}, 90.0);
  const AnimationChannel channel =
      make_channel(AnimatedPath::kRotation, Interpolation::kLinear, {0.0f, 1.0f},
                   {rotation_xyzw({0, 0, 1}, 0.0), negated});
  const glm::dvec3 x = rotate(sample_channel(channel, 0.5), {1, 0, 0});
  const double c = std::sqrt(0.5);
  EXPECT_NEAR(x.x, c, kTolerance);  // 45 degrees, not 135 the long way round
  EXPECT_NEAR(x.y, c, kTolerance);
  EXPECT_NEAR(x.z, 0.0, kTolerance);
}

TEST(SampleChannel, RotationsAreNormalizedAfterInterpolation) {
  const AnimationChannel linear =
      make_channel(AnimatedPath::kRotation, Interpolation::kLinear, {0.0f, 1.0f},
                   {2.0f * rotation_xyzw({1, 0, 0}, 0.0), 3.0f * rotation_xyzw({1, 0, 0}, 60.0)});
  // Keys of length 2 and 3 still slerp: 0.3 of 60 degrees is 18 degrees about x.
  const double half18 = glm::radians(18.0) / 2.0;
  expect_vec4_near(sample_channel(linear, 0.3), {std::sin(half18), 0, 0, std::cos(half18)});
  const AnimationChannel step =
      make_channel(AnimatedPath::kRotation, Interpolation::kStep, {0.0f}, {glm::vec4(0, 0, 0, 5)});
  expect_vec4_near(sample_channel(step, 0.0), {0, 0, 0, 1});

  // CUBICSPLINE with zero tangents halfway between 0 and 90 degrees: the component blend is
  // (q0 + q1) / 2, whose length is cos(22.5 deg) < 1; normalized it is exactly 45 degrees.
  const glm::vec4 zero(0.0f);
  const AnimationChannel cubic = make_channel(
      AnimatedPath::kRotation, Interpolation::kCubicSpline, {0.0f, 2.0f},
      {zero, rotation_xyzw({0, 0, 1}, 0.0), zero, zero, rotation_xyzw({0, 0, 1}, 90.0), zero});
  const double half = glm::radians(45.0) / 2.0;
  expect_vec4_near(sample_channel(cubic, 1.0), {0, 0, std::sin(half), std::cos(half)});
}

TEST(SampleChannel, CubicSplineScalesTangentsByTheKeyInterval) {
  // Keys at 0, 1, 3: the second interval is 2 s long. Per key: in-tangent, value, out-tangent.
  const AnimationChannel channel =
      make_channel(AnimatedPath::kTranslation, Interpolation::kCubicSpline, {0.0f, 1.0f, 3.0f},
                   {{7, 7, 7, 0},
                    {-5, 0, 0, 0},
                    {8, 8, 8, 0},  // key 0
                    {9, 9, 9, 0},
                    {0, 10, 1, 0},
                    {1, 0, -2, 0},  // key 1: value (0, 10, 1), out (1, 0, -2)
                    {3, 0, 4, 0},
                    {2, 10, 1, 0},
                    {-9, -9, -9, 0}}  // key 2: in (3, 0, 4), value (2, 10, 1)
      );
  // s = 0.5 on [1, 3]: h00 = 1/2, h10 = 1/8, h01 = 1/2, h11 = -1/8, tangents * 2.
  //   x: 0.5*0 + 0.125*2*1 + 0.5*2 - 0.125*2*3 = 0.5   (0.75 without the interval)
  //   y: 0.5*10 + 0 + 0.5*10 - 0 = 10
  //   z: 0.5*1 + 0.125*2*(-2) + 0.5*1 - 0.125*2*4 = -0.5
  expect_vec4_near(sample_channel(channel, 2.0), {0.5, 10, -0.5, 0});
  // s = 0.25: h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = -0.046875.
  //   x: 0.140625*2 + 0.15625*2 - 0.046875*6 = 0.3125
  //   z: 0.84375 - 0.5625 + 0.15625 - 0.375 = 0.0625
  expect_vec4_near(sample_channel(channel, 1.5), {0.3125, 10, 0.0625, 0});
  // Clamping uses the key values, never the tangents.
  expect_vec4_near(sample_channel(channel, -1.0), {-5, 0, 0, 0});
  expect_vec4_near(sample_channel(channel, 4.0), {2, 10, 1, 0});
  expect_vec4_near(sample_channel(channel, 1.0), {0, 10, 1, 0});
}

TEST(SampleChannel, SingleKeyHoldsForAllTimes) {
  const AnimationChannel linear =
      make_channel(AnimatedPath::kTranslation, Interpolation::kLinear, {2.0f}, {{1, 2, 3, 0}});
  expect_vec4_near(sample_channel(linear, 0.0), {1, 2, 3, 0});
  expect_vec4_near(sample_channel(linear, 5.0), {1, 2, 3, 0});
  const AnimationChannel cubic =
      make_channel(AnimatedPath::kTranslation, Interpolation::kCubicSpline, {2.0f},
                   {{9, 9, 9, 0}, {1, 2, 3, 0}, {8, 8, 8, 0}});
  expect_vec4_near(sample_channel(cubic, 2.5), {1, 2, 3, 0});
}

TEST(SampleChannel, MalformedChannelsAreInputErrors) {
  EXPECT_THROW(
      sample_channel(make_channel(AnimatedPath::kTranslation, Interpolation::kLinear, {}, {}), 0.0),
      InputError);
  EXPECT_THROW(sample_channel(make_channel(AnimatedPath::kTranslation, Interpolation::kCubicSpline,
                                           {0.0f, 1.0f}, {{0, 0, 0, 0}, {1, 1, 1, 0}}),
                              0.5),
               InputError);
  EXPECT_THROW(sample_channel(make_channel(AnimatedPath::kTranslation, Interpolation::kLinear,
                                           {0.0f}, {{0, 0, 0, 0}}),
                              std::nan("")),
               InputError);
}

TEST(Animation, FirstKeyAndEndTimesSpanAllChannels) {
  Animation animation;
  EXPECT_EQ(animation.first_key_time(), 0.0);
  EXPECT_EQ(animation.end_time(), 0.0);
  animation.channels.push_back(make_channel(AnimatedPath::kTranslation, Interpolation::kLinear,
                                            {1.0f, 2.0f}, {{0, 0, 0, 0}, {1, 1, 1, 0}}));
  animation.channels.push_back(make_channel(AnimatedPath::kScale, Interpolation::kStep,
                                            {0.5f, 3.0f}, {{1, 1, 1, 0}, {2, 2, 2, 0}}));
  EXPECT_EQ(animation.first_key_time(), 0.5);
  EXPECT_EQ(animation.end_time(), 3.0);  // the clip is [0, 3]
}

TEST(Animation, OnlyNegativeKeysStillGiveTheRangeFromZeroToZero) {
  // glTF requires key times >= 0; a file that breaks it must not make [0, end] empty.
  Animation animation;
  animation.channels.push_back(make_channel(AnimatedPath::kTranslation, Interpolation::kLinear,
                                            {-2.0f, -1.0f}, {{0, 0, 0, 0}, {1, 1, 1, 0}}));
  EXPECT_EQ(animation.first_key_time(), -2.0);
  EXPECT_EQ(animation.end_time(), 0.0);
}

TEST(LocalMatrix, AppliesScaleThenRotationThenTranslation) {
  NodeTransform transform;
  transform.translation = {10, 0, 0};
  transform.rotation = glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 0, 1));
  transform.scale = {2, 3, 4};
  // (1, 1, 1) -> S (2, 3, 4) -> R (-3, 2, 4) -> T (7, 2, 4).
  const glm::dvec4 p = local_matrix(transform) * glm::dvec4(1, 1, 1, 1);
  EXPECT_NEAR(p.x, 7, kTolerance);
  EXPECT_NEAR(p.y, 2, kTolerance);
  EXPECT_NEAR(p.z, 4, kTolerance);

  transform.matrix = glm::dmat4(1.0);  // a matrix overrides TRS
  const glm::dvec4 q = local_matrix(transform) * glm::dvec4(1, 1, 1, 1);
  EXPECT_EQ(q, glm::dvec4(1, 1, 1, 1));
}

// Nodes stored child first: 0 = grandchild, 1 = child, 2 = root with a non-identity TRS.
Character two_level_hierarchy() {
  Character character;
  character.source = "test";
  character.nodes.resize(3);
  character.nodes[0] = {"grandchild", 1, {}};
  character.nodes[0].rest.translation = {0, 0, 5};
  character.nodes[1] = {"child", 2, {}};
  character.nodes[1].rest.translation = {1, 0, 0};
  character.nodes[1].rest.rotation = glm::angleAxis(glm::radians(90.0), glm::dvec3(1, 0, 0));
  character.nodes[2] = {"root", -1, {}};
  character.nodes[2].rest.translation = {1, 2, 3};
  character.nodes[2].rest.rotation = glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 0, 1));
  character.nodes[2].rest.scale = {2, 2, 2};
  return character;
}

TEST(WorldMatrices, TwoLevelHierarchyWithNonIdentityParentInAnyOrder) {
  const Character character = two_level_hierarchy();
  const std::vector<glm::dmat4> world =
      world_matrices(character, sample_local_transforms(character, -1, 0.0));
  ASSERT_EQ(world.size(), 3u);
  // Child origin: root T + root R S (1, 0, 0) = (1, 2, 3) + 2 (0, 1, 0) = (1, 4, 3).
  const glm::dvec4 child_origin = world[1] * glm::dvec4(0, 0, 0, 1);
  EXPECT_NEAR(child_origin.x, 1, kTolerance);
  EXPECT_NEAR(child_origin.y, 4, kTolerance);
  EXPECT_NEAR(child_origin.z, 3, kTolerance);
  // Grandchild origin: child's rotation about x takes (0, 0, 5) to (0, -5, 0); root's rotation
  // about z and scale 2 take it to (10, 0, 0); plus the child origin: (11, 4, 3).
  const glm::dvec4 grandchild_origin = world[0] * glm::dvec4(0, 0, 0, 1);
  EXPECT_NEAR(grandchild_origin.x, 11, kTolerance);
  EXPECT_NEAR(grandchild_origin.y, 4, kTolerance);
  EXPECT_NEAR(grandchild_origin.z, 3, kTolerance);
  // And the composed matrix is the product of the locals.
  const glm::dmat4 expected = local_matrix(character.nodes[2].rest) *
                              local_matrix(character.nodes[1].rest) *
                              local_matrix(character.nodes[0].rest);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(world[0][c][r], expected[c][r], kTolerance);
}

TEST(WorldMatrices, CycleAndBadParentAreInputErrors) {
  Character cycle;
  cycle.source = "cycle.gltf";
  cycle.nodes = {{"a", 2, {}}, {"b", 0, {}}, {"c", 1, {}}};
  EXPECT_THROW(world_matrices(cycle, sample_local_transforms(cycle, -1, 0.0)), InputError);
  Character self;
  self.nodes = {{"root", -1, {}}, {"self", 1, {}}};
  EXPECT_THROW(world_matrices(self, sample_local_transforms(self, -1, 0.0)), InputError);
  Character out_of_range;
  out_of_range.nodes = {{"a", 7, {}}};
  EXPECT_THROW(world_matrices(out_of_range, sample_local_transforms(out_of_range, -1, 0.0)),
               InputError);
}

TEST(SampleLocalTransforms, AnimatedPathsOverrideRestAndMatrixNodesStay) {
  Character character = two_level_hierarchy();
  character.nodes.push_back({"matrix node", -1, {}});
  character.nodes[3].rest.matrix = glm::dmat4(3.0);
  Animation animation;
  AnimationChannel move = make_channel(AnimatedPath::kTranslation, Interpolation::kLinear,
                                       {0.0f, 1.0f}, {{0, 0, 0, 0}, {4, 0, 0, 0}});
  move.node = 1;
  AnimationChannel on_matrix = move;
  on_matrix.node = 3;
  animation.channels = {move, on_matrix};
  character.animations.push_back(animation);

  const std::vector<NodeTransform> local = sample_local_transforms(character, 0, 0.5);
  EXPECT_EQ(local[1].translation, glm::dvec3(2, 0, 0));
  // Rotation and scale of the animated node keep their rest values.
  EXPECT_EQ(local[1].rotation, character.nodes[1].rest.rotation);
  EXPECT_EQ(local[1].scale, character.nodes[1].rest.scale);
  EXPECT_EQ(local[2].translation, character.nodes[2].rest.translation);
  EXPECT_EQ(local_matrix(local[3]), glm::dmat4(3.0));
  EXPECT_THROW(sample_local_transforms(character, 1, 0.0), InputError);

  character.animations[0].channels[0].node = 9;
  EXPECT_THROW(sample_local_transforms(character, 0, 0.0), InputError);
}

// One skinned joint under a root; `channels` animate the joint (node 1).
Character one_joint_character(std::vector<AnimationChannel> channels) {
  Character character;
  character.source = "test";
  character.nodes = {{"root", -1, {}}, {"joint", 0, {}}};
  character.nodes[0].rest.translation = {0, 3, 0};
  Skin skin;
  skin.joints = {1};
  skin.inverse_bind = {glm::inverse(local_matrix(character.nodes[0].rest))};
  character.skins.push_back(skin);
  Animation animation;
  for (AnimationChannel& channel : channels) channel.node = 1;
  animation.channels = std::move(channels);
  character.animations.push_back(animation);
  return character;
}

TEST(MostBentTime, FindsTheLargestRotationAtAKey) {
  // 0 -> 100 -> 30 degrees: the peak is the key at 0.7 s, which no uniform sample hits.
  const Character character = one_joint_character({make_channel(
      AnimatedPath::kRotation, Interpolation::kLinear, {0.0f, 0.7f, 2.0f},
      {rotation_xyzw({0, 1, 0}, 0), rotation_xyzw({0, 1, 0}, 100), rotation_xyzw({0, 1, 0}, 30)})});
  EXPECT_NEAR(most_bent_time(character, 0), 0.7, 1e-6);
  EXPECT_EQ(most_bent_time(character, -1), 0.0);
}

TEST(MostBentTime, AClipHoldingItsFirstKeyIsMostBentAtZero) {
  // Keys from 0.5 s, bending most at the first: held on [0, 0.5], and the earliest time wins.
  const Character late = one_joint_character(
      {make_channel(AnimatedPath::kRotation, Interpolation::kLinear, {0.5f, 2.0f},
                    {rotation_xyzw({0, 1, 0}, 80), rotation_xyzw({0, 1, 0}, 10)})});
  EXPECT_EQ(most_bent_time(late, 0), 0.0);
  // A pose (one key, at 0.7 s): every time of [0, 0.7] is the same; 0.
  const Character pose = one_joint_character({make_channel(
      AnimatedPath::kRotation, Interpolation::kLinear, {0.7f}, {rotation_xyzw({0, 1, 0}, 30)})});
  EXPECT_EQ(most_bent_time(pose, 0), 0.0);
}

TEST(SampleLocalTransforms, EachChannelClampsToItsOwnKeys) {
  // Two channels of one node: translation keyed on [0.5, 2], scale on [1, 1.5] (fewer, later
  // keys). Each holds its own first value before its first key and its last after its last.
  Character character;
  character.source = "test";
  character.nodes = {{"node", -1, {}}};
  Animation animation;
  animation.channels = {
      make_channel(AnimatedPath::kTranslation, Interpolation::kLinear, {0.5f, 1.0f, 2.0f},
                   {{1, 0, 0, 0}, {3, 0, 0, 0}, {5, 0, 0, 0}}),
      make_channel(AnimatedPath::kScale, Interpolation::kLinear, {1.0f, 1.5f},
                   {{2, 2, 2, 0}, {4, 4, 4, 0}})};
  character.animations.push_back(animation);
  EXPECT_EQ(character.animations[0].end_time(), 2.0);
  const auto at = [&](double t) { return sample_local_transforms(character, 0, t)[0]; };
  EXPECT_EQ(at(0.0).translation.x, 1.0);  // before both channels' first keys
  EXPECT_EQ(at(0.0).scale.x, 2.0);
  EXPECT_NEAR(at(0.75).translation.x, 2.0, kTolerance);  // translation runs, scale holds
  EXPECT_EQ(at(0.75).scale.x, 2.0);
  EXPECT_NEAR(at(1.25).scale.x, 3.0, kTolerance);  // both run
  EXPECT_NEAR(at(1.25).translation.x, 3.5, kTolerance);
  EXPECT_EQ(at(1.75).scale.x, 4.0);  // scale holds its last key, translation runs
  EXPECT_NEAR(at(1.75).translation.x, 4.5, kTolerance);
  EXPECT_EQ(at(2.0).translation.x, 5.0);
  EXPECT_EQ(at(2.0).scale.x, 4.0);
}

TEST(MostBentTime, ScaleIsNotBending) {
  // A large non-uniform scale at 0.3 s, a small rotation at 1.5 s: the rotation wins.
  const Character character = one_joint_character(
      {make_channel(AnimatedPath::kScale, Interpolation::kLinear, {0.0f, 0.3f, 2.0f},
                    {{1, 1, 1, 0}, {5, 0.2f, 1, 0}, {1, 1, 1, 0}}),
       make_channel(AnimatedPath::kRotation, Interpolation::kLinear, {0.0f, 1.5f, 2.0f},
                    {rotation_xyzw({1, 0, 0}, 0), rotation_xyzw({1, 0, 0}, 20),
                     rotation_xyzw({1, 0, 0}, 0)})});
  EXPECT_NEAR(most_bent_time(character, 0), 1.5, 1e-6);
}

}  // namespace
}  // namespace skinray

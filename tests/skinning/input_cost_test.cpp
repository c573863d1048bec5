// Many joints and deep hierarchies (issue 3): the default time search and the hierarchy walk
// cost near-linear time, never recurse on file-controlled depth, and find what a full
// per-sample recomputation finds.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>

#include "skinning/animation.h"
#include "skinning/posing.h"
#include "tests/skinning/bounded_cost.h"

namespace skinray {
namespace {

glm::vec4 rotation_xyzw(glm::dvec3 axis, double degrees) {
  const glm::dquat q = glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
  return glm::vec4(float(q.x), float(q.y), float(q.z), float(q.w));
}

AnimationChannel rotation_channel(int node, std::vector<float> times, glm::dvec3 axis,
                                  std::vector<double> degrees) {
  AnimationChannel channel;
  channel.node = node;
  channel.path = AnimatedPath::kRotation;
  channel.interpolation = Interpolation::kLinear;
  channel.times = std::move(times);
  for (double d : degrees) channel.values.push_back(rotation_xyzw(axis, d));
  return channel;
}

// Polar rotation angle, as most_bent_time measures it (only rotations are animated below, so
// the plain quaternion angle of the 3x3 is the same).
double rotation_angle_of(const glm::dmat4& m) {
  const glm::dquat q = glm::quat_cast(glm::dmat3(m));
  return 2.0 * std::atan2(glm::length(glm::dvec3(q.x, q.y, q.z)), std::abs(q.w));
}

// The former most_bent_time, literally: every candidate time recomputes every node.
double slow_reference_most_bent_time(const Character& character, int animation) {
  const Animation& anim = character.animations[animation];
  const double first = 0.0, last = anim.end_time();  // the clip is [0, last]
  std::vector<double> times;
  const int n = 64;
  for (int i = 0; i < n; ++i) times.push_back(first + (last - first) * double(i) / double(n - 1));
  for (const AnimationChannel& channel : anim.channels)
    for (float t : channel.times) times.push_back(t);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  double best_time = first, best_angle = -1.0;
  for (double t : times) {
    const std::vector<glm::dmat4> world =
        world_matrices(character, sample_local_transforms(character, animation, t));
    double angle = 0.0;
    for (const Skin& skin : character.skins)
      for (std::size_t j = 0; j < skin.joints.size(); ++j)
        angle += rotation_angle_of(world[skin.joints[j]] * skin.inverse_bind[j]);
    if (angle > best_angle + 1e-12) best_angle = angle, best_time = t;
  }
  return best_time;
}

// A random forest of nodes (parents after or before children), two skins over some of them,
// rotation channels on a few (moving whole subtrees), the rest static.
Character random_rig(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Character c;
  c.source = "random rig";
  const int count = 40;
  std::vector<int> order(count);
  for (int i = 0; i < count; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  c.nodes.resize(count);
  for (int i = 0; i < count; ++i) {
    Node& node = c.nodes[order[i]];
    node.parent = i == 0 || unit(rng) < 0.1 ? -1 : order[int(unit(rng) * i)];
    node.rest.translation = {unit(rng), 1.0, 0.0};
    node.rest.rotation = glm::angleAxis(unit(rng), glm::normalize(glm::dvec3(1, unit(rng), 0)));
  }
  for (int s = 0; s < 2; ++s) {
    Skin skin;
    for (int j = s; j < count; j += 2 + s) {
      skin.joints.push_back(j);
      skin.inverse_bind.push_back(glm::dmat4(glm::angleAxis(unit(rng), glm::dvec3(0, 0, 1))));
    }
    c.skins.push_back(skin);
  }
  Animation animation;
  for (int k = 0; k < 5; ++k) {
    const float t1 = float(0.2 + 1.5 * unit(rng));
    animation.channels.push_back(rotation_channel(int(unit(rng) * count), {0.0f, t1, 2.0f},
                                                  {unit(rng), 1.0, unit(rng)},
                                                  {0.0, 120.0 * unit(rng), 60.0 * unit(rng)}));
  }
  c.animations.push_back(animation);
  return c;
}

TEST(MostBentTime, SameTimeAsRecomputingEveryNodeAtEverySample) {
  for (unsigned seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Character c = random_rig(seed);
    EXPECT_EQ(most_bent_time(c, 0), slow_reference_most_bent_time(c, 0));
  }
}

// 60,000 joints under one root, each turning steadily to its largest angle at the end (2 s),
// through a key of its own at one of 500 times (took 40 s: 500+ candidate times x a full
// hierarchy and 60,000 polar decompositions each).
TEST(MostBentTime, SixtyThousandAnimatedJointsCostBoundedTime) {
  constexpr int kJoints = 60000;
  Character c;
  c.source = "many joints";
  c.nodes.push_back({"root", -1, {}});
  Skin skin;
  Animation animation;
  for (int j = 1; j <= kJoints; ++j) {
    c.nodes.push_back({"joint", 0, {}});
    skin.joints.push_back(j);
    skin.inverse_bind.push_back(glm::dmat4(1.0));
    const double peak = 20.0 + double(j % 7);
    const float middle = 0.01f + 1.98f * float(j % 500) / 500.0f;
    animation.channels.push_back(
        rotation_channel(j, {0.0f, middle, 2.0f}, {0, 0, 1}, {0.0, peak * middle / 2, peak}));
  }
  c.skins.push_back(skin);
  c.animations.push_back(animation);
  double time = -1.0;
  const double seconds = testing::seconds_of([&] { time = most_bent_time(c, 0); });
  EXPECT_DOUBLE_EQ(time, 2.0);
  EXPECT_LT(seconds, testing::kBoundSeconds);
  EXPECT_LT(testing::peak_resident_bytes(), testing::kBoundBytes);
}

// A chain of 50,000 nested nodes, each one unit along x from its parent: world matrices,
// the time search and a whole frame pose walk it without recursion, in linear time.
TEST(DeepHierarchy, LongChainIsWalkedInLinearTime) {
  constexpr int kDepth = 50000;
  Character c;
  c.source = "chain";
  for (int i = 0; i < kDepth; ++i) {
    c.nodes.push_back({"link", i - 1, {}});
    c.nodes.back().rest.translation = {1.0, 0.0, 0.0};
  }
  Skin skin;
  skin.joints = {kDepth - 1};
  skin.inverse_bind = {glm::dmat4(1.0)};
  c.skins.push_back(skin);
  Part part;
  part.name = "tip";
  part.skin = 0;
  part.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  part.mesh.triangles = {{0, 1, 2}};
  part.mesh.influences_per_vertex = 1;
  part.mesh.joints = {0, 0, 0};
  part.mesh.weights = {1, 1, 1};
  c.parts.push_back(part);
  Animation animation;
  animation.channels.push_back(rotation_channel(0, {0.0f, 0.6f, 1.0f}, {0, 1, 0}, {0, 30, 5}));
  c.animations.push_back(animation);

  std::vector<glm::dmat4> world;
  double time = -1.0;
  FramePose pose;
  const double seconds = testing::seconds_of([&] {
    world = world_matrices(c, sample_local_transforms(c, -1, 0.0));
    time = most_bent_time(c, 0);
    pose = sample_frame_pose(c, 0, time);
  });
  EXPECT_EQ(glm::dvec3(world.back()[3]), glm::dvec3(kDepth, 0, 0));
  EXPECT_DOUBLE_EQ(time, 0.6f);
  // Rotated 30 degrees about y at the root, one unit from the origin: the tip is N - 1 units
  // along (cos 30, 0, -sin 30) from the root.
  const glm::dmat4& tip = pose.node_world.back();
  const double r = glm::radians(30.0);
  EXPECT_NEAR(tip[3].x, 1.0 + (kDepth - 1) * std::cos(r), 1e-6 * kDepth);
  EXPECT_NEAR(tip[3].z, -(kDepth - 1) * std::sin(r), 1e-6 * kDepth);
  EXPECT_LT(seconds, testing::kBoundSeconds);
  EXPECT_LT(testing::peak_resident_bytes(), testing::kBoundBytes);
}

}  // namespace
}  // namespace skinray

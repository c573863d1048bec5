// The worst time of a method: the area weighting against a literal triangle loop, the search on
// an animation whose worst frame is known by construction (an elbow keyed to peak off the
// sampling grid), and the front direction against rotations whose yaw is known.
#include "skinning/worst_time.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/animation.h"
#include "skinning/animation_worst_errors.h"
#include "skinning/base/input_error.h"
#include "tests/skinning/test_rigs.h"

namespace skinray {
namespace {

constexpr int kElbow = 2;  // the built-in capsules' elbow node

glm::vec4 angle_axis_xyzw(double degrees, glm::dvec3 axis) {
  const glm::dquat q = glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
  return glm::vec4(float(q.x), float(q.y), float(q.z), float(q.w));
}

// A rotation channel of `node`, LINEAR, keys at `times` to `degrees` about `axis`.
AnimationChannel keyed_rotation(int node, std::vector<float> times, std::vector<double> degrees,
                                glm::dvec3 axis) {
  AnimationChannel channel;
  channel.node = node;
  channel.path = AnimatedPath::kRotation;
  channel.interpolation = Interpolation::kLinear;
  channel.times = std::move(times);
  for (double d : degrees) channel.values.push_back(angle_axis_xyzw(d, axis));
  return channel;
}

// The built-in arm with its elbow keyed 0 -> 100 -> 10 degrees at 0, t0, 2 s: the bend, and
// with it every approximation's error, peaks at t0 (off the 64-sample grid of spacing 2/63).
constexpr float kPeak = 0.737f;
Character peaked_arm(int resolution = 16) {
  Character arm = make_builtin_character("arm", resolution);
  arm.animations[0].channels = {
      keyed_rotation(kElbow, {0.0f, kPeak, 2.0f}, {0.0, 100.0, 10.0}, {0.0, 0.0, 1.0})};
  return arm;
}

// The literal way: per triangle of the input mesh, a third of its area to each corner, then the
// weighted mean of the per-vertex angles over the smooth parts.
double slow_area_weighted_error(const PreparedCharacter& prepared, const PosedCharacter& posed,
                                NormalMethod method) {
  double weighted = 0.0, total = 0.0;
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    if (prepared.parts[p].flat_shaded) continue;
    const RestMesh& mesh = prepared.character->parts[p].mesh;
    std::vector<double> area(mesh.positions.size(), 0.0);
    for (const glm::uvec3& t : mesh.triangles) {
      const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
      const double triangle = 0.5 * glm::length(glm::cross(b - a, c - a));
      for (int k = 0; k < 3; ++k) area[t[k]] += triangle / 3.0;
    }
    for (std::size_t v = 0; v < area.size(); ++v) {
      weighted += area[v] * angle_degrees(testing::normal_at(posed, method, v, p),
                                          testing::normal_at(posed, NormalMethod::kExact, v, p));
      total += area[v];
    }
  }
  return weighted / total;
}

TEST(WorstTime, AreaWeightingIsTheLiteralTriangleLoop) {
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const PosedCharacter posed = pose_at(prepared, 0, 0.6, kLinearBlendMethods);
  for (NormalMethod m : {NormalMethod::kEq2, NormalMethod::kEq3, NormalMethod::kBlended}) {
    SCOPED_TRACE(method_name(m));
    const double expected = slow_area_weighted_error(prepared, posed, m);
    EXPECT_GT(expected, 0.1);  // bent at 0.6 s (72 degrees): the methods differ
    EXPECT_NEAR(area_weighted_error_deg(prepared, posed, m), expected, 1e-12 * expected);
  }
  EXPECT_EQ(area_weighted_error_deg(prepared, posed, NormalMethod::kExact), 0.0);
  // The weights are areas, not counts: the small triangles at the poles weigh less than in the
  // plain mean over vertices.
  const double plain =
      summarize_angles(grouped_angles(prepared, posed, NormalMethod::kEq2, NormalMethod::kExact,
                                      one_group(prepared))[0])
          .mean_deg;
  EXPECT_GT(std::abs(area_weighted_error_deg(prepared, posed, NormalMethod::kEq2) - plain),
            1e-3 * plain);
  // The areas sum to the capsule's rest area (the mesh's, close to 2 pi r L + 4 pi r^2).
  const RestVertexAreas areas = rest_vertex_areas(prepared);
  const double pi = std::numbers::pi, r = kCapsuleRadius, length = 2.0 * kCapsuleBoneLength;
  EXPECT_NEAR(areas.total, 2.0 * pi * r * length + 4.0 * pi * r * r, 0.05 * areas.total);
}

TEST(WorstTime, AtRestEveryMethodIsExact) {
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const PosedCharacter posed = pose_at(prepared, -1, 0.0, kLinearBlendMethods);
  for (NormalMethod m : kLinearBlendMethods) {
    SCOPED_TRACE(method_name(m));
    EXPECT_NEAR(area_weighted_error_deg(prepared, posed, m), 0.0, 1e-3);
  }
  const WorstTime rest =
      worst_error_time(prepared, -1, NormalMethod::kEq2, SkinningModel::kLinearBlend);
  EXPECT_EQ(rest.time, 0.0);
  EXPECT_EQ(rest.poses, 1);
  EXPECT_NEAR(rest.error_deg, 0.0, 1e-3);
}

TEST(WorstTime, FlatShadedPartsAreLeftOut) {
  Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter alone = prepare_character(arm);
  const double expected = area_weighted_error_deg(
      alone, pose_at(alone, 0, 0.6, kLinearBlendMethods), NormalMethod::kEq2);
  // A second copy of the capsule from a "file" without normals: flat shaded.
  Part flat = arm.parts[0];
  flat.source_mesh = 0, flat.source_primitive = 0;
  flat.mesh.normals.clear();
  arm.parts.push_back(flat);
  const PreparedCharacter both = prepare_character(arm);
  ASSERT_TRUE(both.parts[1].flat_shaded);
  const RestVertexAreas areas = rest_vertex_areas(both);
  EXPECT_TRUE(areas.per_part[1].empty());
  EXPECT_DOUBLE_EQ(
      area_weighted_error_deg(both, pose_at(both, 0, 0.6, kLinearBlendMethods), NormalMethod::kEq2),
      expected);
}

TEST(WorstTime, FindsAPeakKeyedOffTheGrid) {
  const Character arm = peaked_arm();
  const PreparedCharacter prepared = prepare_character(arm);
  const double t0 = kPeak;
  const WorstTimeSearch search;  // 64 samples, 2 rounds of 16
  const double spacing = 2.0 / (search.samples - 1);

  // The coarse pass alone: the nearest grid time to t0, within one spacing.
  const WorstTime coarse = worst_error_time(prepared, 0, NormalMethod::kEq2,
                                            SkinningModel::kLinearBlend, {}, {64, 16, 0});
  EXPECT_EQ(coarse.poses, 64);
  EXPECT_LT(std::abs(coarse.time - t0), spacing);
  EXPECT_GT(std::abs(coarse.time - t0), 1e-3);  // t0 is off the grid

  const WorstTime worst =
      worst_error_time(prepared, 0, NormalMethod::kEq2, SkinningModel::kLinearBlend);
  EXPECT_EQ(worst.poses, search.samples + search.refine_rounds * search.refine_samples);
  // Two rounds of 16 times over twice the previous spacing leave a last spacing of
  // spacing * (2/15)^2 = spacing / 56 around t0, and the best is within it (measured: 3.5e-4 s,
  // spacing / 89; not nearer, as the error falls faster before the peak than after it).
  const double last_spacing = spacing * (2.0 / 15.0) * (2.0 / 15.0);
  EXPECT_LT(std::abs(worst.time - t0), last_spacing);
  EXPECT_GE(worst.error_deg, coarse.error_deg);
  // The error there is what posing at that time gives, and the peak's is larger than at the
  // keys around it.
  const PosedCharacter posed = pose_at(
      prepared, 0, worst.time, std::vector<NormalMethod>{NormalMethod::kExact, NormalMethod::kEq2});
  EXPECT_DOUBLE_EQ(worst.error_deg, area_weighted_error_deg(prepared, posed, NormalMethod::kEq2));
  const PosedCharacter at_end = pose_at(prepared, 0, 2.0, kLinearBlendMethods);
  EXPECT_GT(worst.error_deg, 2.0 * area_weighted_error_deg(prepared, at_end, NormalMethod::kEq2));

  // Dual quaternion skinning's rotation method peaks at the same bend.
  const WorstTime dqs =
      worst_error_time(prepared, 0, NormalMethod::kRotation, SkinningModel::kDualQuaternion);
  EXPECT_LT(std::abs(dqs.time - t0), last_spacing);
}

TEST(AnimationWorstErrors, EveryClipWithinThePoseBudget) {
  // Up to 16 clips: the full search, so each clip's time is --time worst's.
  const WorstTimeSearch full;
  const auto poses = [](const WorstTimeSearch& s) {
    return s.samples + s.refine_rounds * s.refine_samples;
  };
  EXPECT_EQ(poses(animation_search(16)), 96);
  EXPECT_EQ(animation_search(16).samples, full.samples);
  // 17 clips: 1536 / 17 = 90 poses each, 15 per round, 60 on the grid; 1000 clips: 12 each.
  EXPECT_EQ(animation_search(17).refine_samples, 15);
  EXPECT_EQ(animation_search(17).samples, 60);
  EXPECT_LE(17 * poses(animation_search(17)), kAnimationTablePoses);
  EXPECT_EQ(poses(animation_search(1000)), 12);

  Character arm = peaked_arm();
  const Animation clip = arm.animations[0];
  arm.animations.assign(17, clip);
  arm.animations[3].channels.clear();  // no keys: zero length, its error the rest pose's
  const PreparedCharacter prepared = prepare_character(arm);
  const std::vector<NormalMethod> methods = {NormalMethod::kEq2, NormalMethod::kEq3};
  const std::vector<AnimationWorstError> table =
      animation_worst_errors(prepared, NormalMethod::kEq2, methods, SkinningModel::kLinearBlend);
  ASSERT_EQ(table.size(), 17u);
  for (const AnimationWorstError& row : table) {
    EXPECT_EQ(row.worst.poses, row.animation == 3 ? 1 : 90);  // zero length: one pose
    const WorstTime direct = worst_error_time(prepared, row.animation, NormalMethod::kEq2,
                                              SkinningModel::kLinearBlend, {}, row.search);
    EXPECT_EQ(row.worst.time, direct.time);
    const TimeErrorStats at = errors_at(prepared, row.animation, row.worst.time, methods);
    EXPECT_EQ(row.at_worst.vs_exact[method_index(NormalMethod::kEq2)].p95_deg,
              at.vs_exact[method_index(NormalMethod::kEq2)].p95_deg);
  }
  EXPECT_LT(std::abs(table[0].worst.time - kPeak), 2.0 / 59);  // within the coarse spacing
  EXPECT_LT(table[3].at_worst.vs_exact[method_index(NormalMethod::kEq2)].p95_deg,
            table[0].at_worst.vs_exact[method_index(NormalMethod::kEq2)].p95_deg);
}

TEST(WorstTime, EarliestMaximumWinsAndRefinementStaysInTheAnimation) {
  // The bend peaks at the very end: refinement clamps to [0, end] and keeps the end.
  Character arm = make_builtin_character("arm", 12);
  arm.animations[0].channels = {keyed_rotation(kElbow, {0.5f, 1.5f}, {0.0, 90.0}, {0.0, 0.0, 1.0})};
  const PreparedCharacter prepared = prepare_character(arm);
  const WorstTime end =
      worst_error_time(prepared, 0, NormalMethod::kEq2, SkinningModel::kLinearBlend, {}, {9, 4, 3});
  EXPECT_EQ(end.time, 1.5);
  EXPECT_EQ(end.poses, 9 + 3 * 4);
  // Held at 90 degrees from 1 s on (after its last key the elbow's channel clamps to it, and a
  // STEP channel of the root that changes nothing runs the animation to 2 s): every time from
  // 1 s poses the same bones, a maximum, and the earliest evaluated one wins.
  AnimationChannel still;
  still.node = 0;
  still.path = AnimatedPath::kTranslation;
  still.interpolation = Interpolation::kStep;
  still.times = {0.0f, 2.0f};
  const glm::vec4 rest_translation(glm::vec3(arm.nodes[0].rest.translation), 0.0f);
  still.values = {rest_translation, rest_translation};
  arm.animations[0].channels = {keyed_rotation(kElbow, {0.0f, 1.0f}, {0.0, 90.0}, {0.0, 0.0, 1.0}),
                                still};
  const PreparedCharacter held = prepare_character(arm);
  const WorstTime first =
      worst_error_time(held, 0, NormalMethod::kEq2, SkinningModel::kLinearBlend, {}, {5, 4, 2});
  EXPECT_EQ(first.time, 1.0);  // the coarse grid 0, 0.5, 1, 1.5, 2; refinements start at 0.5
}

TEST(WorstTime, AClipStartsAtZeroWhereItHoldsItsFirstKeys) {
  // The elbow keyed 90 -> 0 degrees from 0.5 s to 1.5 s: on [0, 0.5] it holds 90 degrees (glTF
  // clamps before the first key), the largest bend, and the search starts at 0, so the earliest
  // of those equal times wins.
  Character arm = make_builtin_character("arm", 12);
  arm.animations[0].channels = {keyed_rotation(kElbow, {0.5f, 1.5f}, {90.0, 0.0}, {0.0, 0.0, 1.0})};
  const PreparedCharacter prepared = prepare_character(arm);
  const WorstTime worst =
      worst_error_time(prepared, 0, NormalMethod::kEq2, SkinningModel::kLinearBlend, {}, {7, 4, 2});
  EXPECT_EQ(worst.time, 0.0);
  EXPECT_EQ(worst.poses, 7 + 2 * 4);
  const double at_first_key = area_weighted_error_deg(
      prepared, pose_at(prepared, 0, 0.5, kLinearBlendMethods), NormalMethod::kEq2);
  EXPECT_GT(at_first_key, 1.0);  // a 90-degree bend: eq2 is well off
  EXPECT_DOUBLE_EQ(worst.error_deg, at_first_key);
}

TEST(WorstTime, AOneKeyPerChannelClipIsAPoseAtEveryTime) {
  Character arm = make_builtin_character("arm", 12);
  // Keyed at 0 only: the clip is [0, 0], posed once at 0.
  arm.animations[0].channels = {keyed_rotation(kElbow, {0.0f}, {60.0}, {0.0, 0.0, 1.0})};
  const PreparedCharacter at_zero = prepare_character(arm);
  const WorstTime zero =
      worst_error_time(at_zero, 0, NormalMethod::kEq2, SkinningModel::kLinearBlend);
  EXPECT_EQ(zero.time, 0.0);
  EXPECT_EQ(zero.poses, 1);
  const double bent_60 = area_weighted_error_deg(
      at_zero, pose_at(at_zero, 0, 0.0, kLinearBlendMethods), NormalMethod::kEq2);
  EXPECT_GT(bent_60, 0.5);
  EXPECT_DOUBLE_EQ(zero.error_deg, bent_60);
  // Keyed at 0.7 s only: the clip is [0, 0.7], the same pose at every time of it; the search
  // runs (it cannot know the clip is a pose) and the earliest time, 0, wins the tie.
  arm.animations[0].channels = {keyed_rotation(kElbow, {0.7f}, {60.0}, {0.0, 0.0, 1.0})};
  const PreparedCharacter held = prepare_character(arm);
  const WorstTime late =
      worst_error_time(held, 0, NormalMethod::kEq2, SkinningModel::kLinearBlend, {}, {5, 4, 1});
  EXPECT_EQ(late.time, 0.0);
  EXPECT_EQ(late.poses, 5 + 4);
  EXPECT_DOUBLE_EQ(late.error_deg, bent_60);
}

TEST(WorstTime, ABadAnimationOrSearchIsAnInputError) {
  const Character arm = make_builtin_character("arm", 12);
  const PreparedCharacter prepared = prepare_character(arm);
  const auto lbs = SkinningModel::kLinearBlend;
  EXPECT_THROW(worst_error_time(prepared, 1, NormalMethod::kEq2, lbs), InputError);
  EXPECT_THROW(worst_error_time(prepared, -2, NormalMethod::kEq2, lbs), InputError);
  EXPECT_THROW(worst_error_time(prepared, 0, NormalMethod::kEq2, lbs, {}, {1, 16, 2}), InputError);
  EXPECT_THROW(worst_error_time(prepared, 0, NormalMethod::kEq2, lbs, {}, {8, 1, 2}), InputError);
  EXPECT_THROW(worst_error_time(prepared, 0, NormalMethod::kEq2, lbs, {}, {8, 4, -1}), InputError);
  // A method of another skinning model is a caller's error, as for pose_at.
  EXPECT_THROW(worst_error_time(prepared, 0, NormalMethod::kEq2, SkinningModel::kDualQuaternion),
               std::invalid_argument);
}

// A two-joint skeleton, hips (root) -> spine, with inverse binds of the rest pose, joints listed
// child first so that the root is not the skin's first joint; `hips_rest` the hips' rest
// rotation (a Z-up export's -90 degrees about X), `hips_channel` its animation.
Character turning_skeleton(glm::dquat hips_rest, std::vector<AnimationChannel> hips_channels) {
  Character c;
  c.name = "skeleton";
  c.source = "generated";
  Node hips{"hips", -1, {}};
  hips.rest.translation = glm::dvec3(0.5, 1.0, -2.0);
  hips.rest.rotation = hips_rest;
  Node spine{"spine", 0, {}};
  spine.rest.translation = glm::dvec3(0.0, 0.3, 0.0);
  spine.rest.rotation = glm::angleAxis(glm::radians(30.0), glm::dvec3(0.0, 1.0, 0.0));
  c.nodes = {hips, spine};
  const std::vector<glm::dmat4> rest = world_matrices(c, sample_local_transforms(c, -1, 0.0));
  Skin skin;
  skin.joints = {1, 0};
  for (int j : skin.joints) skin.inverse_bind.push_back(glm::inverse(rest[j]));
  c.skins.push_back(skin);
  Animation animation;
  animation.name = "turn";
  animation.channels = std::move(hips_channels);
  c.animations.push_back(animation);
  return c;
}

void expect_direction(glm::dvec3 actual, glm::dvec3 expected) {
  EXPECT_NEAR(actual.x, expected.x, 1e-6);
  EXPECT_EQ(actual.y, 0.0);
  EXPECT_NEAR(actual.z, expected.z, 1e-6);
}

TEST(FrontDirection, TheRootsYawFromItsBindPose) {
  const glm::dvec3 y(0.0, 1.0, 0.0);
  // A right-handed quarter turn about +Y maps +Z to +X: (x, z) -> (x cos + z sin, z cos - x sin).
  Character c = turning_skeleton(glm::dquat(1.0, 0.0, 0.0, 0.0),
                                 {keyed_rotation(0, {0.0f, 1.0f}, {0.0, 90.0}, y)});
  expect_direction(front_direction(c, -1, 0.0), {0.0, 0.0, 1.0});
  expect_direction(front_direction(c, 0, 0.0), {0.0, 0.0, 1.0});
  expect_direction(front_direction(c, 0, 1.0), {1.0, 0.0, 0.0});
  expect_direction(front_direction(c, 0, 0.5), {std::sqrt(0.5), 0.0, std::sqrt(0.5)});
  c.front_faces_minus_z = true;
  expect_direction(front_direction(c, -1, 0.0), {0.0, 0.0, -1.0});
  expect_direction(front_direction(c, 0, 1.0), {-1.0, 0.0, 0.0});
  EXPECT_THROW(front_direction(c, 1, 0.0), InputError);
}

TEST(FrontDirection, AZUpExportsRestRotationDoesNotTurnIt) {
  const glm::dvec3 x(1.0, 0.0, 0.0), y(0.0, 1.0, 0.0);
  const glm::dquat z_up = glm::angleAxis(glm::radians(-90.0), x);
  // At its rest the root's world rotation maps +Z to +Y (straight up); its bone matrix is the
  // identity there. Turned by a quarter yaw in world space: +X.
  const glm::dquat turned = glm::angleAxis(glm::radians(90.0), y) * z_up;
  AnimationChannel channel = keyed_rotation(0, {0.0f, 1.0f}, {0.0, 0.0}, y);
  channel.values = {glm::vec4(float(z_up.x), float(z_up.y), float(z_up.z), float(z_up.w)),
                    glm::vec4(float(turned.x), float(turned.y), float(turned.z), float(turned.w))};
  const Character c = turning_skeleton(z_up, {channel});
  expect_direction(front_direction(c, -1, 0.0), {0.0, 0.0, 1.0});
  expect_direction(front_direction(c, 0, 0.0), {0.0, 0.0, 1.0});
  expect_direction(front_direction(c, 0, 1.0), {1.0, 0.0, 0.0});
}

TEST(FrontDirection, PitchedStraightUpOrNoSkinIsTheRestFront) {
  const glm::dvec3 x(1.0, 0.0, 0.0);
  // A quarter turn about +X maps +Z to -Y: no horizontal part left.
  const Character c = turning_skeleton(glm::dquat(1.0, 0.0, 0.0, 0.0),
                                       {keyed_rotation(0, {0.0f, 1.0f}, {0.0, 90.0}, x)});
  expect_direction(front_direction(c, 0, 1.0), {0.0, 0.0, 1.0});
  // Just short of it the yaw is still 0 (the front tips forward, not sideways).
  expect_direction(front_direction(c, 0, 0.9), {0.0, 0.0, 1.0});
  Character rigid = c;
  rigid.skins.clear();
  rigid.front_faces_minus_z = true;
  expect_direction(front_direction(rigid, 0, 1.0), {0.0, 0.0, -1.0});
}

}  // namespace
}  // namespace skinray

// Issue 15 on whole characters: under dual quaternion skinning the exact normals converge to
// the posed mesh's own under refinement on the built-in `arm` and `twist` while `rotation`
// keeps its error on the bent arm (and is right on the twist, which DQS maps onto itself);
// and the candy wrapper in closed form: a capsule twisted 180 degrees keeps its radius under
// DQS and collapses under LBS.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

struct DqsLevel {
  int resolution;
  CharacterErrorStats stats;
};

DqsLevel dqs_at_showcase(const char* name, int resolution) {
  const Character character = make_builtin_character(name, resolution);
  const PreparedCharacter prepared = prepare_character(character);
  const PosedCharacter posed = pose_at(prepared, 0, character.showcase_time.value(),
                                       kDualQuaternionMethods, {}, SkinningModel::kDualQuaternion);
  for (NormalMethod m : kDualQuaternionMethods)
    EXPECT_EQ(posed.fallback_vertices[method_index(m)], 0u);
  return {resolution, character_error_stats(prepared, posed, kDualQuaternionMethods)};
}

std::vector<DqsLevel> levels_of(const char* name) {
  std::vector<DqsLevel> levels;
  for (int resolution : {16, 32, 64, 128}) levels.push_back(dqs_at_showcase(name, resolution));
  return levels;
}

const int kExact = method_index(NormalMethod::kExact);
const int kRotation = method_index(NormalMethod::kRotation);

// The mean of `method` against recomputed falls at least 1.8x per doubling of the resolution.
void expect_converges(const char* name, const std::vector<DqsLevel>& levels, int method) {
  for (std::size_t i = 0; i + 1 < levels.size(); ++i) {
    const double coarse = levels[i].stats.vs_recomputed[method].mean_deg;
    const double fine = levels[i + 1].stats.vs_recomputed[method].mean_deg;
    ASSERT_GT(fine, 0.0);
    std::printf("%s %d -> %d: %s vs recomputed mean %.5f -> %.5f deg (%.2fx)\n", name,
                levels[i].resolution, levels[i + 1].resolution,
                method == kExact ? "exact" : "rotation", coarse, fine, coarse / fine);
    EXPECT_GE(coarse / fine, 1.8) << name << " " << levels[i].resolution << " -> "
                                  << levels[i + 1].resolution;
  }
}

// Issue 15 test 4 on the bent `arm`: DQS exact converges to recomputed; rotation misses the
// weight-gradient term and keeps a floor (measured ~6 degrees mean) that refinement does not
// remove.
TEST(DualQuaternionConvergence, ArmExactConvergesRotationKeepsAFloor) {
  const std::vector<DqsLevel> levels = levels_of("arm");
  expect_converges("arm", levels, kExact);
  for (const DqsLevel& level : levels) {
    const AngleErrorStats& r = level.stats.vs_recomputed[kRotation];
    std::printf(
        "arm %3d: rotation vs recomputed mean %.3f max %.2f deg, vs exact mean %.3f max %.2f; "
        "exact vs recomputed max %.3f deg\n",
        level.resolution, r.mean_deg, r.max_deg, level.stats.vs_exact[kRotation].mean_deg,
        level.stats.vs_exact[kRotation].max_deg, level.stats.vs_recomputed[kExact].max_deg);
    EXPECT_GT(r.mean_deg, 2.0) << "resolution " << level.resolution;
    EXPECT_GT(level.stats.vs_exact[kRotation].mean_deg, 2.0) << "resolution " << level.resolution;
    EXPECT_EQ(level.stats.excluded_from_recomputed, 0u);
  }
  EXPECT_GT(levels.back().stats.vs_recomputed[kRotation].mean_deg,
            0.8 * levels.front().stats.vs_recomputed[kRotation].mean_deg);
}

// Issue 15 test 4 on `twist` (150 degrees about the capsule's axis): DQS turns each ring rigidly
// about the axis, so the capsule maps onto itself and the rotation normal is the surface's own:
// rotation equals exact, and both converge to recomputed.
TEST(DualQuaternionConvergence, TwistExactAndRotationAgreeAndConverge) {
  const std::vector<DqsLevel> levels = levels_of("twist");
  expect_converges("twist", levels, kExact);
  expect_converges("twist", levels, kRotation);
  for (const DqsLevel& level : levels) {
    const AngleErrorStats& r = level.stats.vs_exact[kRotation];
    std::printf("twist %3d: rotation vs exact mean %.2e max %.2e deg\n", level.resolution,
                r.mean_deg, r.max_deg);
    EXPECT_LT(r.max_deg, 1e-3) << "resolution " << level.resolution;
  }
}

// The built-in twist with its extreme at 180 degrees about y (the capsule's axis) instead of
// 150: at 1 s the elbow has turned half a turn.
Character half_turn_twist(int resolution) {
  Character c = make_builtin_character("twist", resolution);
  AnimationChannel& channel = c.animations.at(0).channels.at(0);
  EXPECT_EQ(channel.values.size(), 3u);
  channel.values[1] = glm::vec4(0.0f, 1.0f, 0.0f, 0.0f);
  return c;
}

// Issue 15 test 5, the candy wrapper in closed form. The capsule (radius 0.25, joint ring at
// y = 0 with weights 1/2, 1/2) twisted 180 degrees about its axis at the joint: LBS averages
// p and its half-turn -p at the joint ring, radius 0; DQS blends identity and the half turn into
// a quarter turn, so the joint ring keeps its radius (within 1%) and turns 90 degrees, and every
// vertex keeps its distance from the axis and its height.
TEST(DualQuaternionClosedForm, CandyWrapperKeepsRadiusUnderDqsCollapsesUnderLbs) {
  const Character character = half_turn_twist(48);
  const PreparedCharacter prepared = prepare_character(character);
  const PreparedMesh& rest = prepared.parts.at(0);
  const PosedCharacter dqs =
      pose_at(prepared, 0, 1.0, kDualQuaternionMethods, {}, SkinningModel::kDualQuaternion);
  const PosedCharacter lbs =
      pose_at(prepared, 0, 1.0, kLinearBlendMethods, {}, SkinningModel::kLinearBlend);
  const double pi = std::acos(-1.0);
  std::size_t ring = 0;
  double worst_dqs = 0, worst_lbs = 0, worst_everywhere = 0, worst_turn = 0;
  for (std::size_t v = 0; v < rest.vertex_count; ++v) {
    const glm::dvec3 p(rest.x[v], rest.y[v], rest.z[v]);
    const double radius = std::hypot(p.x, p.z);
    const glm::dvec3 d = dqs.world_position(0, v), l = lbs.world_position(0, v);
    if (radius > 1e-3)
      worst_everywhere = std::max(
          {worst_everywhere, std::abs(std::hypot(d.x, d.z) / radius - 1.0), std::abs(d.y - p.y)});
    if (std::abs(p.y) > 1e-6 || radius < 0.2) continue;  // the joint ring only
    ++ring;
    EXPECT_NEAR(rest.weight[v], 0.5f, 1e-3f);
    worst_dqs = std::max(worst_dqs, std::abs(std::hypot(d.x, d.z) / radius - 1.0));
    worst_lbs = std::max(worst_lbs, std::hypot(l.x, l.z) / radius);
    const double turn =
        std::abs(std::remainder(std::atan2(d.x, d.z) - std::atan2(p.x, p.z), 2 * pi));
    worst_turn = std::max(worst_turn, std::abs(turn - 0.5 * pi));
  }
  std::printf(
      "joint ring of %zu vertices: DQS radius off by %.2e, LBS radius %.2e of rest, "
      "DQS turn off a quarter by %.2e rad\n",
      ring, worst_dqs, worst_lbs, worst_turn);
  EXPECT_EQ(ring, 48u);
  EXPECT_LT(worst_dqs, 0.01);
  EXPECT_LT(worst_lbs, 0.05);
  EXPECT_LT(worst_turn, 0.01);
  EXPECT_LT(worst_everywhere, 0.01);
  // Not the built-in's 150 degrees, at which LBS keeps cos(75 deg) = 26% of the radius.
  const Character built_in = make_builtin_character("twist", 48);
  const PreparedCharacter prepared_150 = prepare_character(built_in);
  const PosedCharacter lbs_150 = pose_at(prepared_150, 0, 1.0, kLinearBlendMethods);
  double least = 1.0;
  for (std::size_t v = 0; v < prepared_150.parts[0].vertex_count; ++v) {
    const PreparedMesh& m = prepared_150.parts[0];
    if (std::abs(m.y[v]) > 1e-6 || std::hypot(m.x[v], m.z[v]) < 0.2) continue;
    const glm::dvec3 l = lbs_150.world_position(0, v);
    least = std::min(least, std::hypot(l.x, l.z) / std::hypot(m.x[v], m.z[v]));
  }
  EXPECT_NEAR(least, std::cos(glm::radians(75.0)), 0.01);
}

}  // namespace
}  // namespace skinray

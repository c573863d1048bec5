// Issue 2, test 4, the proof of eq. 1: on the bent `arm`, refining the tessellation makes the
// exact normals converge to the posed mesh's own (recomputed) normals, while the approximations
// (eq. 2, eq. 3) keep an error that refinement does not remove.
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

struct Level {
  int resolution;
  CharacterErrorStats stats;
};

Level measure_at_showcase(const char* name, int resolution) {
  const Character character = make_builtin_character(name, resolution);
  const PreparedCharacter prepared = prepare_character(character);
  const FramePose pose = sample_frame_pose(character, 0, character.showcase_time.value());
  const PosedCharacter posed = pose_character(prepared, pose, kLinearBlendMethods);
  return {resolution, character_error_stats(prepared, posed, kLinearBlendMethods)};
}

TEST(Convergence, ExactConvergesToRecomputedWhileApproximationsDoNot) {
  std::vector<Level> levels;
  for (int resolution : {16, 32, 64, 128}) levels.push_back(measure_at_showcase("arm", resolution));

  const int exact = method_index(NormalMethod::kExact);
  const int eq2 = method_index(NormalMethod::kEq2);
  const int eq3 = method_index(NormalMethod::kEq3);
  for (const Level& level : levels) {
    const AngleErrorStats& e = level.stats.vs_recomputed[exact];
    std::printf(
        "resolution %3d: %6zu vertices; vs recomputed: exact mean %.5f max %.4f deg, "
        "eq2 max %.2f p95 %.2f, eq3 max %.2f p95 %.2f deg\n",
        level.resolution, level.stats.vertices, e.mean_deg, e.max_deg,
        level.stats.vs_recomputed[eq2].max_deg, level.stats.vs_recomputed[eq2].p95_deg,
        level.stats.vs_recomputed[eq3].max_deg, level.stats.vs_recomputed[eq3].p95_deg);
    EXPECT_GT(level.stats.vs_recomputed[eq2].max_deg, 10.0) << "resolution " << level.resolution;
    EXPECT_GT(level.stats.vs_recomputed[eq3].max_deg, 10.0) << "resolution " << level.resolution;
    // Not just a few vertices at the fold inside the elbow: a twentieth of the surface is off
    // by more than 10 degrees at every level.
    EXPECT_GT(level.stats.vs_recomputed[eq2].p95_deg, 10.0) << "resolution " << level.resolution;
    EXPECT_GT(level.stats.vs_recomputed[eq3].p95_deg, 10.0) << "resolution " << level.resolution;
    EXPECT_EQ(level.stats.excluded_from_recomputed, 0u);
  }
  // Refinement does not remove the approximations' error (measured: about 5 degrees mean).
  for (int method : {eq2, eq3})
    EXPECT_GT(levels.back().stats.vs_recomputed[method].mean_deg,
              0.8 * levels.front().stats.vs_recomputed[method].mean_deg);
  for (std::size_t i = 0; i + 1 < levels.size(); ++i) {
    const double coarse = levels[i].stats.vs_recomputed[exact].mean_deg;
    const double fine = levels[i + 1].stats.vs_recomputed[exact].mean_deg;
    ASSERT_GT(fine, 0.0);
    const double ratio = coarse / fine;
    std::printf("%d -> %d: exact-vs-recomputed mean falls %.2fx\n", levels[i].resolution,
                levels[i + 1].resolution, ratio);
    EXPECT_GE(ratio, 1.8) << levels[i].resolution << " -> " << levels[i + 1].resolution;
  }
}

// The same convergence on the candy-wrapper twist and the non-uniformly scaled forearm.
TEST(Convergence, ExactConvergesOnTwistAndScaleToo) {
  const int exact = method_index(NormalMethod::kExact);
  for (const char* name : {"twist", "scale"}) {
    double coarse = measure_at_showcase(name, 16).stats.vs_recomputed[exact].mean_deg;
    for (int resolution : {32, 64, 128}) {
      const double fine = measure_at_showcase(name, resolution).stats.vs_recomputed[exact].mean_deg;
      ASSERT_GT(fine, 0.0);
      EXPECT_GE(coarse / fine, 1.8) << name << " at " << resolution;
      coarse = fine;
    }
  }
}

}  // namespace
}  // namespace skinray

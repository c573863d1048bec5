// The tangent-frame version of the convergence test: on the bent `arm --bumps`, the exact
// mapping cof(J) m' of the normal map converges, under refinement of the coarse mesh, to the
// normal of the displaced surface posed by the same skinning map, down to the floor the finite
// displacement sets; eq2's and eq3's frames, and tbn in exact's frame, keep their errors.
//
// The truth is the displaced surface itself, continuous: S(theta, y) = sum_i w_i(y) M_i (P + h n')
// (P the cylinder point, h the bump, the weights the built-in's), its normal S_theta x S_y by
// central differences in double (an infinitely fine tessellation). The floor is the continuous
// exact mapping against it: cof(J) of the undisplaced surface applied to the displaced rest
// normal m', which is first order in h times the weight gradients. The coarse meshes are sampled
// at fixed surface points, their per-vertex data interpolated as the shading does.
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "scenes/builtin_characters.h"
#include "skinning/normal_map.h"
#include "skinning/posing.h"
#include "skinning/texture_sampling.h"

namespace skinray {
namespace {

constexpr double kPi = std::numbers::pi;

double angle_deg(glm::dvec3 a, glm::dvec3 b) {
  return glm::degrees(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

// The continuous surfaces at the pose: bones as the posing uses them (relative to the origin).
struct ContinuousArm {
  std::vector<BoneMatrix> bones;  // shoulder, elbow

  glm::dvec3 bone_times(int i, glm::dvec3 p, bool translate) const {
    const BoneMatrix& m = bones[i];
    glm::dvec3 out;
    for (int r = 0; r < 3; ++r)
      out[r] = double(m.row[r].x) * p.x + double(m.row[r].y) * p.y + double(m.row[r].z) * p.z +
               (translate ? double(m.row[r].w) : 0.0);
    return out;
  }
  // Mesh-space rest point of the cylinder (the root moves it down by one bone length).
  static glm::dvec3 rest(double theta, double y, double radius) {
    return {radius * std::sin(theta), y - kCapsuleBoneLength, radius * std::cos(theta)};
  }
  glm::dvec3 posed(double theta, double y, bool displaced) const {
    const double h = displaced ? capsule_bump(theta, y).h : 0.0;
    const glm::dvec3 p = rest(theta, y, kCapsuleRadius + h);
    const double w1 = capsule_elbow_weight(y);
    return (1.0 - w1) * bone_times(0, p, true) + w1 * bone_times(1, p, true);
  }
  // d/dtheta and d/dy of the posed surface, central differences.
  std::pair<glm::dvec3, glm::dvec3> derivatives(double theta, double y, bool displaced) const {
    constexpr double d = 1e-5;
    return {(posed(theta + d, y, displaced) - posed(theta - d, y, displaced)) / (2.0 * d),
            (posed(theta, y + d, displaced) - posed(theta, y - d, displaced)) / (2.0 * d)};
  }
  glm::dvec3 true_normal(double theta, double y) const {
    const auto [st, sy] = derivatives(theta, y, true);
    return glm::normalize(glm::cross(st, sy));  // t x b = n' outward
  }
  // cof(J) m' with J of the undisplaced surface: J t = S_theta / r, J b = S_y, J n' = A n'.
  glm::dvec3 continuous_exact(double theta, double y) const {
    const auto [st, sy] = derivatives(theta, y, false);
    const glm::dvec3 n(std::sin(theta), 0.0, std::cos(theta));
    const double w1 = capsule_elbow_weight(y);
    const glm::dvec3 an = (1.0 - w1) * bone_times(0, n, false) + w1 * bone_times(1, n, false);
    const CofactorColumns cof =
        cofactor_columns(glm::vec3(st / kCapsuleRadius), glm::vec3(sy), glm::vec3(an));
    return glm::normalize(
        glm::dvec3(cofactor_normal(glm::vec3(capsule_bump_texel(theta, y)), cof, 1.0f)));
  }
};

// Fixed sample points near the elbow, off the vertices of every level.
std::vector<glm::dvec2> joint_samples() {
  std::vector<glm::dvec2> samples;
  for (int j = 0; j < 24; ++j)
    for (int k = 0; k < 25; ++k)
      samples.push_back({2.0 * kPi * (j + 0.37) / 24.0, 0.7 + 0.6 * (k + 0.41) / 25.0});
  return samples;
}

struct Errors {
  double exact = 0, exact_vs_continuous = 0, tbn_exact = 0, eq2 = 0, eq3 = 0, floor = 0;
};

// Mean angles over the samples at resolution R.
Errors measure(int resolution, const std::vector<glm::dvec2>& samples) {
  const Character character = make_builtin_character("arm", resolution, {.bumps = true});
  const PreparedCharacter prepared = prepare_character(character);
  const FramePose pose = sample_frame_pose(character, 0, character.showcase_time.value());
  const PosedCharacter posed =
      pose_character(prepared, pose, kLinearBlendMethods, {}, /*tangents=*/true);
  const PosedPart& part = posed.parts.at(0);
  const PreparedMesh& mesh = prepared.parts.at(0);
  EXPECT_TRUE(part.has_exact_cofactor());
  ContinuousArm arm{pose.part_bones.at(0)};

  // The cylinder's vertices by (ring k at y = k / R, column i at theta = 2 pi i / R).
  std::map<std::pair<int, int>, std::size_t> grid;
  const std::vector<glm::vec3>& positions = character.parts[0].mesh.positions;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const glm::dvec3 p(positions[v]);
    const double y = p.y + kCapsuleBoneLength;
    if (std::abs(std::hypot(p.x, p.z) - kCapsuleRadius) > 1e-5) continue;
    const double ring = y * resolution;
    if (std::abs(ring - std::round(ring)) > 1e-3) continue;
    double theta = std::atan2(p.x, p.z);
    if (theta < 0) theta += 2.0 * kPi;
    const int column = int(std::lround(theta * resolution / (2.0 * kPi))) % resolution;
    grid.emplace(std::pair{int(std::lround(ring)), column}, v);
  }

  Errors sum;
  for (const glm::dvec2& sample : samples) {
    const double theta = sample.x, y = sample.y;
    const double fs = theta * resolution / (2.0 * kPi), ft = y * resolution;
    const int i = int(std::floor(fs)), k = int(std::floor(ft));
    const double s = fs - i, t = ft - k;
    auto at = [&](int ring, int column) { return grid.at({ring, column % resolution}); };
    // make_capsule's quads: (a0, a1, b1) where s >= t, else (a0, b1, b0).
    std::size_t corner[3];
    double weight[3];
    if (s >= t) {
      corner[0] = at(k, i), corner[1] = at(k, i + 1), corner[2] = at(k + 1, i + 1);
      weight[0] = 1 - s, weight[1] = s - t, weight[2] = t;
    } else {
      corner[0] = at(k, i), corner[1] = at(k + 1, i + 1), corner[2] = at(k + 1, i);
      weight[0] = 1 - t, weight[1] = s, weight[2] = t - s;
    }
    auto interpolate = [&](const Vec3Soa& field) {
      glm::vec3 sum(0.0f);
      for (int c = 0; c < 3; ++c) sum += float(weight[c]) * field[corner[c]];
      return sum;
    };
    const float w = mesh.tangent_w[corner[0]];
    const glm::vec3 texel(capsule_bump_texel(theta, y));
    auto tbn = [&](NormalMethod m) {
      const int index = method_index(m);
      return glm::dvec3(tbn_normal(texel, glm::normalize(interpolate(part.normals[index])),
                                   interpolate(part.tangents[index]), w));
    };
    const CofactorColumns cof{interpolate(part.exact_cofactor[0]),
                              interpolate(part.exact_cofactor[1]),
                              interpolate(part.exact_cofactor[2])};
    const glm::dvec3 exact_mapped(cofactor_normal(texel, cof, w));
    const glm::dvec3 truth = arm.true_normal(theta, y);
    const glm::dvec3 continuous = arm.continuous_exact(theta, y);
    sum.exact += angle_deg(exact_mapped, truth);
    sum.exact_vs_continuous += angle_deg(exact_mapped, continuous);
    sum.floor += angle_deg(continuous, truth);
    sum.tbn_exact += angle_deg(tbn(NormalMethod::kExact), truth);
    sum.eq2 += angle_deg(tbn(NormalMethod::kEq2), truth);
    sum.eq3 += angle_deg(tbn(NormalMethod::kEq3), truth);
  }
  const double n = double(samples.size());
  return {sum.exact / n, sum.exact_vs_continuous / n, sum.tbn_exact / n, sum.eq2 / n, sum.eq3 / n,
          sum.floor / n};
}

TEST(NormalMapConvergence, ExactMappingConvergesToTheDisplacedSurfaceOnTheBumpyArm) {
  const std::vector<glm::dvec2> samples = joint_samples();
  std::vector<std::pair<int, Errors>> levels;
  for (int resolution : {32, 64, 128}) levels.push_back({resolution, measure(resolution, samples)});
  for (const auto& [r, e] : levels)
    std::printf(
        "R %3d: mean angle to the displaced surface: exact %.4f (floor %.4f, to the continuous "
        "exact mapping %.4f), tbn in exact's frame %.4f, eq2 %.4f, eq3 %.4f deg\n",
        r, e.exact, e.floor, e.exact_vs_continuous, e.tbn_exact, e.eq2, e.eq3);
  const double floor = levels.front().second.floor;
  ASSERT_GT(floor, 0.0);
  for (std::size_t l = 0; l + 1 < levels.size(); ++l) {
    const Errors& coarse = levels[l].second;
    const Errors& fine = levels[l + 1].second;
    // The discretization alone falls at second order.
    EXPECT_GE(coarse.exact_vs_continuous / fine.exact_vs_continuous, 1.8)
        << levels[l].first << " -> " << levels[l + 1].first;
    // Against the truth: falling at least 1.8x per doubling until within 2x of the floor.
    if (coarse.exact > 2.0 * floor) {
      EXPECT_TRUE(fine.exact <= coarse.exact / 1.8 || fine.exact <= 2.0 * floor)
          << levels[l].first << " -> " << levels[l + 1].first << ": " << coarse.exact << " -> "
          << fine.exact << " (floor " << floor << ")";
    }
  }
  const Errors& finest = levels.back().second;
  EXPECT_LE(finest.exact, 2.0 * floor);
  EXPECT_LE(5.0 * finest.exact, finest.eq2);
  EXPECT_LE(5.0 * finest.exact, finest.eq3);
  EXPECT_LE(5.0 * finest.exact, finest.tbn_exact);
}

// The baked map is the analytic texel: sampled bilinearly at the bumps' texture coordinates it
// agrees within the 8-bit encoding and the bilinear blur of the ridges.
TEST(NormalMapConvergence, BakedBumpMapIsTheAnalyticTexel) {
  const Character character = make_builtin_character("arm", 16, {.bumps = true});
  ASSERT_EQ(character.textures.size(), 1u);
  ASSERT_EQ(character.materials.at(0).normal_texture, 0);
  const ByteToFloat linear(false);
  double worst = 0.0;
  for (const glm::dvec2& sample : joint_samples()) {
    const glm::dvec2 uv = capsule_bump_uv(sample.x, sample.y);
    const glm::vec3 texel =
        decode_normal_texel(sample_texture(character.textures[0], glm::vec2(uv), linear), 1.0f);
    worst = std::max(worst, angle_deg(glm::dvec3(texel), capsule_bump_texel(sample.x, sample.y)));
  }
  EXPECT_LT(worst, 1.0);
  // The bumps tilt the normal by several degrees somewhere (so the map is not flat).
  double tilt = 0.0;
  for (const glm::dvec2& sample : joint_samples())
    tilt = std::max(tilt, angle_deg(capsule_bump_texel(sample.x, sample.y), {0.0, 0.0, 1.0}));
  EXPECT_GT(tilt, 5.0);
}

}  // namespace
}  // namespace skinray

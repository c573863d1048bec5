// Morph targets before skinning (skinning/README.md, "Morph targets"): the exact normal of the
// morph-then-skin map against finite differences of that map and against closed forms, the
// approximations' morphed rest normal, and no change at all where every weight is zero.
#include "skinning/morph_targets.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include "scenes/builtin_characters.h"
#include "skinning/animation.h"
#include "skinning/posing.h"
#include "skinning/rest_preparation.h"
#include "tests/skinning/random_rig.h"
#include "tests/skinning/test_rigs.h"

namespace skinray {
namespace {

using job_testing::angle_rad;
using testing::grid_mesh;
using testing::matrix_rig;
using testing::normal_at;
using testing::rotation;

// The plane of SkinningJob.JacobianMatchesFiniteDifferences: three bones with rotation, scale
// and translation, a smooth weight field over (s, t) in [-1, 1]^2.
std::vector<double> plane_weights(double s, double t) {
  const double w1 = 0.3 + 0.2 * std::sin(s + 0.5 * t), w2 = 0.3 + 0.2 * std::cos(0.7 * s - t);
  return {1 - w1 - w2, w1, w2};
}
const std::vector<glm::dmat4> kPlaneBones = {
    glm::translate(glm::dmat4(1.0), {0.2, 0, 0}) * rotation(10, {0, 0, 1}),
    glm::translate(glm::dmat4(1.0), {0, 1, 0.5}) * rotation(70, {1, 1, 0}) *
        glm::scale(glm::dmat4(1.0), {1.3, 0.8, 1.1}),
    rotation(-40, {0, 1, 1})};

// A smooth displacement of the plane z = 0 out of it and along it, and its derivatives.
glm::dvec3 plane_delta(double s, double t) {
  return {0.15 * std::sin(1.3 * s + 0.4 * t), 0.1 * std::cos(0.8 * s - 0.6 * t),
          0.3 * std::sin(s) * std::cos(1.2 * t)};
}
glm::dvec3 plane_delta_ds(double s, double t) {
  return {0.15 * 1.3 * std::cos(1.3 * s + 0.4 * t), -0.1 * 0.8 * std::sin(0.8 * s - 0.6 * t),
          0.3 * std::cos(s) * std::cos(1.2 * t)};
}
glm::dvec3 plane_delta_dt(double s, double t) {
  return {0.15 * 0.4 * std::cos(1.3 * s + 0.4 * t), 0.1 * 0.6 * std::sin(0.8 * s - 0.6 * t),
          -0.3 * 1.2 * std::sin(s) * std::sin(1.2 * t)};
}

// The grid of the plane with one target of plane_delta, on matrix_rig's bones.
Character plane_character(int segments, float weight) {
  RestMesh mesh =
      grid_mesh(segments, -1, 1, -1, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 3, plane_weights);
  MorphTarget target;
  for (const glm::vec3& p : mesh.positions)
    target.positions.push_back(glm::vec3(plane_delta(p.x, p.y)));
  mesh.morph_targets.push_back(target);
  // A rest tangent in the plane: for the exact tangent and the normal map's cofactor.
  mesh.tangents.assign(mesh.positions.size(),
                       glm::vec4(std::cos(0.4f), std::sin(0.4f), 0.0f, 1.0f));
  Character character = matrix_rig(mesh, kPlaneBones);
  character.nodes.back().morph_weights = {weight};
  character.nodes.back().morph_target_names = {"wave"};
  return character;
}

// The whole map: morph, then linear blend skinning.
glm::dvec3 morph_then_skin(double s, double t, double m) {
  const glm::dvec3 x = glm::dvec3(s, t, 0.0) + m * plane_delta(s, t);
  const std::vector<double> w = plane_weights(s, t);
  glm::dvec3 p(0.0);
  for (int i = 0; i < 3; ++i) p += w[i] * glm::dvec3(kPlaneBones[i] * glm::dvec4(x, 1.0));
  return p;
}

// Issue 29 test: central differences of the morph-then-skin map along the rest frame give the
// normal of the surface drawn; the exact method matches it (to the discretization of gradients
// on the grid, as without morphs), and the derivative of the delta field that preparation
// estimates matches the analytic one. Without the morph's frame change (A t instead of A T) the
// normal is far off: the term is what makes it exact.
TEST(MorphTargets, ExactNormalMatchesFiniteDifferencesOfMorphThenSkin) {
  const double m = 0.7;
  const Character character = plane_character(64, float(m));
  const PreparedCharacter prepared = prepare_character(character);
  const PreparedMesh& mesh = prepared.parts[0];
  ASSERT_EQ(mesh.morph_targets.size(), 1u);
  const PreparedMorphTarget& target = mesh.morph_targets[0];
  const std::vector<NormalMethod> methods = {NormalMethod::kExact};
  const PosedCharacter posed = pose_at(prepared, -1, 0.0, methods, {}, SkinningModel::kLinearBlend,
                                       /*tangents=*/true);
  ASSERT_TRUE(posed.parts[0].has_exact_cofactor());

  // The same pose with the morph's positions but without its frame change.
  const FramePose pose = sample_frame_pose(character, -1, 0.0);
  const MorphedRest morphed = morph_rest(mesh, pose.part_morph_weights[0]);
  std::vector<BoneMatrix> bones = pose.part_bones[0];
  std::vector<float> px(mesh.vertex_count), py(px), pz(px), nx(px), ny(px), nz(px);
  SkinningJob job;
  job.SetRest(mesh);
  job.rest_x = morphed.x, job.rest_y = morphed.y, job.rest_z = morphed.z;
  job.bones = bones;
  job.out_x = px, job.out_y = py, job.out_z = pz, job.out_nx = nx, job.out_ny = ny, job.out_nz = nz;
  ASSERT_TRUE(job.Run());

  constexpr double h = 1e-5;
  double worst_exact = 0.0, worst_without = 0.0, worst_derivative = 0.0, worst_tangent = 0.0,
         worst_cofactor = 0.0;
  std::size_t compared = 0;
  const glm::dvec3 rest_tangent(std::cos(0.4), std::sin(0.4), 0.0);
  const auto along = [&](double s, double t, const glm::dvec3& d) {  // the map's derivative
    return (morph_then_skin(s + h * d.x, t + h * d.y, m) -
            morph_then_skin(s - h * d.x, t - h * d.y, m)) /
           (2 * h);
  };
  for (std::size_t i = 0; i < target.vertex.size(); ++i) {
    const std::size_t v = target.vertex[i];
    const double s = mesh.x[v], t = mesh.y[v];
    if (std::abs(s) > 0.95 || std::abs(t) > 0.95) continue;
    const TangentFrame f = tangent_frame({mesh.nx[v], mesh.ny[v], mesh.nz[v]});
    const glm::dvec3 t1(f.t1), t2(f.t2);
    const glm::dvec3 fd1 = (morph_then_skin(s + h * t1.x, t + h * t1.y, m) -
                            morph_then_skin(s - h * t1.x, t - h * t1.y, m)) /
                           (2 * h);
    const glm::dvec3 fd2 = (morph_then_skin(s + h * t2.x, t + h * t2.y, m) -
                            morph_then_skin(s - h * t2.x, t - h * t2.y, m)) /
                           (2 * h);
    const glm::dvec3 truth = glm::cross(fd1, fd2);
    worst_exact =
        std::max(worst_exact, angle_rad(normal_at(posed, NormalMethod::kExact, v), truth));
    worst_without = std::max(worst_without, angle_rad(glm::dvec3(nx[v], ny[v], nz[v]), truth));
    const glm::dvec3 analytic_t1 = t1.x * plane_delta_ds(s, t) + t1.y * plane_delta_dt(s, t);
    worst_derivative =
        std::max(worst_derivative, glm::length(glm::dvec3(target.d_t1[i]) - analytic_t1));
    // The exact tangent is J t, and the cofactor's columns cof(J) t = J s x J n' and cof(J) n' =
    // J t x J s over |cof(J) n'| (s = n' x t; J n' = A n', the weights' gradients being in-plane).
    const glm::dvec3 jt = along(s, t, rest_tangent);
    const glm::dvec3 js = along(s, t, glm::cross(glm::dvec3(0, 0, 1), rest_tangent));
    glm::dmat3 blend(0.0);
    const std::vector<double> w = plane_weights(s, t);
    for (int b = 0; b < 3; ++b) blend += w[b] * glm::dmat3(kPlaneBones[b]);
    const glm::dvec3 jn = blend * glm::dvec3(0, 0, 1);
    const double scale = glm::length(glm::cross(jt, js));
    const PosedPart& part = posed.parts[0];
    worst_tangent =
        std::max(worst_tangent,
                 angle_rad(glm::dvec3(part.tangents[method_index(NormalMethod::kExact)][v]), jt));
    worst_cofactor =
        std::max({worst_cofactor,
                  glm::length(glm::dvec3(part.exact_cofactor[0][v]) - glm::cross(js, jn) / scale),
                  glm::length(glm::dvec3(part.exact_cofactor[2][v]) - glm::cross(jt, js) / scale)});
    ++compared;
  }
  std::printf(
      "morph-then-skin, %zu vertices: exact %.3g deg from finite differences (%.3g without the "
      "morph's frame change); |D t1| error %.3g\n",
      compared, glm::degrees(worst_exact), glm::degrees(worst_without), worst_derivative);
  std::printf("  exact tangent %.3g deg from J t, cofactor columns within %.3g\n",
              glm::degrees(worst_tangent), worst_cofactor);
  EXPECT_GT(compared, 3000u);
  EXPECT_LT(worst_tangent, glm::radians(0.05));
  EXPECT_LT(worst_cofactor, 2e-3);
  EXPECT_LT(worst_derivative, 2e-3);            // discrete gradients, h = 2/64
  EXPECT_LT(worst_exact, glm::radians(0.05));   // as without morphs
  EXPECT_GT(worst_without, glm::radians(5.0));  // the frame change matters
}

// The same under dual quaternion skinning: the map's positions come from the job itself (DQS
// positions are tested against their oracle elsewhere), on probe vertices a step along each rest
// tangent with the analytic weights and morph; float positions, so a larger step.
TEST(MorphTargets, DualQuaternionExactNormalMatchesFiniteDifferencesOfMorphThenSkin) {
  const double m = 0.7;
  const Character character = plane_character(64, float(m));
  const PreparedCharacter prepared = prepare_character(character);
  const PreparedMesh& mesh = prepared.parts[0];
  const std::vector<NormalMethod> methods = {NormalMethod::kExact};
  const FramePose pose =
      sample_frame_pose(character, -1, 0.0, SkinningModel::kDualQuaternion, glm::dvec3(0.0));
  const PosedCharacter posed = pose_character(prepared, pose, methods);

  const double h = 2e-3;
  std::vector<std::size_t> vertices;
  PreparedMesh probes;
  probes.influence_count = 3;
  std::vector<uint16_t> joints[3];
  std::vector<float> weights[3];
  for (std::size_t v : mesh.morph_targets[0].vertex) {
    const double s = mesh.x[v], t = mesh.y[v];
    if (std::abs(s) > 0.95 || std::abs(t) > 0.95 || v % 7 != 0) continue;
    vertices.push_back(v);
    const TangentFrame f = tangent_frame({mesh.nx[v], mesh.ny[v], mesh.nz[v]});
    for (const glm::dvec3 step : {h * glm::dvec3(f.t1), -h * glm::dvec3(f.t1), h * glm::dvec3(f.t2),
                                  -h * glm::dvec3(f.t2)}) {
      const double ps = s + step.x, pt = t + step.y;
      const glm::dvec3 x = glm::dvec3(ps, pt, 0.0) + m * plane_delta(ps, pt);
      probes.x.push_back(float(x.x)), probes.y.push_back(float(x.y)),
          probes.z.push_back(float(x.z));
      const std::vector<double> w = plane_weights(ps, pt);
      for (int i = 0; i < 3; ++i)
        joints[i].push_back(uint16_t(i)), weights[i].push_back(float(w[i]));
    }
  }
  probes.vertex_count = probes.x.size();
  for (int i = 0; i < 3; ++i) {
    probes.joint.insert(probes.joint.end(), joints[i].begin(), joints[i].end());
    probes.weight.insert(probes.weight.end(), weights[i].begin(), weights[i].end());
  }
  std::vector<float> px(probes.vertex_count), py(px), pz(px);
  SkinningJob job;
  job.skinning = SkinningModel::kDualQuaternion;
  job.SetRest(probes);
  job.bones = pose.part_bones[0];
  job.bone_dqs = pose.part_bone_dqs[0];
  job.out_x = px, job.out_y = py, job.out_z = pz;
  ASSERT_TRUE(job.Run());
  double worst = 0.0;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const auto at = [&](std::size_t k) {
      return glm::dvec3(px[4 * i + k], py[4 * i + k], pz[4 * i + k]);
    };
    const glm::dvec3 truth = glm::cross(at(0) - at(1), at(2) - at(3));
    worst = std::max(worst, angle_rad(normal_at(posed, NormalMethod::kExact, vertices[i]), truth));
  }
  std::printf(
      "dual quaternions, morph-then-skin, %zu vertices: exact %.3g deg from finite "
      "differences\n",
      vertices.size(), glm::degrees(worst));
  EXPECT_GT(vertices.size(), 300u);
  EXPECT_LT(worst, glm::radians(0.1));  // discrete gradients, float central differences
}

// A morph that is one rotation R of the whole surface about a point, at weight 1, then one rigid
// bone M: the surface drawn is M R (rest), so the exact normal and tangent are M R n' and M R t.
// The approximations start from the file's morphed rest normal, which here has no NORMAL delta:
// they stay at M n', off by R's angle. Under dual quaternion skinning the same.
TEST(MorphTargets, RigidRotationMorphRotatesTheExactFrame) {
  RestMesh mesh = grid_mesh(16, -1, 1, -1, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1,
                            [](double, double) { return std::vector<double>{1.0}; });
  const glm::dmat4 r = rotation(35.0, {1.0, 0.4, 0.2});
  const glm::dvec3 centre(0.3, -0.2, 0.1);
  MorphTarget target;
  for (const glm::vec3& p : mesh.positions)
    target.positions.push_back(glm::vec3(glm::dvec3(r * glm::dvec4(glm::dvec3(p) - centre, 0.0)) +
                                         centre - glm::dvec3(p)));
  mesh.morph_targets.push_back(target);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    mesh.tangents.push_back(glm::vec4(std::cos(0.3 * v), std::sin(0.3 * v), 0.0f, 1.0f));
  const glm::dmat4 bone = glm::translate(glm::dmat4(1.0), {1, 2, 3}) * rotation(60, {0, 1, 1});
  Character character = matrix_rig(mesh, {bone});
  character.nodes.back().morph_weights = {1.0f};
  const PreparedCharacter prepared = prepare_character(character);
  const PreparedMesh& rest = prepared.parts[0];
  for (SkinningModel model : {SkinningModel::kLinearBlend, SkinningModel::kDualQuaternion}) {
    SCOPED_TRACE(model == SkinningModel::kLinearBlend ? "linear blend" : "dual quaternion");
    const NormalMethod approximation =
        model == SkinningModel::kLinearBlend ? NormalMethod::kBlended : NormalMethod::kRotation;
    const std::vector<NormalMethod> methods = {NormalMethod::kExact, approximation};
    const PosedCharacter posed = pose_at(prepared, -1, 0.0, methods, {}, model, true);
    const glm::dmat3 turn = glm::dmat3(bone) * glm::dmat3(r);
    double worst_normal = 0.0, worst_tangent = 0.0, approximation_error = 0.0;
    for (std::size_t v = 0; v < rest.vertex_count; ++v) {
      const glm::dvec3 n(rest.nx[v], rest.ny[v], rest.nz[v]);
      worst_normal =
          std::max(worst_normal, angle_rad(normal_at(posed, NormalMethod::kExact, v), turn * n));
      const glm::dvec3 t(mesh.tangents[v]);
      const glm::dvec3 posed_t(posed.parts[0].tangents[method_index(NormalMethod::kExact)][v]);
      worst_tangent = std::max(worst_tangent, angle_rad(posed_t, turn * t));
      approximation_error =
          std::max(approximation_error, angle_rad(normal_at(posed, approximation, v), turn * n));
    }
    EXPECT_LT(worst_normal, 1e-5);
    EXPECT_LT(worst_tangent, 1e-5);
    // What R turns n' = +z by.
    const glm::dvec3 up(0.0, 0.0, 1.0);
    EXPECT_NEAR(approximation_error, angle_rad(up, glm::dmat3(r) * up), 1e-5);
  }
}

// The file's weight at 0 (or overridden to 0): every output byte-identical to the same
// character without targets, for every method, with tangents.
TEST(MorphTargets, ZeroWeightsPoseExactlyAsWithoutTargets) {
  Character with = make_builtin_character("bulge", 24, {.bumps = true});
  with.nodes[0].morph_weight_overrides = {0.0f};
  Character without = with;
  without.parts[0].mesh.morph_targets.clear();
  without.nodes[0].morph_weights.clear();
  without.nodes[0].morph_weight_overrides.clear();
  auto& channels = without.animations[0].channels;
  std::erase_if(channels,
                [](const AnimationChannel& c) { return c.path == AnimatedPath::kWeights; });
  const PreparedCharacter a = prepare_character(with), b = prepare_character(without);
  for (SkinningModel model : {SkinningModel::kLinearBlend, SkinningModel::kDualQuaternion}) {
    const std::span<const NormalMethod> methods = skinning_methods(model);
    const PosedCharacter pa = pose_at(a, 0, 0.8, methods, {}, model, true);
    const PosedCharacter pb = pose_at(b, 0, 0.8, methods, {}, model, true);
    const auto same = [](const Vec3Soa& x, const Vec3Soa& y) {
      return x.size() == y.size() &&
             std::memcmp(x.x.data(), y.x.data(), x.size() * sizeof(float)) == 0 &&
             std::memcmp(x.y.data(), y.y.data(), x.size() * sizeof(float)) == 0 &&
             std::memcmp(x.z.data(), y.z.data(), x.size() * sizeof(float)) == 0;
    };
    EXPECT_TRUE(same(pa.parts[0].positions, pb.parts[0].positions));
    for (NormalMethod method : methods) {
      SCOPED_TRACE(method_name(method));
      EXPECT_TRUE(same(pa.parts[0].normals[method_index(method)],
                       pb.parts[0].normals[method_index(method)]));
      EXPECT_TRUE(same(pa.parts[0].tangents[method_index(method)],
                       pb.parts[0].tangents[method_index(method)]));
    }
    for (int c = 0; c < 3; ++c)
      EXPECT_TRUE(same(pa.parts[0].exact_cofactor[c], pb.parts[0].exact_cofactor[c]));
  }
}

// The bulge's weights channel follows the bend (0, 1, 0 at 0, 1, 2 s); the override wins over it.
TEST(MorphTargets, BulgeWeightFollowsItsChannelAndTheOverride) {
  Character bulge = make_builtin_character("bulge", 16);
  EXPECT_FLOAT_EQ(sample_morph_weights(bulge, 0, 0.25)[0][0], 0.25f);
  EXPECT_FLOAT_EQ(sample_morph_weights(bulge, 0, 1.0)[0][0], 1.0f);
  EXPECT_FLOAT_EQ(sample_morph_weights(bulge, 0, 1.5)[0][0], 0.5f);
  EXPECT_FLOAT_EQ(sample_morph_weights(bulge, -1, 1.5)[0][0], 0.0f);
  bulge.nodes[0].morph_weight_overrides = {0.3f};
  EXPECT_FLOAT_EQ(sample_morph_weights(bulge, 0, 1.0)[0][0], 0.3f);
  EXPECT_EQ(bulge.animations[0].end_time(), 2.0);
}

// The approximations start from the morphed rest normal n' + m dn, normalized (what engines
// blend): at the rest pose (identity bones) blended is exactly that.
TEST(MorphTargets, ApproximationsStartFromTheBlendedRestNormal) {
  Character bulge = make_builtin_character("bulge", 48);
  const PreparedCharacter prepared = prepare_character(bulge);
  const PreparedMesh& mesh = prepared.parts[0];
  const RestMesh& rest = bulge.parts[0].mesh;
  const std::vector<NormalMethod> methods = {NormalMethod::kExact, NormalMethod::kBlended};
  double worst_blend = 0.0, at_full = 0.0, at_half = 0.0;
  for (float weight : {1.0f, 0.5f}) {
    bulge.nodes[0].morph_weight_overrides = {weight};
    const PosedCharacter posed = pose_at(prepared, -1, 0.0, methods);
    for (std::size_t v = 0; v < mesh.vertex_count; ++v) {
      const glm::dvec3 rest_normal(mesh.nx[v], mesh.ny[v], mesh.nz[v]);
      const glm::dvec3 expected = glm::normalize(
          rest_normal + double(weight) * glm::dvec3(rest.morph_targets[0].normals[v]));
      worst_blend =
          std::max(worst_blend, angle_rad(normal_at(posed, NormalMethod::kBlended, v), expected));
      const double gap = glm::degrees(angle_rad(normal_at(posed, NormalMethod::kBlended, v),
                                                normal_at(posed, NormalMethod::kExact, v)));
      double& worst = weight == 1.0f ? at_full : at_half;
      worst = std::max(worst, gap);
    }
  }
  EXPECT_LT(worst_blend, 1e-5);
  // At the rest pose the exact normal is the morphed surface's: the deltas are the analytic
  // surface's at weight 1, so the two agree to the mesh's resolution; at 0.5 the linear blend of
  // a gentle bulge's deltas stays close too (its error is of second order in the turn).
  EXPECT_LT(at_full, 0.5);
  EXPECT_LT(at_half, 0.5);
}

// Sparse: a target that moves one interior vertex of a grid is stored at that vertex and the
// vertices of its one-ring (their faces' gradients change), nowhere else; at weight 0 nothing
// is active.
TEST(MorphTargets, TargetsAreStoredOnlyWhereTheyMoveTheOneRing) {
  RestMesh mesh = grid_mesh(8, -1, 1, -1, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1,
                            [](double, double) { return std::vector<double>{1.0}; });
  const uint32_t centre = 4 * 9 + 4;
  MorphTarget target;
  target.positions.assign(mesh.positions.size(), glm::vec3(0.0f));
  target.positions[centre] = glm::vec3(0.0f, 0.0f, 0.1f);
  mesh.morph_targets.push_back(target);
  const PreparedMesh prepared = prepare_rest_mesh(mesh, {}, "grid");
  ASSERT_EQ(prepared.morph_targets.size(), 1u);
  // The grid's diagonals run a-d: an interior vertex has 6 neighbours.
  const std::vector<uint32_t> expected = {centre - 10, centre - 9, centre - 1, centre,
                                          centre + 1,  centre + 9, centre + 10};
  EXPECT_EQ(prepared.morph_targets[0].vertex, expected);
  EXPECT_FALSE(morph_active(prepared.morph_targets, std::vector<float>{0.0f}));
  EXPECT_TRUE(morph_active(prepared.morph_targets, std::vector<float>{0.5f}));
  // The tip rises by 0.1 over a face width of 0.25: the slope's derivative there is 0.1 / 0.25 in
  // the area-weighted mean of its faces' gradients (zero by symmetry at the centre itself).
  const PreparedMorphTarget& t = prepared.morph_targets[0];
  EXPECT_NEAR(glm::length(t.d_t1[3]) + glm::length(t.d_t2[3]), 0.0, 1e-6);  // the centre
}

}  // namespace
}  // namespace skinray

namespace skinray {
namespace {

// Morphs apply to unskinned meshes too (three.js's animals: morph-only animation): the part is
// placed rigidly by its node's world matrix after the morph, and its exact normal is the rigid
// turn of the morphed surface's.
TEST(MorphTargets, UnskinnedMeshesMorphToo) {
  RestMesh mesh = testing::grid_mesh(32, -1, 1, -1, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0,
                                     [](double, double) { return std::vector<double>{}; });
  MorphTarget target;
  for (const glm::vec3& p : mesh.positions)
    target.positions.push_back(glm::vec3(0.0f, 0.0f, 0.2f * std::sin(2.0f * p.x)));
  mesh.morph_targets.push_back(target);
  Character character;
  character.name = "sheet";
  character.source = "generated";
  Node node;
  node.rest.translation = glm::dvec3(1.0, 2.0, 3.0);
  node.rest.rotation = glm::angleAxis(glm::radians(40.0), glm::dvec3(0.0, 1.0, 0.0));
  node.morph_weights = {0.5f};
  character.nodes.push_back(node);
  Part part;
  part.node = 0;
  part.mesh = mesh;
  character.parts.push_back(part);
  const PreparedCharacter prepared = prepare_character(character);
  const std::vector<NormalMethod> methods = {NormalMethod::kExact};
  const PosedCharacter posed = pose_at(prepared, -1, 0.0, methods);
  const glm::dmat4 world = local_matrix(node.rest);
  double worst_position = 0.0, worst_normal = 0.0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::dvec3 rest(mesh.positions[v]);
    const glm::dvec3 expected =
        glm::dvec3(world * glm::dvec4(rest + 0.5 * glm::dvec3(target.positions[v]), 1.0));
    worst_position = std::max(worst_position, glm::length(posed.world_position(0, v) - expected));
    if (std::abs(rest.x) > 0.95 || std::abs(rest.y) > 0.95) continue;
    // z = 0.1 sin(2x): normal (-0.2 cos(2x), 0, 1), turned by the node.
    const glm::dvec3 normal(-0.2 * std::cos(2.0 * rest.x), 0.0, 1.0);
    worst_normal = std::max(worst_normal, angle_rad(normal_at(posed, NormalMethod::kExact, v),
                                                    glm::dmat3(world) * normal));
  }
  EXPECT_LT(worst_position, 1e-5);
  EXPECT_LT(worst_normal, glm::radians(0.05));
}

// The limit-surface reference is built from the un-morphed mesh: with active weights it is
// refused, naming the part, rather than measured against the wrong surface.
TEST(MorphTargets, TheLimitReferenceIsRefusedWhileWeightsAreActive) {
  Character bulge = make_builtin_character("bulge", 16);
  PreparedCharacter prepared = prepare_character(bulge);
  prepared.limit_parts = prepared.parts;  // stands in for a limit surface here
  const std::vector<NormalMethod> methods = {NormalMethod::kExact, NormalMethod::kLimit};
  EXPECT_NO_THROW(pose_at(prepared, 0, 0.0, methods));  // weight 0 at 0 s
  try {
    pose_at(prepared, 0, 1.0, methods);
    ADD_FAILURE() << "posed the limit with an active morph";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not follow morph targets"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace skinray

namespace skinray {
namespace {

// A target that tears apart copies welded at rest (lips, eyelids): the sheet's upper half and
// lower half share their seam's positions and weights, the target tilts the upper half only.
// Each copy's derivative comes from its own faces: at weight 1 the upper copies' exact normal is
// the tilted plane's and the lower copies' the flat one's, not their average.
TEST(MorphTargets, CopiesTheTargetTearsApartKeepTheirOwnSide) {
  const auto one = [](double, double) { return std::vector<double>{1.0}; };
  RestMesh upper = grid_mesh(8, -1, 1, 0, 1, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, one);
  const RestMesh lower = grid_mesh(8, -1, 1, -1, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, one);
  const uint32_t base = static_cast<uint32_t>(upper.positions.size());
  MorphTarget tilt;
  for (const glm::vec3& p : upper.positions)
    tilt.positions.push_back({0.0f, 0.0f, 0.2f * p.y + 0.1f});
  for (std::size_t v = 0; v < lower.positions.size(); ++v) {
    upper.positions.push_back(lower.positions[v]);
    upper.joints.push_back(0), upper.weights.push_back(1.0f);
    tilt.positions.push_back(glm::vec3(0.0f));
  }
  for (const glm::uvec3& t : lower.triangles) upper.triangles.push_back(t + glm::uvec3(base));
  upper.morph_targets.push_back(tilt);
  Character character = matrix_rig(upper, {glm::dmat4(1.0)});
  character.nodes.back().morph_weights = {1.0f};
  const PreparedCharacter prepared = prepare_character(character);
  const std::vector<NormalMethod> methods = {NormalMethod::kExact};
  const PosedCharacter posed = pose_at(prepared, -1, 0.0, methods);
  const PreparedMesh& mesh = prepared.parts[0];
  std::size_t seam_copies = 0;
  double worst_upper = 0.0, worst_lower = 0.0;
  for (std::size_t v = 0; v < mesh.vertex_count; ++v) {
    if (mesh.y[v] != 0.0f || std::abs(mesh.x[v]) > 0.8f) continue;  // the seam, inside
    ++seam_copies;
    const glm::dvec3 n = normal_at(posed, NormalMethod::kExact, v);
    if (v < base)
      worst_upper = std::max(worst_upper, angle_rad(n, {0.0, -0.2, 1.0}));
    else
      worst_lower = std::max(worst_lower, angle_rad(n, {0.0, 0.0, 1.0}));
  }
  EXPECT_EQ(seam_copies, 2u * 7u);  // both copies of the seam's inner vertices
  EXPECT_LT(worst_upper, 1e-5);
  EXPECT_LT(worst_lower, 1e-5);
}

}  // namespace
}  // namespace skinray

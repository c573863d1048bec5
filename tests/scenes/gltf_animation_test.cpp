// Animations read from a written file, then sampled (skinning/animation.h) at chosen times
// against values computed by hand; and the two-level hierarchy posed by hand.
#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "scenes/gltf_loader.h"
#include "skinning/animation.h"
#include "skinning/posing.h"
#include "tests/scenes/gltf_model.h"

namespace skinray {
namespace {

using test::GltfFile;
using test::kFloat;

void expect_near4(glm::dvec4 actual, glm::dvec4 expected, double tolerance = 1e-6) {
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(actual[i], expected[i], tolerance) << "component " << i;
}

// One animation "moves" with four channels on the joints, each a different sampler type.
GltfFile model_with_animation() {
  GltfFile file = test::make_two_bone_model();
  const int step_times = file.add_data(std::vector<float>{0, 1, 2}, kFloat, "SCALAR");
  const int step_values =
      file.add_data(std::vector<float>{0, 0, 0, 1, 2, 3, 4, 5, 6}, kFloat, "VEC3");
  const int linear_times = file.add_data(std::vector<float>{1, 3}, kFloat, "SCALAR");
  const int linear_values = file.add_data(std::vector<float>{0, 0, 0, 2, 4, -2}, kFloat, "VEC3");
  // Rotation from identity to 90 degrees about z, stored as normalized shorts (allowed).
  const int rotation_values = file.add_data(
      std::vector<int16_t>{0, 0, 0, 32767, 0, 0, 23170, 23170}, test::kShort, "VEC4", true);
  // CUBICSPLINE translation over [0, 2]: per key (in-tangent, value, out-tangent).
  const int cubic_times = file.add_data(std::vector<float>{0, 2}, kFloat, "SCALAR");
  const int cubic_values =
      file.add_data(std::vector<float>{9, 9, 9, 0, 0, 0, 1, 0, 0,   // key 0: in (unused), v0, out0
                                       0, 3, 0, 2, 0, 0, 9, 9, 9},  // key 1: in1, v1, out (unused)
                    kFloat, "VEC3");
  // CUBICSPLINE rotation with zero tangents from identity to 180 degrees about z.
  const int cubic_rotation = file.add_data(
      std::vector<float>{0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0},
      kFloat, "VEC4");
  file.doc["animations"] = {
      {{"name", "moves"},
       {"samplers",
        {{{"input", step_times}, {"output", step_values}, {"interpolation", "STEP"}},
         {{"input", linear_times}, {"output", linear_values}},
         {{"input", linear_times}, {"output", rotation_values}, {"interpolation", "LINEAR"}},
         {{"input", cubic_times}, {"output", cubic_values}, {"interpolation", "CUBICSPLINE"}},
         {{"input", cubic_times}, {"output", cubic_rotation}, {"interpolation", "CUBICSPLINE"}}}},
       {"channels",
        {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "scale"}}}},
         {{"sampler", 1}, {"target", {{"node", 2}, {"path", "translation"}}}},
         {{"sampler", 2}, {"target", {{"node", 1}, {"path", "rotation"}}}},
         {{"sampler", 3}, {"target", {{"node", 3}, {"path", "translation"}}}},
         {{"sampler", 4}, {"target", {{"node", 3}, {"path", "rotation"}}}}}}}};
  return file;
}

class GltfAnimation : public ::testing::Test {
 protected:
  void SetUp() override {
    model_with_animation().write_gltf(dir / "anim.gltf");
    character = load_gltf(dir / "anim.gltf");
    ASSERT_EQ(character.animations.size(), 1u);
    ASSERT_EQ(character.animations[0].channels.size(), 5u);
  }
  const AnimationChannel& channel(int i) const { return character.animations[0].channels[i]; }
  test::TempDir dir;
  Character character;
};

TEST_F(GltfAnimation, ChannelsAreReadAsStored) {
  EXPECT_EQ(character.animations[0].name, "moves");
  EXPECT_DOUBLE_EQ(character.animations[0].end_time(), 3.0);
  EXPECT_EQ(channel(0).node, 2);
  EXPECT_EQ(channel(0).path, AnimatedPath::kScale);
  EXPECT_EQ(channel(0).interpolation, Interpolation::kStep);
  EXPECT_EQ(channel(0).times, (std::vector<float>{0, 1, 2}));
  EXPECT_EQ(channel(0).values[1], glm::vec4(1, 2, 3, 0));
  EXPECT_EQ(channel(1).interpolation, Interpolation::kLinear);
  EXPECT_EQ(channel(1).path, AnimatedPath::kTranslation);
  EXPECT_EQ(channel(2).path, AnimatedPath::kRotation);
  // Normalized shorts decode to 23170/32767 = 0.70711 each; keys are renormalized to unit
  // length, which here is sqrt(1/2) exactly.
  EXPECT_NEAR(channel(2).values[1].z, std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(channel(2).values[1].w, std::sqrt(0.5), 1e-7);
  EXPECT_EQ(channel(2).values[0], glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(channel(3).interpolation, Interpolation::kCubicSpline);
  ASSERT_EQ(channel(3).values.size(), 6u);  // 3 per key
  EXPECT_EQ(channel(3).values[3], glm::vec4(0, 3, 0, 0));
  EXPECT_EQ(channel(3).node, 3);
}

TEST_F(GltfAnimation, StepHoldsThePreviousKey) {
  expect_near4(sample_channel(channel(0), -1.0), {0, 0, 0, 0});
  expect_near4(sample_channel(channel(0), 0.5), {0, 0, 0, 0});
  expect_near4(sample_channel(channel(0), 1.5), {1, 2, 3, 0});
  expect_near4(sample_channel(channel(0), 2.0), {4, 5, 6, 0});
  expect_near4(sample_channel(channel(0), 7.0), {4, 5, 6, 0});
}

TEST_F(GltfAnimation, LinearInterpolatesAndClamps) {
  expect_near4(sample_channel(channel(1), 2.0), {1, 2, -1, 0});
  expect_near4(sample_channel(channel(1), 1.5), {0.5, 1, -0.5, 0});
  expect_near4(sample_channel(channel(1), 0.0), {0, 0, 0, 0});  // before the first key
  expect_near4(sample_channel(channel(1), 5.0), {2, 4, -2, 0});
  // Halfway from identity to 90 degrees about z: 45 degrees, (0, 0, sin 22.5, cos 22.5).
  expect_near4(sample_channel(channel(2), 2.0), {0, 0, std::sin(M_PI / 8), std::cos(M_PI / 8)},
               1e-4);
}

TEST_F(GltfAnimation, CubicSplineScalesTangentsByTheKeyInterval) {
  // p(s) = h00 v0 + h10 d m0 + h01 v1 + h11 d m1 with d = 2, m0 = out0 = (1,0,0),
  // m1 = in1 = (0,3,0), v0 = 0, v1 = (2,0,0).
  // s = 1/2: h00 = 1/2, h10 = 1/8, h01 = 1/2, h11 = -1/8 -> (0.25 + 1, -0.75, 0).
  expect_near4(sample_channel(channel(3), 1.0), {1.25, -0.75, 0, 0});
  // s = 1/4: h10 = 9/64, h01 = 5/32, h11 = -3/64 -> (2 * 9/64 + 2 * 5/32, 2 * 3 * -3/64, 0).
  expect_near4(sample_channel(channel(3), 0.5), {0.59375, -0.28125, 0, 0});
  expect_near4(sample_channel(channel(3), 2.0), {2, 0, 0, 0});
  expect_near4(sample_channel(channel(3), -3.0), {0, 0, 0, 0});
  // Rotation: (identity + 180 degrees about z) / 2 = (0, 0, 1/2, 1/2), normalized.
  expect_near4(sample_channel(channel(4), 1.0), {0, 0, std::sqrt(0.5), std::sqrt(0.5)});
}

TEST_F(GltfAnimation, LocalTransformsCarryTheSampledValues) {
  const std::vector<NodeTransform> local = sample_local_transforms(character, 0, 1.5);
  ASSERT_EQ(local.size(), 4u);
  EXPECT_NEAR(local[2].scale.y, 2.0, 1e-12);        // STEP key 1
  EXPECT_NEAR(local[2].translation.x, 0.5, 1e-6);   // LINEAR
  EXPECT_NEAR(local[0].translation.x, 5.0, 1e-12);  // unanimated: rest
  const std::vector<NodeTransform> rest = sample_local_transforms(character, -1, 0.0);
  EXPECT_EQ(rest[2].scale, glm::dvec3(2.0));
}

void expect_posed(const Vec3Soa& posed, const std::vector<float>& expected) {
  ASSERT_EQ(posed.size() * 3, expected.size());
  for (std::size_t v = 0; v < posed.size(); ++v)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(posed[v][c], expected[3 * v + c], 1e-5) << "vertex " << v << " axis " << c;
}

// Two-level hierarchy, non-identity parent, the skinned node's own transform ignored,
// the rigid triangle placed by its node: every posed vertex against the header's hand values.
TEST(GltfPose, TwoLevelHierarchyMatchesHandComputedVertices) {
  test::TempDir dir;
  test::make_two_bone_model().write_gltf(dir / "pose.gltf");
  const Character character = load_gltf(dir / "pose.gltf");
  // Welded as the hand values are indexed (without NORMAL the quad would be flat shaded, one
  // vertex per corner).
  const PreparedCharacter prepared =
      prepare_character(character, PrepareOptions{.smooth_missing_normals = true});
  const FramePose pose = sample_frame_pose(character, -1, 0.0);
  const std::array<NormalMethod, 2> methods = {NormalMethod::kExact, NormalMethod::kRecomputed};
  const PosedCharacter posed = pose_character(prepared, pose, methods);
  ASSERT_EQ(posed.parts.size(), 2u);
  expect_posed(posed.world_positions(0), test::kQuadPosedByHand);
  expect_posed(posed.world_positions(1), test::kTrianglePosedByHand);
  // The rigid triangle's normal (0,0,1) stays (0,0,1) under a rotation about z.
  const Vec3Soa& n = posed.parts[1].normals[method_index(NormalMethod::kExact)];
  ASSERT_EQ(n.size(), 3u);
  EXPECT_NEAR(n[0].z, 1.0f, 1e-6);
  EXPECT_NEAR(posed.world_bounds().lo.x, -2.0f, 1e-5);
  EXPECT_NEAR(posed.world_bounds().hi.z, 2.0f, 1e-5);
}

// With the animation at t = 3: upper joint rotated 90 degrees about z (its rest rotation is
// replaced), the lower joint translated by (2,4,-2) and scaled by (4,5,6) (STEP, last key).
TEST(GltfPose, AnimatedHierarchyMatchesHandComputedVertex) {
  test::TempDir dir;
  model_with_animation().write_gltf(dir / "anim.gltf");
  const Character character = load_gltf(dir / "anim.gltf");
  const PreparedCharacter prepared = prepare_character(character);
  const FramePose pose = sample_frame_pose(character, 0, 3.0);
  const std::array<NormalMethod, 1> methods = {NormalMethod::kExact};
  const PosedCharacter posed = pose_character(prepared, pose, methods);
  // Vertex 3 (1,2,0), bone 1 only: T(-1,-1,0) -> (0,1,0); S(4,5,6) -> (0,5,0);
  // T(2,4,-2) -> (2,9,-2); R90z -> (-9,2,-2); T(1,0,0) -> (-8,2,-2).
  // (upper's rotation at t=3 is the last key, 23170/32767 ~ 90 degrees after normalizing.)
  const Vec3Soa p = posed.world_positions(0);
  EXPECT_NEAR(p[3].x, -8.0f, 1e-4);
  EXPECT_NEAR(p[3].y, 2.0f, 1e-4);
  EXPECT_NEAR(p[3].z, -2.0f, 1e-4);
  // Vertex 2 (2,0,0), bone 0 only: T(-1,0,0) -> (1,0,0); R90z -> (0,1,0); T -> (1,1,0).
  EXPECT_NEAR(p[2].x, 1.0f, 1e-4);
  EXPECT_NEAR(p[2].y, 1.0f, 1e-4);
}

}  // namespace
}  // namespace skinray

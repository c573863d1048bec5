// Time as glTF defines it, through a written file and load_character: a clip runs from 0 to its
// last key, every channel clamps to its own first and last keys, so a time before the first key
// is valid and poses as that key; a time past the end is refused naming [0, end]; a clip of one
// key per channel is a pose.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scenes/character_request.h"
#include "skinning/animation.h"
#include "skinning/base/input_error.h"
#include "skinning/error_over_time.h"
#include "skinning/posing.h"
#include "skinning/worst_time.h"
#include "tests/scenes/gltf_model.h"

namespace skinray {
namespace {

using test::GltfFile;
using test::kFloat;

// xyzw of a rotation about +z.
std::vector<float> z_rotation(double degrees) {
  const double half = 0.5 * degrees * M_PI / 180.0;
  return {0.0f, 0.0f, float(std::sin(half)), float(std::cos(half))};
}

std::vector<float> joined(std::initializer_list<std::vector<float>> parts) {
  std::vector<float> all;
  for (const std::vector<float>& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

// The two-bone model (gltf_model.h) with three clips:
// - "late": the upper joint's rotation keyed 90 -> 0 -> 45 degrees about z at 0.5, 1, 2 s (its
//   first key is its rest rotation), the lower joint's translation keyed (0,1,0) -> (0,3,0) at
//   1, 1.5 s (fewer, later keys; its first key is its rest translation). Before 0.5 s the quad
//   is posed as at rest: gltf_model.h's hand values.
// - "pose": one key per channel, at 0 (the upper joint at 0 degrees).
// - "held": one key per channel, at 0.7 s (the upper joint at 0 degrees).
GltfFile model_with_late_clips() {
  GltfFile file = test::make_two_bone_model();
  const int rotation_times = file.add_data(std::vector<float>{0.5f, 1.0f, 2.0f}, kFloat, "SCALAR");
  const int rotations =
      file.add_data(joined({z_rotation(90), z_rotation(0), z_rotation(45)}), kFloat, "VEC4");
  const int translation_times = file.add_data(std::vector<float>{1.0f, 1.5f}, kFloat, "SCALAR");
  const int translations = file.add_data(std::vector<float>{0, 1, 0, 0, 3, 0}, kFloat, "VEC3");
  const int at_zero = file.add_data(std::vector<float>{0.0f}, kFloat, "SCALAR");
  const int at_late = file.add_data(std::vector<float>{0.7f}, kFloat, "SCALAR");
  const int one_rotation = file.add_data(z_rotation(0), kFloat, "VEC4");
  const int one_translation = file.add_data(std::vector<float>{0, 1, 0}, kFloat, "VEC3");
  const auto pose_clip = [&](const std::string& name, int times) {
    return nlohmann::json{{"name", name},
                          {"samplers",
                           {{{"input", times}, {"output", one_rotation}},
                            {{"input", times}, {"output", one_translation}}}},
                          {"channels",
                           {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}},
                            {{"sampler", 1}, {"target", {{"node", 2}, {"path", "translation"}}}}}}};
  };
  file.doc["animations"] = {
      {{"name", "late"},
       {"samplers",
        {{{"input", rotation_times}, {"output", rotations}},
         {{"input", translation_times}, {"output", translations}}}},
       {"channels",
        {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}},
         {{"sampler", 1}, {"target", {{"node", 2}, {"path", "translation"}}}}}}},
      pose_clip("pose", at_zero),
      pose_clip("held", at_late)};
  return file;
}

class ClipTime : public ::testing::Test {
 protected:
  void SetUp() override { model_with_late_clips().write_gltf(dir / "late.gltf"); }

  LoadedCharacter load(const std::string& anim, std::optional<double> time,
                       TimeRule rule = TimeRule::kWorst) const {
    CharacterRequest request;
    request.model = (dir / "late.gltf").string();
    request.anim = anim;
    request.time = time;
    request.time_rule = rule;
    request.smooth_missing_normals = true;  // a smooth quad: its approximations have errors
    return load_character(request);
  }
  // The refusal's message of loading `anim` at `time` ("" when it loads).
  std::string refusal(const std::string& anim, double time) const {
    try {
      load(anim, time);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  test::TempDir dir;
};

Vec3Soa posed_quad(const LoadedCharacter& loaded, double time) {
  const PreparedCharacter prepared = prepare_character(loaded.character, loaded.prepare_options);
  const std::array<NormalMethod, 1> methods = {NormalMethod::kExact};
  return pose_at(prepared, loaded.animation, time, methods).world_positions(0);
}

TEST_F(ClipTime, AClipRunsFromZeroToItsLastKey) {
  const LoadedCharacter loaded = load("late", 1.0);
  const Animation& late = loaded.character.animations[loaded.animation];
  EXPECT_EQ(late.first_key_time(), 0.5);
  EXPECT_EQ(late.end_time(), 2.0);
}

TEST_F(ClipTime, ATimeBeforeTheFirstKeyIsAcceptedAndPosesAsTheFirstKey) {
  const LoadedCharacter loaded = load("late", 0.1);
  EXPECT_EQ(loaded.time, 0.1);
  EXPECT_EQ(loaded.time_rule, TimeRule::kGiven);
  EXPECT_EQ(load("late", 0.0).time, 0.0);
  // Every channel holds its first key: the rotation's (90 degrees, the rest one) and the
  // translation's (its first key at 1 s, also the rest one), so the quad is gltf_model.h's.
  const Vec3Soa before = posed_quad(loaded, 0.1);
  ASSERT_EQ(before.size() * 3, test::kQuadPosedByHand.size());
  for (std::size_t v = 0; v < before.size(); ++v)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(before[v][c], test::kQuadPosedByHand[3 * v + c], 1e-5) << v << " " << c;
  // ... exactly as at the first key, and not as later in the clip.
  const Vec3Soa at_first_key = posed_quad(loaded, 0.5);
  for (std::size_t v = 0; v < before.size(); ++v)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(before[v][c], at_first_key[v][c]) << v << " " << c;
  EXPECT_GT(posed_quad(loaded, 2.0)[3].y - before[3].y, 3.0f);  // R45 (0,5,0): y = 3.54
}

TEST_F(ClipTime, EachChannelClampsToItsOwnKeysAtBothEnds) {
  const LoadedCharacter loaded = load("late", 1.0);
  const Character& character = loaded.character;
  const auto upper_z = [&](double t) {
    return sample_local_transforms(character, loaded.animation, t)[1].rotation.z;
  };
  const auto lower_y = [&](double t) {
    return sample_local_transforms(character, loaded.animation, t)[2].translation.y;
  };
  const double s22 = std::sin(M_PI / 8);            // 45 degrees about z: z = sin 22.5 degrees
  EXPECT_NEAR(upper_z(0.0), std::sqrt(0.5), 1e-7);  // before both first keys
  EXPECT_NEAR(lower_y(0.0), 1.0, 1e-7);
  EXPECT_NEAR(upper_z(0.75), s22, 1e-6);  // the rotation runs, the translation holds its first
  EXPECT_NEAR(lower_y(0.75), 1.0, 1e-7);
  EXPECT_NEAR(lower_y(1.25), 2.0, 1e-6);                        // both run
  EXPECT_NEAR(upper_z(1.75), std::sin(0.75 * M_PI / 8), 1e-6);  // the translation holds its last
  EXPECT_NEAR(lower_y(1.75), 3.0, 1e-7);
  EXPECT_NEAR(upper_z(2.0), s22, 1e-6);
  EXPECT_NEAR(lower_y(2.0), 3.0, 1e-7);
}

TEST_F(ClipTime, ATimePastTheEndOrBeforeZeroIsRefusedNamingTheRange) {
  EXPECT_EQ(load("late", 2.0).time, 2.0);
  const std::string past = refusal("late", 2.5);
  EXPECT_NE(past.find("--time 2.5 is outside animation 'late' (0 to 2 s)"), std::string::npos)
      << past;
  const std::string negative = refusal("late", -0.1);
  EXPECT_NE(negative.find("is outside animation 'late' (0 to 2 s)"), std::string::npos) << negative;
}

TEST_F(ClipTime, OneKeyPerChannelIsAPoseAtZero) {
  const LoadedCharacter pose = load("pose", 0.0);
  const Animation& clip = pose.character.animations[pose.animation];
  EXPECT_EQ(clip.end_time(), 0.0);
  EXPECT_EQ(pose.time, 0.0);
  EXPECT_NE(refusal("pose", 0.1).find("(0 to 0 s)"), std::string::npos);
  EXPECT_EQ(evenly_spaced_times(clip, 4), (std::vector<double>{0, 0, 0, 0}));
  EXPECT_EQ(most_bent_time(pose.character, pose.animation), 0.0);
  // The default --time worst: searched once, at 0, with the error posing there gives.
  LoadedCharacter worst = load("pose", std::nullopt);
  const PreparedCharacter prepared = prepare_character(worst.character, worst.prepare_options);
  resolve_worst_time(worst, prepared);
  EXPECT_EQ(worst.time_rule, TimeRule::kWorst);
  EXPECT_EQ(worst.time, 0.0);
  const WorstTime search =
      worst_error_time(prepared, worst.animation, NormalMethod::kEq2, SkinningModel::kLinearBlend);
  EXPECT_EQ(search.poses, 1);
  const std::array<NormalMethod, 2> methods = {NormalMethod::kExact, NormalMethod::kEq2};
  EXPECT_DOUBLE_EQ(search.error_deg, area_weighted_error_deg(
                                         prepared, pose_at(prepared, worst.animation, 0.0, methods),
                                         NormalMethod::kEq2));
}

TEST_F(ClipTime, OneKeyPerChannelLaterIsThePoseAtEveryTimeFromZero) {
  const LoadedCharacter held = load("held", 0.0);
  EXPECT_NEAR(held.character.animations[held.animation].end_time(), 0.7, 1e-7);
  const Vec3Soa at_zero = posed_quad(held, 0.0), at_key = posed_quad(held, 0.7);
  for (std::size_t v = 0; v < at_zero.size(); ++v)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(at_zero[v][c], at_key[v][c]) << v << " " << c;
  // The upper joint at 0 degrees instead of its rest 90: vertex 2 (2,0,0) on bone 0 only,
  // T(1,0,0) T(-1,0,0) (2,0,0) = (2,0,0).
  EXPECT_NEAR(at_zero[2].x, 2.0f, 1e-5);
  EXPECT_NEAR(at_zero[2].y, 0.0f, 1e-5);
  // --time worst searches [0, 0.7] and, every time a tie, keeps the earliest: 0.
  LoadedCharacter worst = load("held", std::nullopt);
  const PreparedCharacter prepared = prepare_character(worst.character, worst.prepare_options);
  resolve_worst_time(worst, prepared);
  EXPECT_EQ(worst.time, 0.0);
}

}  // namespace
}  // namespace skinray

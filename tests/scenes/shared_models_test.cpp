// The real characters in shared/models (skipped when the folder is absent): the figures of
// its MANIFEST.md, finite posed bounds that move with time, and SimpleSkin posed by hand.
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "scenes/gltf_loader.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

const std::filesystem::path kModels = SKINRAY_SHARED_MODELS;

#define SKIP_WITHOUT_MODELS()                  \
  if (!std::filesystem::is_directory(kModels)) \
  GTEST_SKIP() << "shared models folder " << kModels << " is absent; real-file tests skipped"

struct AnimationFigure {
  std::string name;
  double duration;
};

// MANIFEST.md, row by row.
struct ManifestRow {
  std::string file;
  std::size_t meshes, primitives;
  std::vector<std::size_t> joints_per_skin;  // one entry per skin
  std::size_t vertices, triangles;
  bool normals, indexed;
  std::vector<AnimationFigure> animations;
};

std::vector<ManifestRow> manifest() {
  return {
      {"RiggedSimple.glb", 1, 1, {2}, 160, 188, true, true, {{"", 2.08}}},
      {"RiggedFigure.glb", 1, 1, {19}, 370, 256, true, true, {{"", 1.25}}},
      {"CesiumMan.glb", 1, 1, {19}, 3273, 4672, true, true, {{"", 2.00}}},
      {"Fox.glb",
       1,
       1,
       {24},
       1728,
       576,
       false,
       false,
       {{"Survey", 3.42}, {"Walk", 0.71}, {"Run", 1.16}}},
      {"SimpleSkin.gltf", 1, 1, {2}, 10, 8, false, true, {{"", 5.50}}},
      {"RecursiveSkeletons.glb",
       1,
       1,
       std::vector<std::size_t>(84, 10),
       40,
       76,
       false,
       true,
       {{"Track0", 2.00}}},
      // The MANIFEST cuts the animation list after "T"; the rest are the file's names.
      {"RobotExpressive.glb",
       14,
       19,
       {43, 43},
       7214,
       3237,
       true,
       true,
       {{"Dance", 3.33},
        {"Death", 0.96},
        {"Idle", 3.33},
        {"Jump", 0.71},
        {"No", 1.67},
        {"Punch", 0.83},
        {"Running", 0.96},
        {"Sitting", 0.42},
        {"Standing", 0.42},
        {"ThumbsUp", 1.58},
        {"Walking", 0.96},
        {"WalkJump", 0.83},
        {"Wave", 1.83},
        {"Yes", 1.67}}},
  };
}

void PrintTo(const ManifestRow& row, std::ostream* out) {
  *out << row.file;
}

class SharedModel : public ::testing::TestWithParam<ManifestRow> {};

TEST_P(SharedModel, MatchesTheManifest) {
  SKIP_WITHOUT_MODELS();
  const ManifestRow& row = GetParam();
  const Character c = load_gltf(kModels / row.file);
  std::set<int> meshes;
  std::set<std::pair<int, int>> primitives;
  std::size_t vertices = 0, triangles = 0;
  bool all_normals = true, all_indexed = true;
  for (const Part& part : c.parts) {
    meshes.insert(part.source_mesh);
    if (!primitives.insert({part.source_mesh, part.source_primitive}).second) continue;
    vertices += part.mesh.positions.size();
    triangles += part.mesh.triangles.size();
    all_normals &= !part.mesh.normals.empty();
  }
  for (const std::string& note : c.notes) all_indexed &= note.find("not indexed") == note.npos;
  EXPECT_EQ(meshes.size(), row.meshes);
  EXPECT_EQ(primitives.size(), row.primitives);
  EXPECT_EQ(vertices, row.vertices);
  EXPECT_EQ(triangles, row.triangles);
  EXPECT_EQ(all_normals, row.normals);
  EXPECT_EQ(all_indexed, row.indexed);
  ASSERT_EQ(c.skins.size(), row.joints_per_skin.size());
  for (std::size_t s = 0; s < c.skins.size(); ++s)
    EXPECT_EQ(c.skins[s].joints.size(), row.joints_per_skin[s]) << "skin " << s;
  ASSERT_EQ(c.animations.size(), row.animations.size());
  for (std::size_t a = 0; a < c.animations.size(); ++a) {
    EXPECT_EQ(c.animations[a].name, row.animations[a].name);
    EXPECT_NEAR(c.animations[a].end_time(), row.animations[a].duration, 0.005)
        << row.animations[a].name;
  }
}

// Two times of the first animation: bounds finite, and they differ (the character moves).
TEST_P(SharedModel, PosedBoundsAreFiniteAndChangeWithTime) {
  SKIP_WITHOUT_MODELS();
  const ManifestRow& row = GetParam();
  const Character c = load_gltf(kModels / row.file);
  ASSERT_FALSE(c.animations.empty());
  const PreparedCharacter prepared = prepare_character(c);
  const Animation& animation = c.animations[0];
  const std::array<NormalMethod, 2> methods = {NormalMethod::kExact, NormalMethod::kEq3};
  std::array<PosedCharacter, 2> posed;
  const std::array<double, 2> times = {
      animation.first_key_time() + 0.25 * (animation.end_time() - animation.first_key_time()),
      animation.first_key_time() + 0.6 * (animation.end_time() - animation.first_key_time())};
  for (int i = 0; i < 2; ++i) {
    posed[i] = pose_character(prepared, sample_frame_pose(c, 0, times[i]), methods);
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(std::isfinite(posed[i].bounds.lo[k]));
      EXPECT_TRUE(std::isfinite(posed[i].bounds.hi[k]));
      EXPECT_LT(posed[i].bounds.lo[k], posed[i].bounds.hi[k] + 1e-6f);
    }
    for (const PosedPart& part : posed[i].parts)
      for (std::size_t v = 0; v < part.positions.size(); ++v) {
        const glm::vec3 n = part.normals[method_index(NormalMethod::kExact)][v];
        ASSERT_NEAR(glm::length(n), 1.0f, 1e-3f) << row.file << " vertex " << v;
      }
  }
  const Bounds b0 = posed[0].world_bounds(), b1 = posed[1].world_bounds();
  const float change = glm::length(b0.lo - b1.lo) + glm::length(b0.hi - b1.hi);
  EXPECT_GT(change, 1e-4f) << row.file << ": bounds at t=" << times[0] << " and t=" << times[1];
}

INSTANTIATE_TEST_SUITE_P(Manifest, SharedModel, ::testing::ValuesIn(manifest()),
                         [](const auto& info) {
                           std::string name = info.param.file;
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

TEST(SharedModels, RobotExpressiveNotesSquareNormalizedHandWeights) {
  SKIP_WITHOUT_MODELS();
  const Character c = load_gltf(kModels / "RobotExpressive.glb");
  bool noted = false;
  for (const std::string& note : c.notes) {
    noted |= note.find("weights whose squares sum to one") != note.npos;
    EXPECT_EQ(note.find("morph"), note.npos) << note;  // its targets are read
  }
  EXPECT_TRUE(noted);
  // Preparation normalizes the sums: every prepared vertex's weights sum to one.
  const PreparedCharacter prepared = prepare_character(c);
  for (const PreparedMesh& mesh : prepared.parts)
    for (std::size_t v = 0; v < mesh.vertex_count; ++v) {
      double sum = 0.0;
      for (int k = 0; k < mesh.influence_count; ++k) sum += mesh.weight[k * mesh.vertex_count + v];
      ASSERT_NEAR(sum, 1.0, 1e-5);
    }
}

// SimpleSkin.gltf, from its JSON: joints nodes 1 (T(0,1,0)) and 2 (child of 1, rotation
// animated about z; key 2 at t = 1.0 s is 90 degrees), both inverse bind matrices
// T(-0.5,-1,0). So M0 = T(-0.5,0,0) and M1 = T(0,1,0) R(t) T(-0.5,-1,0).
TEST(SharedModels, SimpleSkinPosedVerticesMatchHandValues) {
  SKIP_WITHOUT_MODELS();
  const Character c = load_gltf(kModels / "SimpleSkin.gltf");
  const PreparedCharacter prepared = prepare_character(c);
  const std::array<NormalMethod, 1> methods = {NormalMethod::kBlended};
  struct Expected {
    int vertex;
    glm::vec3 position;
  };
  // t = 1.0 (90 degrees): vertex 0 (0,0,0) w0=1 -> (-0.5,0,0); vertex 4 (0,1,0) 0.5/0.5 ->
  // 0.5 (-0.5,1,0) + 0.5 (0,0.5,0); vertex 6 (0,1.5,0) 0.25/0.75 -> 0.25 (-0.5,1.5,0) +
  // 0.75 (-0.5,0.5,0); vertex 9 (1,2,0) w1=1 -> R(0.5,1,0) + (0,1,0) = (-1,1.5,0).
  const std::vector<Expected> at_1s = {
      {0, {-0.5f, 0, 0}}, {4, {-0.25f, 0.75f, 0}}, {6, {-0.5f, 0.75f, 0}}, {9, {-1, 1.5f, 0}}};
  // t = 0.25, halfway between keys 0 and 1, slerp: key 1 is stored as (0, 0, 0.383, 0.924),
  // a rotation by 2 atan2(0.383, 0.924) (~45.03 degrees), so halfway is atan2(0.383, 0.924).
  const double a = std::atan2(0.383, 0.924);
  const glm::vec3 v9(0.5 * std::cos(a) - 1.0 * std::sin(a), 0.5 * std::sin(a) + std::cos(a) + 1, 0);
  const std::vector<Expected> at_quarter = {{0, {-0.5f, 0, 0}}, {9, v9}};
  // t = 0 (rest): every vertex moves by -0.5 in x.
  const std::vector<Expected> at_rest = {{3, {0.5f, 0.5f, 0}}, {8, {-0.5f, 2, 0}}};
  for (const auto& [time, expected] :
       {std::pair{1.0, at_1s}, std::pair{0.25, at_quarter}, std::pair{0.0, at_rest}}) {
    const PosedCharacter posed = pose_character(prepared, sample_frame_pose(c, 0, time), methods);
    ASSERT_EQ(posed.parts.size(), 1u);
    for (const Expected& e : expected) {
      const glm::vec3 p(posed.world_position(0, e.vertex));
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(p[k], e.position[k], 2e-5f) << "t=" << time << " vertex " << e.vertex;
    }
  }
}

TEST(SharedModels, ConformanceSkinFilesAllLoadAndPose) {
  SKIP_WITHOUT_MODELS();
  std::size_t loaded = 0;
  for (const char* folder : {"Animation_Skin", "Animation_SkinType"}) {
    for (const auto& entry : std::filesystem::directory_iterator(kModels / folder)) {
      if (entry.path().extension() != ".gltf") continue;
      SCOPED_TRACE(entry.path().filename().string());
      const Character c = load_gltf(entry.path());
      EXPECT_FALSE(c.parts.empty());
      EXPECT_FALSE(c.skins.empty());
      const PreparedCharacter prepared = prepare_character(c);
      const std::array<NormalMethod, 1> methods = {NormalMethod::kExact};
      const PosedCharacter posed = pose_character(
          prepared, sample_frame_pose(c, c.animations.empty() ? -1 : 0, 0.5), methods);
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(posed.bounds.hi[k]));
      ++loaded;
    }
  }
  EXPECT_EQ(loaded, 16u);
}

// Animation_SkinType_01 and _02 store normalized unsigned byte and short weights; they are the
// same model as _00 (float), so the decoded weights agree to the storage precision.
TEST(SharedModels, SkinTypeWeightEncodingsAgree) {
  SKIP_WITHOUT_MODELS();
  const auto folder = kModels / "Animation_SkinType";
  const Character reference = load_gltf(folder / "Animation_SkinType_00.gltf");
  for (const auto& [file, tolerance] : {std::pair{"Animation_SkinType_01.gltf", 0.5f / 255},
                                        std::pair{"Animation_SkinType_02.gltf", 0.5f / 65535}}) {
    const Character c = load_gltf(folder / file);
    const auto& expected = reference.parts[0].mesh.weights;
    const auto& actual = c.parts[0].mesh.weights;
    ASSERT_EQ(actual.size(), expected.size()) << file;
    for (std::size_t i = 0; i < actual.size(); ++i)
      EXPECT_NEAR(actual[i], expected[i], tolerance + 1e-7f) << file << " weight " << i;
  }
}

// Its head (mesh 2 'Head', three primitives, on node 13 'Head') has three named targets, zero
// default weights and a weights channel in each of its 14 animations. Only the face (primitive
// 2, 564 vertices) moves: the file's bounds of the other primitives' deltas are zero.
TEST(SharedModels, RobotExpressiveHeadHasItsThreeNamedMorphTargets) {
  SKIP_WITHOUT_MODELS();
  const Character c = load_gltf(kModels / "RobotExpressive.glb");
  ASSERT_GT(c.nodes.size(), 13u);
  const Node& head = c.nodes[13];
  EXPECT_EQ(head.name, "Head");
  EXPECT_EQ(head.morph_target_names, (std::vector<std::string>{"Angry", "Surprised", "Sad"}));
  EXPECT_EQ(head.morph_weights, (std::vector<float>{0, 0, 0}));
  std::size_t head_parts = 0;
  for (const Part& part : c.parts) {
    if (part.node != 13) {
      EXPECT_TRUE(part.mesh.morph_targets.empty()) << part.name;
      continue;
    }
    ++head_parts;
    ASSERT_EQ(part.mesh.morph_targets.size(), 3u) << part.name;
    std::array<glm::vec3, 3> hi;
    hi.fill(glm::vec3(0.0f));
    for (int t = 0; t < 3; ++t) {
      const MorphTarget& target = part.mesh.morph_targets[t];
      ASSERT_EQ(target.positions.size(), part.mesh.positions.size()) << part.name;
      EXPECT_TRUE(target.normals.empty()) << part.name;  // POSITION deltas only
      for (const glm::vec3& d : target.positions) hi[t] = glm::max(hi[t], d);
    }
    if (part.source_primitive != 2) {
      for (int t = 0; t < 3; ++t) EXPECT_EQ(hi[t], glm::vec3(0.0f)) << part.name;
      continue;
    }
    EXPECT_EQ(part.mesh.positions.size(), 564u);
    // The accessors' max, as the file states them.
    EXPECT_EQ(hi[0], glm::vec3(0.000563774083275348, 0.000204026699066162, 0.00173872464802116));
    EXPECT_EQ(hi[1], glm::vec3(0.000464619399281219, 3.88729567930568e-05, 0.00464962515980005));
    EXPECT_EQ(hi[2], glm::vec3(0.000219928027945571, 8.75115365488455e-05, 0.00212142756208777));
  }
  EXPECT_EQ(head_parts, 3u);
  ASSERT_EQ(c.animations.size(), 14u);
  for (const Animation& animation : c.animations) {
    std::size_t weights = 0;
    for (const AnimationChannel& channel : animation.channels)
      if (channel.path == AnimatedPath::kWeights) {
        ++weights;
        EXPECT_EQ(channel.node, 13) << animation.name;
        EXPECT_EQ(channel.weight_count, 3) << animation.name;
        EXPECT_EQ(channel.weights.size(), 3 * channel.times.size()) << animation.name;
      }
    EXPECT_EQ(weights, 1u) << animation.name;
  }
}

}  // namespace
}  // namespace skinray

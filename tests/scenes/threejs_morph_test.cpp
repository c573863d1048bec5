// Morph targets against three.js: the posed positions and `blended` normals of the morphing test
// files (tests/data/morph/: the built-in bulge, skinned with an active blend shape, and a
// morph-only variant where two targets blend), loaded and posed by skinray, agree with three.js's
// (tests/reference/threejs_morph_reference.mjs: its GLTFLoader and AnimationMixer, its CPU
// morph-then-skin and its shaders' normal) to float precision; so does the built-in itself.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/builtin_characters.h"
#include "scenes/gltf_loader.h"
#include "skinning/animation.h"
#include "skinning/posing.h"

namespace skinray {
namespace threejs_morph_test {  // named: the unity build joins this file with others
namespace {

namespace fs = std::filesystem;
const fs::path kSource = SKINRAY_SOURCE_DIR;
constexpr std::array<NormalMethod, 1> kBlended = {NormalMethod::kBlended};

// Float precision: positions relative to the bounding box's diagonal, normals in degrees. The
// built-in measured 6.6e-8 and 7.2e-6 (printed); the bounds leave room for the loader's rounding.
constexpr double kPositionTolerance = 1e-5, kNormalToleranceDeg = 0.01;

// One pose of one file in three.js's data.
struct ThreeCase {
  std::string file;  // relative to the repository
  int animation = -1;
  double time = 0.0;
  std::vector<float> weights;  // the mesh's morphTargetInfluences
  std::vector<glm::vec3> positions, normals;
  double diagonal = 0.0;  // of the positions' bounding box
};

std::vector<ThreeCase> three_cases() {
  std::ifstream header(kSource / "tests/reference/threejs_morph.json");
  const nlohmann::json doc = nlohmann::json::parse(header);
  std::ifstream data(kSource / "tests/reference/threejs_morph.f32", std::ios::binary);
  std::vector<float> floats;
  for (float f; data.read(reinterpret_cast<char*>(&f), sizeof f);) floats.push_back(f);
  std::vector<ThreeCase> cases;
  for (const nlohmann::json& c : doc["cases"]) {
    ThreeCase out;
    out.file = c["file"].get<std::string>();
    out.animation = c["animation"];
    out.time = c["time"];
    out.weights = c["weights"].get<std::vector<float>>();
    const std::size_t n = c["vertices"], offset = c["offset"];
    EXPECT_LE(offset + 6 * n, floats.size()) << out.file;
    if (offset + 6 * n > floats.size()) continue;
    const float* p = floats.data() + offset;
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (std::size_t v = 0; v < n; ++v) {
      out.positions.push_back({p[3 * v], p[3 * v + 1], p[3 * v + 2]});
      out.normals.push_back({p[3 * (n + v)], p[3 * (n + v) + 1], p[3 * (n + v) + 2]});
      lo = glm::min(lo, out.positions.back()), hi = glm::max(hi, out.positions.back());
    }
    out.diagonal = glm::length(glm::dvec3(hi - lo));
    cases.push_back(std::move(out));
  }
  return cases;
}

// A loaded or built character with its preparation (which points into it).
struct Prepared {
  Character character;
  PreparedCharacter prepared;
};
std::unique_ptr<Prepared> prepare(Character character) {
  auto out = std::make_unique<Prepared>();
  out->character = std::move(character);
  out->prepared = prepare_character(out->character);
  return out;
}

struct Difference {
  double position = 0.0;    // max distance over the diagonal
  double normal_deg = 0.0;  // max angle
};

double angle_deg(glm::dvec3 a, glm::dvec3 b) {
  return glm::degrees(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

// skinray's one part posed as `c` (blended normals) against three.js's.
Difference compare(const PreparedCharacter& prepared, const ThreeCase& c) {
  Difference d;
  const PosedCharacter posed = pose_at(prepared, c.animation, c.time, kBlended);
  EXPECT_EQ(posed.parts.size(), 1u);
  if (posed.parts.size() != 1) return {1e30, 1e30};
  const Vec3Soa positions = posed.world_positions(0);
  const Vec3Soa& normals = posed.parts[0].normals[method_index(NormalMethod::kBlended)];
  EXPECT_EQ(positions.size(), c.positions.size());
  if (positions.size() != c.positions.size()) return {1e30, 1e30};
  for (std::size_t v = 0; v < positions.size(); ++v) {
    d.position =
        std::max(d.position,
                 glm::distance(glm::dvec3(positions[v]), glm::dvec3(c.positions[v])) / c.diagonal);
    d.normal_deg =
        std::max(d.normal_deg, angle_deg(glm::dvec3(normals[v]), glm::dvec3(c.normals[v])));
  }
  return d;
}

std::string label(const ThreeCase& c) {
  return c.file + (c.animation < 0 ? " at rest" : " at " + std::to_string(c.time) + " s");
}

// Each case against `prepared` (the file itself, or what it was written from); the weights it
// samples are three.js's.
void expect_agreement(const std::string& file, const PreparedCharacter& prepared) {
  Difference worst;
  int compared = 0;
  for (const ThreeCase& c : three_cases()) {
    if (c.file != file) continue;
    SCOPED_TRACE(label(c));
    ++compared;
    const Character& character = *prepared.character;
    ASSERT_EQ(character.parts.size(), 1u);
    const std::vector<float> weights =
        sample_morph_weights(character, c.animation, c.time).at(character.parts[0].node);
    ASSERT_EQ(weights.size(), c.weights.size()) << "the file's targets were not read";
    for (std::size_t k = 0; k < c.weights.size(); ++k)
      EXPECT_NEAR(weights[k], c.weights[k], 1e-6) << "target " << k;
    const Difference d = compare(prepared, c);
    EXPECT_LT(d.position, kPositionTolerance);
    EXPECT_LT(d.normal_deg, kNormalToleranceDeg);
    worst.position = std::max(worst.position, d.position);
    worst.normal_deg = std::max(worst.normal_deg, d.normal_deg);
  }
  EXPECT_GT(compared, 0) << "no three.js data for " << file;
  std::printf(
      "%s (%s) vs three.js, %d poses: position %.3g of the diagonal (tolerance %.3g), "
      "blended normal %.3g degrees (%.3g)\n",
      file.c_str(), prepared.character->source.c_str(), compared, worst.position,
      kPositionTolerance, worst.normal_deg, kNormalToleranceDeg);
}

TEST(ThreejsMorph, SkinnedFileWithActiveBlendShapePosesAsThreejs) {
  const std::string file = "tests/data/morph/bulge.gltf";
  const auto loaded = prepare(load_gltf(kSource / file));
  ASSERT_TRUE(load_warnings(loaded->character).empty()) << load_warnings(loaded->character)[0];
  expect_agreement(file, loaded->prepared);
}

TEST(ThreejsMorph, MorphOnlyFileWithTwoTargetsPosesAsThreejs) {
  const std::string file = "tests/data/morph/bulge_unskinned.gltf";
  const auto loaded = prepare(load_gltf(kSource / file));
  ASSERT_TRUE(load_warnings(loaded->character).empty()) << load_warnings(loaded->character)[0];
  ASSERT_TRUE(loaded->character.skins.empty());
  expect_agreement(file, loaded->prepared);
}

// The built-in that bulge.gltf was written from (tests/data/morph/regenerate.sh: resolution 16)
// poses as three.js's reading of the file too: the file says what the built-in is.
TEST(ThreejsMorph, BuiltinBulgePosesAsThreejsReadsItsFile) {
  const auto builtin = prepare(make_builtin_character("bulge", 16));
  expect_agreement("tests/data/morph/bulge.gltf", builtin->prepared);
}

// The data would catch a loader or a pose that ignored the morph: at the full bulge (weight 1)
// and where both targets are past half, posing with every weight overridden to 0 misses
// three.js's positions by more than 1% of the diagonal somewhere.
TEST(ThreejsMorph, ThreejsDataIsFarFromTheUnmorphedPose) {
  int checked = 0;
  for (const ThreeCase& c : three_cases()) {
    if (*std::min_element(c.weights.begin(), c.weights.end()) < 0.55f) continue;
    SCOPED_TRACE(label(c));
    Character character = load_gltf(kSource / c.file);
    ASSERT_EQ(character.parts.size(), 1u);
    Node& node = character.nodes.at(character.parts[0].node);
    ASSERT_EQ(node.morph_weights.size(), c.weights.size()) << "the file's targets were not read";
    node.morph_weight_overrides.assign(c.weights.size(), 0.0f);
    const auto unmorphed = prepare(std::move(character));
    const Difference d = compare(unmorphed->prepared, c);
    std::printf("%s: the un-morphed pose is %.3g of the diagonal from three.js's\n",
                label(c).c_str(), d.position);
    EXPECT_GT(d.position, 0.01);
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

// The file loaded and the built-in posed directly agree at the full bend (weight 1): positions
// to float rounding, normals within what the file's stored rest normals (smooth_normals of
// builtin_gltf, as skinray computes the built-in's) round to.
TEST(ThreejsMorph, LoadedBulgePosesAsTheBuiltin) {
  const auto loaded = prepare(load_gltf(kSource / "tests/data/morph/bulge.gltf"));
  const auto builtin = prepare(make_builtin_character("bulge", 16));
  const PosedCharacter a = pose_at(loaded->prepared, 0, 1.0, kBlended);
  const PosedCharacter b = pose_at(builtin->prepared, 0, 1.0, kBlended);
  ASSERT_EQ(a.parts.size(), 1u);
  ASSERT_EQ(b.parts.size(), 1u);
  const Vec3Soa pa = a.world_positions(0), pb = b.world_positions(0);
  ASSERT_EQ(pa.size(), pb.size());
  const Vec3Soa& na = a.parts[0].normals[method_index(NormalMethod::kBlended)];
  const Vec3Soa& nb = b.parts[0].normals[method_index(NormalMethod::kBlended)];
  const Bounds bounds = b.world_bounds();
  const double diagonal = glm::length(glm::dvec3(bounds.hi - bounds.lo));
  double position = 0.0, normal_deg = 0.0;
  for (std::size_t v = 0; v < pa.size(); ++v) {
    position = std::max(position, glm::distance(glm::dvec3(pa[v]), glm::dvec3(pb[v])) / diagonal);
    normal_deg = std::max(normal_deg, angle_deg(glm::dvec3(na[v]), glm::dvec3(nb[v])));
  }
  std::printf(
      "bulge.gltf vs built-in at 1 s: position %.3g of the diagonal, blended normal %.3g "
      "degrees\n",
      position, normal_deg);
  EXPECT_LT(position, 1e-6);
  EXPECT_LT(normal_deg, kNormalToleranceDeg);
}

}  // namespace
}  // namespace threejs_morph_test
}  // namespace skinray

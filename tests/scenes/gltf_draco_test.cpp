// KHR_draco_mesh_compression: gltf-transform's Draco variants of built-in characters (committed,
// tests/data/compressed/regenerate.sh) and of the shared ones (made into the build folder here;
// skipped without the tool or the models) load and pose as their originals within the
// quantization the tool used, with the same error statistics; bad Draco data is refused naming
// the file and the primitive, in a child whose memory is capped.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/gltf_document.h"
#include "scenes/gltf_loader.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"
#include "tests/scenes/child_process.h"
#include "tests/scenes/gltf_test_file.h"

namespace skinray {
namespace draco_test {  // named: the unity build joins this file with others
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(SKINRAY_SOURCE_DIR) / "tests/data/compressed";
const fs::path kModels = SKINRAY_SHARED_MODELS;
// Where .ci/run (and regenerate.sh) install the pinned gltf-transform.
const fs::path kGltfTransform =
    fs::path(SKINRAY_BINARY_DIR) / "npmtools/node_modules/.bin/gltf-transform";

// gltf-transform draco's default bits (regenerate.sh uses them): POSITION, NORMAL, and the
// generic attributes (WEIGHTS_n; JOINTS_n are integers, stored exactly).
constexpr int kPositionBits = 14, kNormalBits = 10, kGenericBits = 12;

// Draco quantizes an attribute on one grid over its bounding box's largest extent, 2^bits - 1
// steps; each component is rounded to the nearest point, so it moves by at most half a step.
double quantization_step(double range, int bits) {
  return range / ((1 << bits) - 1);
}

// The angle a normal moves under Draco's octahedral quantization: the octahedral square [-1,1]^2
// has 2^bits - 2 steps a side (an even count, so that 0 is on the grid); half a step in both
// coordinates (sqrt(2)/2 steps) is stretched at most sqrt(6) times onto the sphere (sqrt(2) by
// the octahedron's slope, sqrt(3) by normalizing at a face's centre): sqrt(3) steps, rounded up
// to 2 for the integer arithmetic of Draco's transform.
double normal_tolerance_rad(int bits) {
  return 2.0 * 2.0 / ((1 << bits) - 2);
}

double angle(glm::vec3 a, glm::vec3 b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

double largest_extent(const std::vector<glm::vec3>& positions) {
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const glm::vec3& p : positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const glm::vec3 e = hi - lo;
  return std::max({e.x, e.y, e.z});
}

// For each decoded vertex, the original vertex nearest in rest position (compression reorders
// and merges vertices); among those as near within `tolerance`, the one nearest in normal
// (seams: copies at one position). Brute force: the meshes have a few thousand vertices.
std::vector<uint32_t> match_by_rest_position(const RestMesh& original, const RestMesh& decoded,
                                             double tolerance) {
  std::vector<uint32_t> match(decoded.positions.size());
  for (std::size_t v = 0; v < decoded.positions.size(); ++v) {
    double best = INFINITY;
    for (std::size_t o = 0; o < original.positions.size(); ++o)
      best = std::min(best, double(glm::distance(decoded.positions[v], original.positions[o])));
    double best_normal = INFINITY;
    for (std::size_t o = 0; o < original.positions.size(); ++o) {
      if (glm::distance(decoded.positions[v], original.positions[o]) > best + tolerance) continue;
      const double a =
          decoded.normals.empty() ? 0.0 : angle(decoded.normals[v], original.normals[o]);
      if (a < best_normal) best_normal = a, match[v] = static_cast<uint32_t>(o);
    }
  }
  return match;
}

struct Tolerances {
  double position;    // per component, rest
  double normal_rad;  // rest
  double weight;      // per weight
};

Tolerances tolerances_for(const RestMesh& original) {
  // Half a step, and float rounding of the dequantized values on top.
  return {0.5 * quantization_step(largest_extent(original.positions), kPositionBits) * 1.01 + 1e-6,
          normal_tolerance_rad(kNormalBits), 0.5 * quantization_step(1.0, kGenericBits) + 1e-6};
}

// Rest data: every decoded vertex within quantization of its match, the same triangles (as
// counts, area and the enclosed signed volume, which a flipped winding would negate).
void expect_rest_data_within_quantization(const Part& original, const Part& decoded,
                                          const std::vector<uint32_t>& match) {
  const RestMesh &a = original.mesh, &b = decoded.mesh;
  const Tolerances tol = tolerances_for(a);
  ASSERT_EQ(b.triangles.size(), a.triangles.size());
  ASSERT_EQ(b.influences_per_vertex, a.influences_per_vertex);
  ASSERT_EQ(b.normals.empty(), a.normals.empty());
  const int K = a.influences_per_vertex;
  double worst_position = 0, worst_normal = 0, worst_weight = 0;
  for (std::size_t v = 0; v < b.positions.size(); ++v) {
    const uint32_t o = match[v];
    for (int c = 0; c < 3; ++c)
      worst_position =
          std::max(worst_position, double(std::abs(b.positions[v][c] - a.positions[o][c])));
    if (!a.normals.empty())
      worst_normal = std::max(worst_normal, angle(b.normals[v], a.normals[o]));
    for (int k = 0; k < K; ++k) {
      const float wa = a.weights[o * K + k], wb = b.weights[v * K + k];
      worst_weight = std::max(worst_weight, double(std::abs(wa - wb)));
      if (wa > tol.weight) {
        EXPECT_EQ(b.joints[v * K + k], a.joints[o * K + k]) << "vertex " << v;
      }
    }
  }
  EXPECT_LE(worst_position, tol.position) << original.name;
  EXPECT_LE(worst_normal, tol.normal_rad) << original.name;
  EXPECT_LE(worst_weight, tol.weight) << original.name;
  auto area_and_volume = [](const RestMesh& m) {
    double area = 0, volume = 0;
    for (const glm::uvec3& t : m.triangles) {
      const glm::dvec3 p0(m.positions[t.x]), p1(m.positions[t.y]), p2(m.positions[t.z]);
      area += 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
      volume += glm::dot(p0, glm::cross(p1, p2)) / 6.0;
    }
    return std::array<double, 2>{area, volume};
  };
  const auto [area_a, volume_a] = area_and_volume(a);
  const auto [area_b, volume_b] = area_and_volume(b);
  // Each corner moves by at most sqrt(3) half steps: an area changes by at most that times the
  // perimeter, summed; bounded here by 1% (a wrong triangle list changes it by far more).
  EXPECT_NEAR(area_b, area_a, 0.01 * area_a);
  EXPECT_NEAR(volume_b, volume_a, 0.01 * std::abs(volume_a) + 1e-9);
}

struct PoseDifference {
  double position = 0, normal_rad = 0;
};

// Both characters posed at `times` of their first animation (rest when none): the largest
// distance between a decoded vertex and its match, and angle between their blended normals.
PoseDifference pose_difference(const Character& original, const Character& decoded,
                               const std::vector<std::vector<uint32_t>>& matches,
                               const std::vector<double>& fractions,
                               std::array<CharacterErrorStats, 2>* stats_at_last) {
  const PreparedCharacter prepared_a = prepare_character(original);
  const PreparedCharacter prepared_b = prepare_character(decoded);
  const std::array<NormalMethod, 5> methods = {NormalMethod::kExact, NormalMethod::kEq2,
                                               NormalMethod::kEq3, NormalMethod::kBlended,
                                               NormalMethod::kRecomputed};
  const int animation = original.animations.empty() ? -1 : 0;
  const double end = animation < 0 ? 0 : original.animations[0].end_time();  // from 0
  const int blended = method_index(NormalMethod::kBlended);
  PoseDifference worst;
  for (double f : fractions) {
    const double time = f * end;
    const PosedCharacter a =
        pose_character(prepared_a, sample_frame_pose(original, animation, time), methods);
    const PosedCharacter b =
        pose_character(prepared_b, sample_frame_pose(decoded, animation, time), methods);
    for (std::size_t p = 0; p < b.parts.size(); ++p) {
      EXPECT_EQ(b.parts[p].positions.size(), decoded.parts[p].mesh.positions.size());
      for (std::size_t v = 0; v < matches[p].size(); ++v) {
        const uint32_t o = matches[p][v];
        worst.position =
            std::max(worst.position, glm::distance(b.world_position(p, v), a.world_position(p, o)));
        worst.normal_rad = std::max(worst.normal_rad, angle(b.parts[p].normals[blended][v],
                                                            a.parts[p].normals[blended][o]));
      }
    }
    if (stats_at_last) {
      (*stats_at_last)[0] = character_error_stats(prepared_a, a, methods);
      (*stats_at_last)[1] = character_error_stats(prepared_b, b, methods);
    }
  }
  return worst;
}

// The whole comparison of a Draco variant with its original.
void expect_variant_poses_as_original(const fs::path& original_path, const fs::path& draco_path) {
  const Character original = load_gltf(original_path);
  const Character decoded = load_gltf(draco_path);
  for (const std::string& note : decoded.notes)
    EXPECT_EQ(note.find("KHR_draco"), std::string::npos) << note;
  ASSERT_EQ(decoded.parts.size(), original.parts.size());
  std::vector<std::vector<uint32_t>> matches;
  double position_step = 0, diagonal = 0;
  for (std::size_t p = 0; p < original.parts.size(); ++p) {
    SCOPED_TRACE(original.parts[p].name);
    const Tolerances tol = tolerances_for(original.parts[p].mesh);
    matches.push_back(match_by_rest_position(original.parts[p].mesh, decoded.parts[p].mesh,
                                             std::sqrt(3.0) * 2 * tol.position));
    expect_rest_data_within_quantization(original.parts[p], decoded.parts[p], matches.back());
    const double extent = largest_extent(original.parts[p].mesh.positions);
    position_step = std::max(position_step, quantization_step(extent, kPositionBits));
    diagonal = std::max(diagonal, std::sqrt(3.0) * extent);
  }
  // The original's attributes in the decoded vertex order and triangles: Draco splits and
  // merges points, which changes the vertex set `skinray stats` averages over; laid out so,
  // the two differ by the quantization alone.
  Character relaid = decoded;
  for (std::size_t p = 0; p < relaid.parts.size(); ++p) {
    const RestMesh& from = original.parts[p].mesh;
    RestMesh& to = relaid.parts[p].mesh;
    const int K = from.influences_per_vertex;
    for (std::size_t v = 0; v < to.positions.size(); ++v) {
      const uint32_t o = matches[p][v];
      to.positions[v] = from.positions[o];
      if (!from.normals.empty()) to.normals[v] = from.normals[o];
      if (!from.uvs.empty()) to.uvs[v] = from.uvs[o];
      for (int k = 0; k < K; ++k) {
        to.joints[v * K + k] = from.joints[o * K + k];
        to.weights[v * K + k] = from.weights[o * K + k];
      }
    }
  }
  std::array<CharacterErrorStats, 2> stats;
  const PoseDifference difference =
      pose_difference(original, decoded, matches, {0.0, 0.25, 0.5, 0.75, 1.0}, nullptr);
  std::vector<std::vector<uint32_t>> identity(decoded.parts.size());
  for (std::size_t p = 0; p < identity.size(); ++p)
    for (uint32_t v = 0; v < decoded.parts[p].mesh.positions.size(); ++v) identity[p].push_back(v);
  pose_difference(relaid, decoded, identity, {0.5}, &stats);
  // A posed vertex is sum_i w_i M_i v over sum_i w_i: the rest error moves it by |A| sqrt(3)/2
  // steps (|A| ~ 1: the bones are rigid here), and each weight's error w_step/2 by at most the
  // distance between two bones' copies of the vertex (within the posed character: its diagonal),
  // for four weights and the renormalization's as much again.
  const double weight_half_step = 0.5 * quantization_step(1.0, kGenericBits);
  const double position_tolerance =
      2.0 * std::sqrt(3.0) / 2.0 * position_step + 8.0 * weight_half_step * diagonal;
  // The blended normal A n': the rest normal's error, and the blend's eight weight errors, each
  // turning it by at most the angle between two bones' rotations (at most 2 rad as a chord).
  const double normal_tolerance = normal_tolerance_rad(kNormalBits) + 8.0 * weight_half_step * 2.0;
  EXPECT_LE(difference.position, position_tolerance) << draco_path;
  EXPECT_LE(difference.normal_rad, normal_tolerance) << draco_path;
  // The error statistics (what `skinray stats` reports) at mid-animation, against the original
  // laid out as decoded: each vertex's angle moves by each normal's quantization, the method's
  // and the exact normal's (twice the posed normal tolerance); the mean and RMS by as much.
  EXPECT_EQ(stats[1].vertices, stats[0].vertices);
  const double tolerance_deg = 2.0 * normal_tolerance * 180.0 / M_PI;
  double worst_deg = 0;
  for (NormalMethod m : {NormalMethod::kEq2, NormalMethod::kEq3, NormalMethod::kBlended}) {
    const AngleErrorStats &a = stats[0].vs_exact[method_index(m)],
                          &b = stats[1].vs_exact[method_index(m)];
    EXPECT_EQ(b.count, a.count);
    EXPECT_NEAR(b.mean_deg, a.mean_deg, tolerance_deg) << method_index(m);
    EXPECT_NEAR(b.rms_deg, a.rms_deg, tolerance_deg) << method_index(m);
    worst_deg =
        std::max({worst_deg, std::abs(b.mean_deg - a.mean_deg), std::abs(b.rms_deg - a.rms_deg)});
  }
  std::printf("%s: stats' means and RMS within %.3g degrees (tolerance %.3g)\n",
              draco_path.filename().c_str(), worst_deg, tolerance_deg);
  std::printf("%s: posed position %.3g (tolerance %.3g), blended normal %.3g rad (%.3g)\n",
              draco_path.filename().c_str(), difference.position, position_tolerance,
              difference.normal_rad, normal_tolerance);
}

TEST(GltfDraco, BuiltinArmEdgebreakerVariantPosesAsTheOriginal) {
  expect_variant_poses_as_original(kData / "arm.gltf", kData / "arm.draco.glb");
}

TEST(GltfDraco, BuiltinTwistSequentialVariantPosesAsTheOriginal) {
  expect_variant_poses_as_original(kData / "twist.gltf", kData / "twist.draco.glb");
}

// gltf-transform draco of a shared model into `folder` (empty when it fails).
fs::path compress_shared(const std::string& model, const fs::path& folder) {
  const fs::path out = folder / (fs::path(model).stem().string() + ".draco.glb");
  const std::string command = "'" + kGltfTransform.string() + "' draco '" +
                              (kModels / model).string() + "' '" + out.string() +
                              "' > /dev/null 2>&1";
  return std::system(command.c_str()) == 0 && fs::exists(out) ? out : fs::path();
}

TEST(GltfDraco, SharedCharactersDracoVariantsPoseAsTheOriginals) {
  if (!fs::is_directory(kModels))
    GTEST_SKIP() << "shared models folder " << kModels << " is absent; skipped";
  if (!fs::exists(kGltfTransform))
    GTEST_SKIP() << kGltfTransform << " is absent (.ci/run installs it: npm install "
                 << "@gltf-transform/cli@4.5.1 into the build folder's npmtools/); skipped";
  const fs::path folder = fs::path(SKINRAY_BINARY_DIR) / "draco_variants";
  fs::create_directories(folder);
  for (const std::string model : {"CesiumMan.glb", "RiggedSimple.glb", "RiggedFigure.glb"}) {
    SCOPED_TRACE(model);
    const fs::path variant = compress_shared(model, folder);
    ASSERT_FALSE(variant.empty()) << "gltf-transform draco failed on " << model;
    expect_variant_poses_as_original(kModels / model, variant);
  }
}

// The .glb's JSON and BIN chunks, and back.
struct Glb {
  nlohmann::json json;
  std::vector<uint8_t> bin;
};
Glb read_glb(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  auto u32 = [&](std::size_t at) {
    return uint32_t(bytes[at]) | uint32_t(bytes[at + 1]) << 8 | uint32_t(bytes[at + 2]) << 16 |
           uint32_t(bytes[at + 3]) << 24;
  };
  const uint32_t json_length = u32(12);
  Glb glb;
  glb.json = nlohmann::json::parse(bytes.begin() + 20, bytes.begin() + 20 + json_length);
  const std::size_t bin_at = 20 + json_length + 8;
  glb.bin.assign(bytes.begin() + bin_at, bytes.begin() + bin_at + u32(20 + json_length));
  return glb;
}
void write_glb(const Glb& glb, const fs::path& path) {
  test::GltfFile file;
  file.doc = glb.json;
  file.doc.erase("buffers");
  file.bin = glb.bin;
  file.write_glb(path);
}

// The byte range of the first primitive's Draco bufferView in the BIN chunk.
std::pair<std::size_t, std::size_t> draco_range(const Glb& glb) {
  const int view = glb.json["meshes"][0]["primitives"][0]["extensions"]
                           ["KHR_draco_mesh_compression"]["bufferView"];
  const auto& v = glb.json["bufferViews"][view];
  return {v.value("byteOffset", std::size_t{0}), v["byteLength"]};
}

void expect_refused(const fs::path& path, const std::string& what) {
  // 256 MB of address space: the Draco data here is a few kilobytes.
  const test::ChildRun run = test::run_in_child([&] { load_gltf(path); }, 256);
  EXPECT_EQ(run.exit_code, 2) << what << ": " << run.message << " (signal " << run.signal << ")";
  EXPECT_NE(run.message.find(path.string()), std::string::npos) << run.message;
  EXPECT_NE(run.message.find("mesh 0 'arm' primitive 0 KHR_draco_mesh_compression"),
            std::string::npos)
      << what << ": " << run.message;
}

TEST(GltfDraco, CorruptDracoDataIsRefusedNamingTheFileAndThePrimitive) {
  test::TempDir dir;
  const Glb original = read_glb(kData / "arm.draco.glb");
  const auto [offset, length] = draco_range(original);
  {
    Glb truncated = original;  // the stream cut in half: the bufferView says so
    const int view = truncated.json["meshes"][0]["primitives"][0]["extensions"]
                                   ["KHR_draco_mesh_compression"]["bufferView"];
    truncated.json["bufferViews"][view]["byteLength"] = length / 2;
    write_glb(truncated, dir / "truncated.glb");
    expect_refused(dir / "truncated.glb", "truncated");
  }
  {
    Glb flipped = original;  // every byte after the header inverted
    for (std::size_t i = 20; i < length; ++i) flipped.bin[offset + i] ^= 0xff;
    write_glb(flipped, dir / "flipped.glb");
    expect_refused(dir / "flipped.glb", "flipped");
  }
  {
    Glb no_magic = original;
    no_magic.bin[offset] = 'X';
    write_glb(no_magic, dir / "no_magic.glb");
    expect_refused(dir / "no_magic.glb", "no DRACO magic");
  }
  {
    // The header's face count (edgebreaker: after the traversal byte and the vertex varint)
    // raised as high as its bytes allow: refused from the header, before libdraco allocates.
    Glb huge = original;
    std::size_t at = offset + 12;
    while (huge.bin[at] & 0x80) ++at;  // the vertex count
    for (++at; huge.bin[at] & 0x80; ++at) huge.bin[at] = 0xff;
    huge.bin[at] = 0x7f;
    write_glb(huge, dir / "huge.glb");
    expect_refused(dir / "huge.glb", "huge face count");
  }
}

TEST(GltfDraco, RandomlyDamagedDracoDataLoadsOrIsRefusedButNeverCrashes) {
  test::TempDir dir;
  const Glb original = read_glb(kData / "twist.draco.glb");
  const auto [offset, length] = draco_range(original);
  std::size_t refused = 0;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    Glb damaged = original;
    unsigned state = seed * 2654435761u;
    for (int flip = 0; flip < 8; ++flip) {
      state = state * 1664525u + 1013904223u;
      damaged.bin[offset + 11 + (state >> 8) % (length - 11)] ^= uint8_t(1 + (state >> 24) % 255);
    }
    const fs::path path = dir / ("damaged" + std::to_string(seed) + ".glb");
    write_glb(damaged, path);
    const test::ChildRun run = test::run_in_child([&] { load_gltf(path); }, 256);
    EXPECT_TRUE(run.exit_code == 0 || run.exit_code == 2)
        << "seed " << seed << ": exit " << run.exit_code << " signal " << run.signal << " "
        << run.message;
    refused += run.exit_code == 2;
  }
  EXPECT_GT(refused, 0u);
}

TEST(GltfDraco, MorphTargetOfAnotherCountThanTheDecodedPointsIsRefused) {
  test::TempDir dir;
  Glb glb = read_glb(kData / "twist.draco.glb");  // sequential: targets are allowed
  const int position = glb.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  const int points = glb.json["accessors"][position]["count"];
  glb.json["accessors"].push_back(
      {{"componentType", test::kFloat}, {"count", points - 1}, {"type", "VEC3"}});
  nlohmann::json target;
  target["POSITION"] = glb.json["accessors"].size() - 1;
  glb.json["meshes"][0]["primitives"][0]["targets"] = nlohmann::json::array({target});
  write_glb(glb, dir / "target.glb");
  const test::ChildRun run = test::run_in_child([&] { load_gltf(dir / "target.glb"); }, 256);
  EXPECT_EQ(run.exit_code, 2) << run.message;
  EXPECT_NE(run.message.find("morph target 0 POSITION: " + std::to_string(points - 1) +
                             " elements for the " + std::to_string(points) + " decoded points"),
            std::string::npos)
      << run.message;
}

// The extension compresses `attributes` and `indices` only: a target is a plain accessor in
// the decoded point order. Sequential data keeps the points in order, so the twist's targets
// load as stored, vertex for vertex; edgebreaker data (the arm) reorders them, so its targets
// are refused by name rather than misplaced.
nlohmann::json position_target(Glb& glb, const std::vector<float>& deltas) {
  while (glb.bin.size() % 4) glb.bin.push_back(0);
  const std::size_t offset = glb.bin.size();
  glb.bin.resize(offset + deltas.size() * sizeof(float));
  std::memcpy(glb.bin.data() + offset, deltas.data(), deltas.size() * sizeof(float));
  glb.json["bufferViews"].push_back(
      {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", deltas.size() * sizeof(float)}});
  glb.json["accessors"].push_back({{"bufferView", glb.json["bufferViews"].size() - 1},
                                   {"componentType", test::kFloat},
                                   {"count", deltas.size() / 3},
                                   {"type", "VEC3"}});
  nlohmann::json target;
  target["POSITION"] = glb.json["accessors"].size() - 1;
  return nlohmann::json::array({target});
}

TEST(GltfDraco, MorphTargetsOfSequentialDataFollowTheDecodedPoints) {
  test::TempDir dir;
  Glb glb = read_glb(kData / "twist.draco.glb");
  ASSERT_EQ(glb.json["meshes"][0]["primitives"].size(), 1u);
  const int position = glb.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  const std::size_t points = glb.json["accessors"][position]["count"];
  std::vector<float> deltas(3 * points);
  for (std::size_t i = 0; i < deltas.size(); ++i) deltas[i] = float(i) / 8;
  glb.json["meshes"][0]["primitives"][0]["targets"] = position_target(glb, deltas);
  write_glb(glb, dir / "target.glb");
  const Character c = load_gltf(dir / "target.glb");
  ASSERT_EQ(c.parts.size(), 1u);
  const RestMesh& mesh = c.parts[0].mesh;
  ASSERT_EQ(mesh.positions.size(), points);
  ASSERT_EQ(mesh.morph_targets.size(), 1u);
  ASSERT_EQ(mesh.morph_targets[0].positions.size(), points);
  for (std::size_t v = 0; v < points; ++v)
    ASSERT_EQ(mesh.morph_targets[0].positions[v],
              glm::vec3(deltas[3 * v], deltas[3 * v + 1], deltas[3 * v + 2]))
        << "point " << v;
}

TEST(GltfDraco, MorphTargetsOfEdgebreakerDataAreRefusedByName) {
  test::TempDir dir;
  Glb glb = read_glb(kData / "arm.draco.glb");
  const int position = glb.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  const std::size_t points = glb.json["accessors"][position]["count"];
  glb.json["meshes"][0]["primitives"][0]["targets"] =
      position_target(glb, std::vector<float>(3 * points, 0.5f));
  write_glb(glb, dir / "target.glb");
  const test::ChildRun run = test::run_in_child([&] { load_gltf(dir / "target.glb"); }, 256);
  EXPECT_EQ(run.exit_code, 2) << run.message;
  EXPECT_EQ(run.message.rfind((dir / "target.glb").string() + ": mesh 0", 0), 0u) << run.message;
  EXPECT_NE(run.message.find("KHR_draco_mesh_compression: morph targets with edgebreaker-encoded "
                             "Draco data, which reorders the vertices"),
            std::string::npos)
      << run.message;
}

// The arm's Draco primitive: 37,536 bytes of decoded arrays (3,744 16-bit indices, 626 points
// of 48 bytes), which the accessors declare too; decoding is charged again for libdraco's own
// mesh and 32 bytes a corner: 194,880 bytes, refused under a 100,000-byte limit before libdraco
// runs, although the declared accessors fit.
TEST(GltfDraco, DecodingIsChargedToTheBudgetBeforeLibdracoRuns) {
  GltfLoadOptions options;
  options.max_input_bytes = 100000;
  try {
    load_gltf(kData / "arm.draco.glb", options);
    FAIL() << "loaded under a 100,000-byte limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "mesh 0 'arm' primitive 0 KHR_draco_mesh_compression decoder brings the data "
                  "read to"),
              std::string::npos)
        << e.what();
  }
  options.max_input_bytes = 300000;
  EXPECT_EQ(load_gltf(kData / "arm.draco.glb", options).parts.size(), 1u);
}

// The accessors a Draco primitive's data backs have no bufferView but are not zeros: the
// budget's rule for zeros (64 times the file plus 1 MB) leaves them out.
TEST(GltfDraco, DracoBackedAccessorsAreNotCountedAsZeros) {
  std::ifstream in(kData / "arm.draco.glb", std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  const gltf::Document document =
      gltf::read_document(bytes, gltf::UriResolver(kData / "arm.draco.glb", false), 1 << 30);
  EXPECT_EQ(document.unbacked_bytes, 0u);
  // Indices (3,744 of 16 bits) and 626 points of JOINTS_0, NORMAL, POSITION and WEIGHTS_0.
  EXPECT_GE(document.decoded_bytes, 3744u * 2 + 626u * (8 + 12 + 12 + 16));
}

}  // namespace
}  // namespace draco_test
}  // namespace skinray

// Morph targets through the loader (issue 29): deltas of every stored form read back exactly,
// default weights and names, weights channels sampled (skinning/animation.h) at chosen times
// against values computed by hand, files that break glTF's counts refused naming the file and
// the problem, and a file of many targets loaded in linear time and memory.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scenes/gltf_loader.h"
#include "skinning/animation.h"
#include "tests/scenes/character_notes.h"
#include "tests/scenes/child_process.h"
#include "tests/scenes/gltf_meshopt_file.h"
#include "tests/scenes/gltf_model.h"

namespace skinray {
namespace morph_test {  // named: the unity build joins this file with others
namespace {

using test::GltfFile;
using test::kByte;
using test::kFloat;
using test::kShort;
using test::kUnsignedByte;
using test::TempDir;

using test::all_notes;
using test::note_contains;

// The dequantization of KHR_mesh_quantization (glTF 2.0, "Animations" and accessors): signed
// normalized integers are c / (2^(n-1) - 1), at least -1.
float snorm16(int16_t c) {
  return static_cast<float>(std::max(c / 32767.0, -1.0));
}
float snorm8(int8_t c) {
  return static_cast<float>(std::max(c / 127.0, -1.0));
}

const std::vector<int16_t> kShortDeltas = {32767, -32768, 16384, 0, 1, -1, -16384, 100, 7, 0, 0, 0};
const std::vector<int8_t> kByteDeltas = {127, -128, 64, -64, 1, -1, 0, 0, 0, 10, -20, 30};
const std::vector<int8_t> kPlainByteDeltas = {3, -2, 0, 0, 0, 1, -128, 127, 5, 0, 0, 0};
// The rigid triangle's first target: float POSITION, NORMAL and TANGENT deltas.
const std::vector<float> kTrianglePositionDeltas = {0.5f, 0, 0, 0, 0.25f, 0, 0, 0, -1.5f};
const std::vector<float> kTriangleNormalDeltas = {0.1f, 0, 0, 0, 0.2f, 0, 0, 0, 0.3f};
const std::vector<float> kTriangleTangentDeltas = {0, 0.125f, 0, 0, 0, 0.5f, 1, 0, 0};

// The two-bone model with morph targets:
//   mesh 0 'quad' (4 vertices, no NORMAL): 3 targets, POSITION as normalized SHORT, normalized
//     BYTE and plain BYTE (KHR_mesh_quantization); target 0 also NORMAL (ignored: no NORMAL);
//     mesh weights (0.25, 0.5, 0.75), names Smile, Blink, Frown; node 0 has no weights.
//   mesh 1 'tri' (3 vertices, NORMAL, TANGENT): 2 targets, target 0 float POSITION, NORMAL,
//     TANGENT; target 1 POSITION sparse without a bufferView (vertex 2 only) and TEXCOORD_0
//     (ignored); no mesh weights, targetNames of the wrong type; node 3 weights (0.1, 0.9);
//     node 4, a second instance of it, without weights (zeros).
GltfFile morph_model() {
  GltfFile file = test::make_two_bone_model();
  auto& quad = file.doc["meshes"][0];
  const int normal_deltas = file.add_data(std::vector<float>(12, 0.5f), kFloat, "VEC3");
  quad["primitives"][0]["targets"] = {
      {{"POSITION", file.add_data(kShortDeltas, kShort, "VEC3", true)}, {"NORMAL", normal_deltas}},
      {{"POSITION", file.add_data(kByteDeltas, kByte, "VEC3", true)}},
      {{"POSITION", file.add_data(kPlainByteDeltas, kByte, "VEC3")}}};
  quad["weights"] = {0.25, 0.5, 0.75};
  quad["extras"]["targetNames"] = {"Smile", "Blink", "Frown"};

  auto& tri = file.doc["meshes"][1];
  auto& primitive = tri["primitives"][0];
  primitive["attributes"]["TANGENT"] =
      file.add_data(std::vector<float>{1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, -1}, kFloat, "VEC4");
  const int sparse = file.add_accessor(-1, 0, kFloat, 3, "VEC3");
  file.accessor(sparse)["sparse"] = {
      {"count", 1},
      {"indices",
       {{"bufferView", file.add_view(std::vector<uint16_t>{2, 0})},
        {"componentType", test::kUnsignedShort}}},
      {"values", {{"bufferView", file.add_view(std::vector<float>{0.5f, -0.25f, 2})}}}};
  const int uv_deltas = file.add_data(std::vector<float>(6, 0.5f), kFloat, "VEC2");
  primitive["targets"] = {{{"POSITION", file.add_data(kTrianglePositionDeltas, kFloat, "VEC3")},
                           {"NORMAL", file.add_data(kTriangleNormalDeltas, kFloat, "VEC3")},
                           {"TANGENT", file.add_data(kTriangleTangentDeltas, kFloat, "VEC3")}},
                          {{"POSITION", sparse}, {"TEXCOORD_0", uv_deltas}}};
  tri["extras"]["targetNames"] = {1, "x"};
  file.doc["nodes"][3]["weights"] = {0.1, 0.9};
  file.doc["nodes"].push_back({{"name", "rigid copy"}, {"mesh", 1}});
  file.doc["scenes"][0]["nodes"].push_back(4);
  file.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  file.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  return file;
}

const Part& part_of_node(const Character& c, int node) {
  for (const Part& part : c.parts)
    if (part.node == node) return part;
  throw std::runtime_error("no part of node " + std::to_string(node));
}

TEST(GltfMorph, DeltasOfEveryStoredFormReadBackExactly) {
  TempDir dir;
  morph_model().write_gltf(dir / "morph.gltf");
  const Character c = load_gltf(dir / "morph.gltf");

  const RestMesh& quad = part_of_node(c, 0).mesh;
  ASSERT_EQ(quad.morph_targets.size(), 3u);
  for (const MorphTarget& target : quad.morph_targets) {
    ASSERT_EQ(target.positions.size(), 4u);
    EXPECT_TRUE(target.normals.empty());  // the quad has no NORMAL to displace
    EXPECT_TRUE(target.tangents.empty());
  }
  for (int v = 0; v < 4; ++v)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(quad.morph_targets[0].positions[v][k], snorm16(kShortDeltas[3 * v + k]));
      EXPECT_EQ(quad.morph_targets[1].positions[v][k], snorm8(kByteDeltas[3 * v + k]));
      EXPECT_EQ(quad.morph_targets[2].positions[v][k], float(kPlainByteDeltas[3 * v + k]));
    }
  // The ends of the ranges: -32768 and -128 clamp to -1, as the specification says.
  EXPECT_EQ(quad.morph_targets[0].positions[0], glm::vec3(1, -1, 16384 / 32767.0));
  EXPECT_EQ(quad.morph_targets[1].positions[0], glm::vec3(1, -1, 64 / 127.0));
  EXPECT_EQ(quad.morph_targets[2].positions[2], glm::vec3(-128, 127, 5));

  const RestMesh& tri = part_of_node(c, 3).mesh;
  ASSERT_EQ(tri.morph_targets.size(), 2u);
  const MorphTarget& full = tri.morph_targets[0];
  ASSERT_EQ(full.positions.size(), 3u);
  ASSERT_EQ(full.normals.size(), 3u);
  ASSERT_EQ(full.tangents.size(), 3u);
  for (int v = 0; v < 3; ++v)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(full.positions[v][k], kTrianglePositionDeltas[3 * v + k]);
      EXPECT_EQ(full.normals[v][k], kTriangleNormalDeltas[3 * v + k]);
      EXPECT_EQ(full.tangents[v][k], kTriangleTangentDeltas[3 * v + k]);
    }
  const MorphTarget& sparse = tri.morph_targets[1];
  EXPECT_EQ(sparse.positions,
            (std::vector<glm::vec3>{glm::vec3(0), glm::vec3(0), glm::vec3(0.5f, -0.25f, 2)}));
  EXPECT_TRUE(sparse.normals.empty());
  // The second instance reads the same deltas.
  EXPECT_EQ(part_of_node(c, 4).mesh.morph_targets[1].positions, sparse.positions);

  EXPECT_TRUE(note_contains(c,
                            "morph target deltas ignored (POSITION, NORMAL and TANGENT are read): "
                            "NORMAL (the primitive has no NORMAL), TEXCOORD_0"))
      << all_notes(c);
  for (const std::string& warning : load_warnings(c))
    EXPECT_EQ(warning.find("morph targets ignored"), std::string::npos) << warning;
}

TEST(GltfMorph, DefaultWeightsAreTheNodesElseTheMeshsElseZerosAndNamesTheMeshs) {
  TempDir dir;
  morph_model().write_gltf(dir / "morph.gltf");
  const Character c = load_gltf(dir / "morph.gltf");
  ASSERT_EQ(c.nodes.size(), 5u);
  EXPECT_EQ(c.nodes[0].morph_weights, (std::vector<float>{0.25f, 0.5f, 0.75f}));  // the mesh's
  EXPECT_EQ(c.nodes[3].morph_weights, (std::vector<float>{0.1f, 0.9f}));          // the node's
  EXPECT_EQ(c.nodes[4].morph_weights, (std::vector<float>{0, 0}));                // neither: zeros
  EXPECT_TRUE(c.nodes[1].morph_weights.empty());                                  // no mesh
  EXPECT_EQ(c.nodes[0].morph_target_names, (std::vector<std::string>{"Smile", "Blink", "Frown"}));
  EXPECT_EQ(c.nodes[3].morph_target_names, (std::vector<std::string>{"", ""}));
  EXPECT_EQ(c.nodes[4].morph_target_names, (std::vector<std::string>{"", ""}));
  EXPECT_TRUE(c.nodes[1].morph_target_names.empty());
  for (const Node& node : c.nodes) EXPECT_TRUE(node.morph_weight_overrides.empty());
  EXPECT_TRUE(
      note_contains(c,
                    "warning: mesh 1 'tri': extras.targetNames is not an array of 2 strings: "
                    "its morph targets are unnamed"))
      << all_notes(c);
  // The rest pose's weights are the defaults.
  const auto rest = sample_morph_weights(c, -1, 0.0);
  EXPECT_EQ(rest[0], c.nodes[0].morph_weights);
  EXPECT_EQ(rest[3], c.nodes[3].morph_weights);
}

// Weights channels of the three interpolations, a translation that ends first, and a weights
// channel on a node without targets (skipped):
//   node 0 (3 targets) LINEAR, keys at 0 and 2: (0, 0.5, 1) to (1, 0.5, 0)
//   node 3 (2 targets) STEP, normalized unsigned bytes, keys at 0, 1, 3
//   node 4 (2 targets) CUBICSPLINE, keys at 0 and 4
//   node 2 translation LINEAR, keys at 0 and 1; node 1 (no mesh) weights
GltfFile animated_morph_model(int cubic_output_extra = 0) {
  GltfFile file = morph_model();
  const int linear_times = file.add_data(std::vector<float>{0, 2}, kFloat, "SCALAR");
  const int linear = file.add_data(std::vector<float>{0, 0.5f, 1, 1, 0.5f, 0}, kFloat, "SCALAR");
  const int step_times = file.add_data(std::vector<float>{0, 1, 3}, kFloat, "SCALAR");
  const int step =
      file.add_data(std::vector<uint8_t>{0, 255, 51, 102, 255, 0}, kUnsignedByte, "SCALAR", true);
  const int cubic_times = file.add_data(std::vector<float>{0, 4}, kFloat, "SCALAR");
  // Per key and entry (in-tangent, value, out-tangent) the two targets' numbers.
  std::vector<float> cubic_values = {9,     9,    0.2f, 1, 0.4f, 0,   // key 0: in (unused), v0, b0
                                     -0.2f, 0.5f, 0.6f, 0, 9,    9};  // key 1: a1, v1, out (unused)
  cubic_values.resize(cubic_values.size() + cubic_output_extra, 0.0f);
  const int cubic = file.add_data(cubic_values, kFloat, "SCALAR");
  const int move_times = file.add_data(std::vector<float>{0, 1}, kFloat, "SCALAR");
  const int move = file.add_data(std::vector<float>{0, 0, 0, 1, 0, 0}, kFloat, "VEC3");
  file.doc["animations"] = {
      {{"name", "face"},
       {"samplers",
        {{{"input", linear_times}, {"output", linear}},
         {{"input", step_times}, {"output", step}, {"interpolation", "STEP"}},
         {{"input", cubic_times}, {"output", cubic}, {"interpolation", "CUBICSPLINE"}},
         {{"input", move_times}, {"output", move}}}},
       {"channels",
        {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}},
         {{"sampler", 1}, {"target", {{"node", 3}, {"path", "weights"}}}},
         {{"sampler", 2}, {"target", {{"node", 4}, {"path", "weights"}}}},
         {{"sampler", 3}, {"target", {{"node", 2}, {"path", "translation"}}}},
         {{"sampler", 0}, {"target", {{"node", 1}, {"path", "weights"}}}}}}}};
  return file;
}

void expect_weights(const std::vector<float>& actual, const std::vector<double>& expected,
                    double time) {
  ASSERT_EQ(actual.size(), expected.size()) << "t = " << time;
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_NEAR(actual[k], expected[k], 1e-6) << "t = " << time << ", weight " << k;
}

TEST(GltfMorph, WeightsChannelsAreReadAndSampledAsGltfSays) {
  TempDir dir;
  animated_morph_model().write_gltf(dir / "face.gltf");
  const Character c = load_gltf(dir / "face.gltf");
  ASSERT_EQ(c.animations.size(), 1u);
  const Animation& face = c.animations[0];
  ASSERT_EQ(face.channels.size(), 4u);  // the weights of node 1 (no mesh) skipped
  EXPECT_TRUE(note_contains(c,
                            "warning: weights channels of nodes without morph targets skipped: "
                            "animation 0 'face' channel 4 (node 1)"))
      << all_notes(c);
  const AnimationChannel& linear = face.channels[0];
  EXPECT_EQ(linear.path, AnimatedPath::kWeights);
  EXPECT_EQ(linear.node, 0);
  EXPECT_EQ(linear.weight_count, 3);
  EXPECT_EQ(linear.times, (std::vector<float>{0, 2}));
  EXPECT_EQ(linear.weights, (std::vector<float>{0, 0.5f, 1, 1, 0.5f, 0}));
  EXPECT_TRUE(linear.values.empty());
  EXPECT_EQ(face.channels[1].weight_count, 2);
  EXPECT_EQ(face.channels[1].weights,
            (std::vector<float>{0, 1, float(51 / 255.0), float(102 / 255.0), 1, 0}));
  EXPECT_EQ(face.channels[2].interpolation, Interpolation::kCubicSpline);
  EXPECT_EQ(face.channels[2].weights.size(), 12u);
  // The clip runs to the last key of any channel: the cubic weights' 4 s, not the translation's 1.
  EXPECT_DOUBLE_EQ(face.end_time(), 4.0);

  // LINEAR at 0.5 s: a quarter of the way; past its last key (2 s) it holds.
  expect_weights(sample_morph_weights(c, 0, 0.5)[0], {0.25, 0.5, 0.75}, 0.5);
  expect_weights(sample_morph_weights(c, 0, 3.0)[0], {1, 0.5, 0}, 3.0);
  // STEP holds the previous key: key 1 over [1, 3).
  expect_weights(sample_morph_weights(c, 0, 0.99)[3], {0, 1}, 0.99);
  expect_weights(sample_morph_weights(c, 0, 1.5)[3], {0.2, 0.4}, 1.5);
  expect_weights(sample_morph_weights(c, 0, 3.5)[3], {1, 0}, 3.5);
  // CUBICSPLINE at 2 s of [0, 4]: s = 1/2, the Hermite basis (1/2, 1/8, 1/2, -1/8) with the
  // tangents times the interval (4): v = v0/2 + b0/2 + v1/2 - a1/2.
  expect_weights(sample_morph_weights(c, 0, 2.0)[4],
                 {0.2 / 2 + 0.4 / 2 + 0.6 / 2 + 0.2 / 2, 1 / 2.0 + 0 + 0 - 0.5 / 2}, 2.0);
  expect_weights(sample_morph_weights(c, 0, 0.0)[4], {0.2, 1}, 0.0);
  expect_weights(sample_morph_weights(c, 0, 4.0)[4], {0.6, 0}, 4.0);
  // Nodes without a channel keep their defaults; nodes without targets have none.
  EXPECT_TRUE(sample_morph_weights(c, 0, 1.0)[1].empty());
}

// Deltas are the vertices' own: tangent generation's copies (mirrored UVs give a vertex two
// frames) take their source's deltas along.
TEST(GltfMorph, DeltasFollowVerticesCopiedByTangentGeneration) {
  TempDir dir;
  GltfFile file;
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  // Triangle (0, 1, 2) is counter-clockwise in UV, (0, 2, 3) clockwise: mirrored at 0-2.
  const std::vector<float> uvs = {0, 0, 1, 0, 1, 1, 1, 0};
  const std::vector<float> deltas = {1, 0, 0, 0, 2, 0, 0, 0, 3, 4, 4, 4};
  nlohmann::json primitive = {
      {"attributes",
       {{"POSITION", file.add_data(positions, kFloat, "VEC3")},
        {"NORMAL",
         file.add_data(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, kFloat, "VEC3")},
        {"TEXCOORD_0", file.add_data(uvs, kFloat, "VEC2")}}},
      {"indices",
       file.add_data(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, test::kUnsignedShort, "SCALAR")},
      {"targets", {{{"POSITION", file.add_data(deltas, kFloat, "VEC3")}}}}};
  file.doc["meshes"] = {{{"primitives", {primitive}}}};
  file.doc["nodes"] = {{{"mesh", 0}}};
  file.write_gltf(dir / "mirrored.gltf");
  GltfLoadOptions options;
  options.tangents = TangentGeneration::kTextured;
  const Character c = load_gltf(dir / "mirrored.gltf", options);
  const RestMesh& mesh = c.parts.at(0).mesh;
  ASSERT_GT(mesh.positions.size(), 4u) << all_notes(c);  // copies were made
  ASSERT_EQ(mesh.morph_targets.size(), 1u);
  ASSERT_EQ(mesh.morph_targets[0].positions.size(), mesh.positions.size());
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    int original = -1;
    for (int o = 0; o < 4; ++o)
      if (glm::vec3(positions[3 * o], positions[3 * o + 1], positions[3 * o + 2]) ==
          mesh.positions[v])
        original = o;
    ASSERT_GE(original, 0) << "vertex " << v;
    EXPECT_EQ(mesh.morph_targets[0].positions[v],
              glm::vec3(deltas[3 * original], deltas[3 * original + 1], deltas[3 * original + 2]))
        << "vertex " << v << ", a copy of " << original;
  }
}

// EXT_meshopt_compression: the float deltas' bufferViews are compressed streams too.
TEST(GltfMorph, MeshoptCompressedDeltasReadAsTheOriginals) {
  TempDir dir;
  const GltfFile plain = morph_model();
  plain.write_glb(dir / "plain.glb");
  test::MeshoptFile compressed = test::compress_with_meshopt(plain);
  const int target = plain.doc["meshes"][1]["primitives"][0]["targets"][0]["POSITION"];
  const int view = plain.doc["accessors"][target]["bufferView"];
  ASSERT_NE(std::find(compressed.compressed_views.begin(), compressed.compressed_views.end(), view),
            compressed.compressed_views.end());
  compressed.doc["extensionsUsed"].push_back("KHR_mesh_quantization");
  compressed.write_glb(dir / "meshopt.glb");
  const Character a = load_gltf(dir / "plain.glb");
  const Character b = load_gltf(dir / "meshopt.glb");
  ASSERT_EQ(a.parts.size(), b.parts.size());
  for (std::size_t p = 0; p < a.parts.size(); ++p) {
    const auto& ta = a.parts[p].mesh.morph_targets;
    const auto& tb = b.parts[p].mesh.morph_targets;
    ASSERT_EQ(ta.size(), tb.size());
    for (std::size_t t = 0; t < ta.size(); ++t) {
      EXPECT_EQ(ta[t].positions, tb[t].positions) << "part " << p << " target " << t;
      EXPECT_EQ(ta[t].normals, tb[t].normals) << "part " << p << " target " << t;
      EXPECT_EQ(ta[t].tangents, tb[t].tangents) << "part " << p << " target " << t;
    }
  }
  EXPECT_EQ(a.parts[1].mesh.morph_targets[0].positions[2], glm::vec3(0, 0, -1.5f));
}

struct BadMorph {
  std::string name;
  std::string problem;  // must appear in the message, after the file's path
  std::function<void(GltfFile&)> edit;
};

void PrintTo(const BadMorph& bad, std::ostream* out) {
  *out << bad.name;
}

std::vector<BadMorph> bad_morphs() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  return {
      {"TargetCountDiffersBetweenPrimitives",
       "mesh 1 'tri': primitive 1 has 1 morph targets, primitive 0 has 2",
       [](GltfFile& f) {
         auto& primitives = f.doc["meshes"][1]["primitives"];
         primitives.push_back(primitives[0]);
         primitives[1]["targets"].erase(1);
       }},
      {"MeshWeightsOfAnotherLength", "mesh 0 'quad': 2 weights for 3 morph targets",
       [](GltfFile& f) {
         f.doc["meshes"][0]["weights"] = {0.5, 0.5};
       }},
      {"NodeWeightsOfAnotherLength", "node 3 (mesh 1): 1 weights for 2 morph targets",
       [](GltfFile& f) { f.doc["nodes"][3]["weights"] = {0.5}; }},
      {"NodeWeightsWithoutAMesh", "node 1: has weights but no mesh",
       [](GltfFile& f) { f.doc["nodes"][1]["weights"] = {0.5}; }},
      {"WeightsOfAMeshWithoutTargets", "mesh 1 'tri': 1 weights for 0 morph targets",
       [](GltfFile& f) {
         f.doc["meshes"][1]["primitives"][0].erase("targets");
         f.doc["nodes"][3].erase("weights");
         f.doc["meshes"][1]["weights"] = {1.0};
       }},
      {"NanDelta",
       "mesh 1 'tri' primitive 0 morph target 0 POSITION (accessor 18): contains NaN or infinite",
       [nan](GltfFile& f) {
         f.doc["meshes"][1]["primitives"][0]["targets"][0]["POSITION"] =
             f.add_data(std::vector<float>{0, 0, 0, nan, 0, 0, 0, 0, 0}, kFloat, "VEC3");
       }},
      {"DeltaCountIsNotTheVertexCount",
       "mesh 0 'quad' primitive 0 morph target 1 POSITION (accessor 18): 3 deltas for 4 vertices",
       [](GltfFile& f) {
         f.doc["meshes"][0]["primitives"][0]["targets"][1]["POSITION"] =
             f.add_data(std::vector<float>(9, 0.0f), kFloat, "VEC3");
       }},
      {"IntegerNormalDeltasNotNormalized",
       "morph target 0 NORMAL (accessor 18): integer NORMAL deltas must be normalized",
       [](GltfFile& f) {
         f.doc["meshes"][1]["primitives"][0]["targets"][0]["NORMAL"] =
             f.add_data(std::vector<int16_t>(9, 1), kShort, "VEC3");
       }},
      {"Vec4TangentDeltas", "morph target 0 TANGENT (accessor 18): unexpected type VEC4",
       [](GltfFile& f) {
         f.doc["meshes"][1]["primitives"][0]["targets"][0]["TANGENT"] =
             f.add_data(std::vector<float>(12, 0.0f), kFloat, "VEC4");
       }},
      {"UnsignedDeltas", "morph target 0 POSITION (accessor 18): component type 5121",
       [](GltfFile& f) {
         f.doc["meshes"][1]["primitives"][0]["targets"][0]["POSITION"] =
             f.add_data(std::vector<uint8_t>(9, 1), kUnsignedByte, "VEC3", true);
       }},
  };
}

// `file` written and loaded: refused with an InputError that starts with the file's path and
// names `problem`.
void expect_refused(GltfFile file, const std::string& problem) {
  TempDir dir;
  const auto path = dir / "bad.gltf";
  file.write_gltf(path);
  try {
    load_gltf(path);
    FAIL() << "loaded";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
  }
}

class BadMorphFile : public ::testing::TestWithParam<BadMorph> {};

TEST_P(BadMorphFile, IsRefusedNamingTheFileAndTheProblem) {
  GltfFile file = morph_model();
  GetParam().edit(file);
  expect_refused(file, GetParam().problem);
}

INSTANTIATE_TEST_SUITE_P(Morph, BadMorphFile, ::testing::ValuesIn(bad_morphs()),
                         [](const auto& info) { return info.param.name; });

struct BadChannel {
  std::string name;
  std::string problem;
  std::function<void(GltfFile&)> edit;
};

void PrintTo(const BadChannel& bad, std::ostream* out) {
  *out << bad.name;
}

std::vector<BadChannel> bad_channels() {
  return {
      {"LinearOutputCount",
       "animation 0 'face' channel 0 output: 5 weights for 2 keys of 3 morph targets (one per "
       "key and target, 6)",
       [](GltfFile& f) {
         f.doc["animations"][0]["samplers"][0]["output"] =
             f.add_data(std::vector<float>(5, 0.0f), kFloat, "SCALAR");
       }},
      {"CubicSplineOutputCount",
       "animation 0 'face' channel 2 output: 4 weights for 2 keys of 2 morph targets (3 per key "
       "and target for CUBICSPLINE, 12)",
       [](GltfFile& f) {
         f.doc["animations"][0]["samplers"][2]["output"] =
             f.add_data(std::vector<float>(4, 0.0f), kFloat, "SCALAR");
       }},
      {"IntegerWeightsNotNormalized",
       "animation 0 'face' channel 1 output (accessor 21): integer weights must be normalized",
       [](GltfFile& f) { f.accessor(21)["normalized"] = false; }},
      {"Vec3Weights", "animation 0 'face' channel 0 output (accessor 26): unexpected type VEC3",
       [](GltfFile& f) {
         f.doc["animations"][0]["samplers"][0]["output"] =
             f.add_data(std::vector<float>(6, 0.0f), kFloat, "VEC3");
       }},
      {"NanWeight", "animation 0 'face' channel 0 output (accessor 26): contains NaN",
       [](GltfFile& f) {
         f.doc["animations"][0]["samplers"][0]["output"] =
             f.add_data(std::vector<float>{0, 0, std::numeric_limits<float>::infinity(), 0, 0, 0},
                        kFloat, "SCALAR");
       }},
  };
}

class BadWeightsChannel : public ::testing::TestWithParam<BadChannel> {};

TEST_P(BadWeightsChannel, IsRefusedNamingTheFileAndTheChannel) {
  GltfFile file = animated_morph_model();
  GetParam().edit(file);
  expect_refused(file, GetParam().problem);
}

INSTANTIATE_TEST_SUITE_P(Morph, BadWeightsChannel, ::testing::ValuesIn(bad_channels()),
                         [](const auto& info) { return info.param.name; });

constexpr double kMaxSeconds = test::kBoundedLoadSeconds;
constexpr long kMaxMegabytes = test::kBoundedLoadMegabytes;

// One mesh of `vertices` vertices (a strip of triangles) with `targets` targets, each with its
// own float POSITION and NORMAL deltas, and an animation of their weights over `keys` keys.
GltfFile many_targets(int vertices, int targets, int keys) {
  GltfFile file;
  std::vector<float> positions(3 * vertices), normals(3 * vertices);
  for (int v = 0; v < vertices; ++v) {
    positions[3 * v] = float(v / 2), positions[3 * v + 1] = float(v % 2);
    normals[3 * v + 2] = 1;
  }
  std::vector<uint32_t> indices;
  for (int v = 0; v + 2 < vertices; ++v)
    indices.insert(indices.end(), {uint32_t(v), uint32_t(v + 1), uint32_t(v + 2)});
  nlohmann::json primitive = {{"attributes",
                               {{"POSITION", file.add_data(positions, kFloat, "VEC3")},
                                {"NORMAL", file.add_data(normals, kFloat, "VEC3")}}},
                              {"indices", file.add_data(indices, test::kUnsignedInt, "SCALAR")}};
  nlohmann::json names = nlohmann::json::array();
  for (int t = 0; t < targets; ++t) {
    std::vector<float> deltas(3 * vertices);
    for (int v = 0; v < vertices; ++v) deltas[3 * v + t % 3] = float(t + 1) / 1024;
    primitive["targets"].push_back({{"POSITION", file.add_data(deltas, kFloat, "VEC3")},
                                    {"NORMAL", file.add_data(deltas, kFloat, "VEC3")}});
    names.push_back("target" + std::to_string(t));
  }
  std::vector<float> times(keys), weights(std::size_t(keys) * targets);
  for (int k = 0; k < keys; ++k) times[k] = float(k) / 30;
  for (std::size_t i = 0; i < weights.size(); ++i) weights[i] = float(i % 7) / 7;
  file.doc["meshes"] = {
      {{"name", "face"}, {"primitives", {primitive}}, {"extras", {{"targetNames", names}}}}};
  file.doc["nodes"] = {{{"mesh", 0}}};
  file.doc["animations"] = {
      {{"samplers",
        {{{"input", file.add_data(times, kFloat, "SCALAR")},
          {"output", file.add_data(weights, kFloat, "SCALAR")}}}},
       {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}}};
  return file;
}

TEST(GltfMorphBudget, ManyTargetsLoadInBoundedTimeAndMemory) {
  TempDir dir;
  constexpr int kVertices = 4096, kTargets = 128, kKeys = 300;
  many_targets(kVertices, kTargets, kKeys).write_glb(dir / "many.glb");
  const test::ChildRun run = test::run_in_child([&] {
    const Character c = load_gltf(dir / "many.glb");
    // Checked in the child: its exit code says whether they held.
    const RestMesh& mesh = c.parts.at(0).mesh;
    if (mesh.morph_targets.size() != kTargets || c.nodes[0].morph_weights.size() != kTargets ||
        c.nodes[0].morph_target_names.back() != "target127" ||
        mesh.morph_targets[127].normals.size() != kVertices ||
        mesh.morph_targets[127].positions[5] != glm::vec3(0, 128.0f / 1024, 0) ||
        c.animations.at(0).channels.at(0).weights.size() != std::size_t(kKeys) * kTargets)
      throw std::runtime_error("wrong contents");
  });
  EXPECT_EQ(run.exit_code, 0) << run.message;
  EXPECT_EQ(run.signal, 0);
  EXPECT_LT(run.seconds, kMaxSeconds);
  EXPECT_LT(run.max_rss_mb, kMaxMegabytes);
}

// A small file naming one accessor of byte deltas from 100,000 targets: 4.8 GB as floats,
// refused from the counts before any target is allocated.
TEST(GltfMorphBudget, TargetsSharingOneAccessorAreChargedBeforeAllocation) {
  TempDir dir;
  GltfFile file;
  constexpr int kVertices = 4000, kTargets = 100000;
  file.doc["meshes"] = {{{"name", "face"}, {"primitives", nlohmann::json::array()}}};
  nlohmann::json primitive = {
      {"attributes",
       {{"POSITION", file.add_data(std::vector<float>(3 * kVertices, 0.0f), kFloat, "VEC3")}}}};
  const int deltas = file.add_data(std::vector<int8_t>(3 * kVertices, 1), kByte, "VEC3", true);
  primitive["targets"] = nlohmann::json::array();
  for (int t = 0; t < kTargets; ++t) primitive["targets"].push_back({{"POSITION", deltas}});
  file.doc["meshes"][0]["primitives"].push_back(primitive);
  file.doc["nodes"] = {{{"mesh", 0}}};
  file.write_glb(dir / "shared.glb");
  const auto path = dir / "shared.glb";
  const test::ChildRun run = test::run_in_child([&] { load_gltf(path); });
  EXPECT_EQ(run.exit_code, 2) << run.message;
  EXPECT_EQ(run.message.rfind(path.string() + ": mesh 0 'face' primitive 0 morph targets brings "
                                              "the data read to ",
                              0),
            0u)
      << run.message;
  EXPECT_NE(run.message.find("more than the limit of 1024 MB"), std::string::npos) << run.message;
  EXPECT_LT(run.seconds, kMaxSeconds);
  EXPECT_LT(run.max_rss_mb, kMaxMegabytes);
}

// Many nodes instancing one mesh of many (empty) targets: each node's weights and names are
// charged, so the copies stay within the budget.
TEST(GltfMorphBudget, NodeWeightsAreChargedPerInstance) {
  TempDir dir;
  GltfFile file;
  nlohmann::json primitive = {
      {"attributes",
       {{"POSITION",
         file.add_data(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, kFloat, "VEC3")}}},
      {"targets", nlohmann::json::array()}};
  for (int t = 0; t < 20000; ++t) primitive["targets"].push_back(nlohmann::json::object());
  file.doc["meshes"] = {{{"primitives", {primitive}}}};
  for (int n = 0; n < 5000; ++n) file.doc["nodes"].push_back({{"mesh", 0}});
  file.write_glb(dir / "crowd.glb");
  GltfLoadOptions options;
  options.max_input_bytes = 64 << 20;
  const test::ChildRun run = test::run_in_child([&] { load_gltf(dir / "crowd.glb", options); });
  EXPECT_EQ(run.exit_code, 2) << run.message;
  EXPECT_NE(run.message.find("morph weights brings the data read to"), std::string::npos)
      << run.message;
  EXPECT_LT(run.seconds, kMaxSeconds);
  EXPECT_LT(run.max_rss_mb, kMaxMegabytes);
}

}  // namespace
}  // namespace morph_test
}  // namespace skinray

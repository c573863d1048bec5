// The glTF loader on files the tests write: what it reads, component type by component type.
#include "scenes/gltf_loader.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "tests/scenes/character_notes.h"
#include "tests/scenes/gltf_model.h"

namespace skinray {
namespace {

using test::GltfFile;
using test::ModelSpec;
using test::TempDir;

using test::all_notes;
using test::note_contains;

void expect_vec3(glm::vec3 actual, glm::vec3 expected, float tolerance = 0.0f) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

TEST(GltfLoader, ReadsNodesSkinsAndPartsInTraversalOrder) {
  TempDir dir;
  test::make_two_bone_model().write_gltf(dir / "model.gltf");
  const Character c = load_gltf(dir / "model.gltf");

  EXPECT_EQ(c.name, "model");
  EXPECT_EQ(c.source, (dir / "model.gltf").string());
  ASSERT_EQ(c.nodes.size(), 4u);
  EXPECT_EQ(c.nodes[0].parent, -1);
  EXPECT_EQ(c.nodes[1].parent, -1);
  EXPECT_EQ(c.nodes[2].parent, 1);
  EXPECT_EQ(c.nodes[3].parent, 1);
  EXPECT_EQ(c.nodes[1].name, "upper");
  EXPECT_EQ(c.nodes[1].rest.translation, glm::dvec3(1, 0, 0));
  EXPECT_NEAR(c.nodes[1].rest.rotation.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(c.nodes[1].rest.rotation.w, std::sqrt(0.5), 1e-12);
  EXPECT_EQ(c.nodes[2].rest.scale, glm::dvec3(2, 2, 2));
  EXPECT_FALSE(c.nodes[2].rest.matrix.has_value());

  ASSERT_EQ(c.skins.size(), 1u);
  EXPECT_EQ(c.skins[0].joints, (std::vector<int>{1, 2}));
  ASSERT_EQ(c.skins[0].inverse_bind.size(), 2u);
  EXPECT_EQ(c.skins[0].inverse_bind[1][3], glm::dvec4(-1, -1, 0, 1));  // column-major
  EXPECT_EQ(c.skins[0].inverse_bind[1][0], glm::dvec4(1, 0, 0, 0));

  // Depth-first from roots [0, 1]: node 0 (skinned quad), then node 1 -> 2 -> 3 (rigid).
  ASSERT_EQ(c.parts.size(), 2u);
  const Part& quad = c.parts[0];
  EXPECT_EQ(quad.name, "quad");
  EXPECT_EQ(quad.node, 0);
  EXPECT_EQ(quad.skin, 0);
  EXPECT_EQ(quad.source_mesh, 0);
  EXPECT_EQ(quad.source_primitive, 0);
  ASSERT_EQ(quad.mesh.positions.size(), 4u);
  expect_vec3(quad.mesh.positions[1], {1, 1.5f, 0});
  EXPECT_TRUE(quad.mesh.normals.empty());
  ASSERT_EQ(quad.mesh.triangles.size(), 2u);
  EXPECT_EQ(quad.mesh.triangles[1], glm::uvec3(2, 1, 3));
  EXPECT_EQ(quad.mesh.influences_per_vertex, 4);
  ASSERT_EQ(quad.mesh.joints.size(), 16u);
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(quad.mesh.joints[i], test::kQuadJoints[i]) << i;
    EXPECT_EQ(quad.mesh.weights[i], static_cast<float>(test::kQuadWeights[i])) << i;
  }
  const Part& tri = c.parts[1];
  EXPECT_EQ(tri.node, 3);
  EXPECT_EQ(tri.skin, -1);
  EXPECT_EQ(tri.mesh.influences_per_vertex, 0);
  ASSERT_EQ(tri.mesh.normals.size(), 3u);
  expect_vec3(tri.mesh.normals[2], {0, 0, 1});
  EXPECT_EQ(tri.mesh.triangles, (std::vector<glm::uvec3>{{0, 1, 2}}));
  EXPECT_TRUE(
      note_contains(c, "1 of 2 primitives have no NORMAL: flat-shaded as glTF 2.0 requires"))
      << all_notes(c);
}

TEST(GltfLoader, NodeMatrixOverridesTrs) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  file.doc["nodes"][2].erase("translation");
  file.doc["nodes"][2].erase("scale");
  file.doc["nodes"][2]["matrix"] = {2, 0, 0, 0, 0, 3, 0, 0, 0, 0, 4, 0, 7, 8, 9, 1};
  file.write_gltf(dir / "m.gltf");
  const Character c = load_gltf(dir / "m.gltf");
  ASSERT_TRUE(c.nodes[2].rest.matrix.has_value());
  const glm::dmat4& m = *c.nodes[2].rest.matrix;
  EXPECT_EQ(m[0][0], 2);
  EXPECT_EQ(m[1][1], 3);
  EXPECT_EQ(m[2][2], 4);
  EXPECT_EQ(m[3], glm::dvec4(7, 8, 9, 1));
}

// Every allowed JOINTS_n and WEIGHTS_n component type (glTF 2.0 3.7.3.1).
class JointWeightTypes : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(JointWeightTypes, DecodeToTheSameInfluences) {
  const auto [joint_type, weight_type] = GetParam();
  TempDir dir;
  ModelSpec spec;
  spec.joint_type = joint_type;
  spec.weight_type = weight_type;
  test::make_two_bone_model(spec).write_gltf(dir / "types.gltf");
  const Character c = load_gltf(dir / "types.gltf");
  const RestMesh& mesh = c.parts[0].mesh;
  ASSERT_EQ(mesh.weights.size(), 16u);
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(mesh.joints[i], test::kQuadJoints[i]) << i;
    // Normalized integers decode as raw / max: 0.5 is stored as 128/255 or 32768/65535.
    double expected = test::kQuadWeights[i];
    if (weight_type == test::kUnsignedByte) expected = std::lround(expected * 255) / 255.0;
    if (weight_type == test::kUnsignedShort) expected = std::lround(expected * 65535) / 65535.0;
    EXPECT_FLOAT_EQ(mesh.weights[i], static_cast<float>(expected)) << i;
  }
  if (weight_type == test::kUnsignedByte) {
    EXPECT_FLOAT_EQ(mesh.weights[4], 128.0f / 255.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(AllTypes, JointWeightTypes,
                         ::testing::Values(std::pair{test::kUnsignedByte, test::kFloat},
                                           std::pair{test::kUnsignedByte, test::kUnsignedByte},
                                           std::pair{test::kUnsignedByte, test::kUnsignedShort},
                                           std::pair{test::kUnsignedShort, test::kFloat},
                                           std::pair{test::kUnsignedShort, test::kUnsignedByte},
                                           std::pair{test::kUnsignedShort, test::kUnsignedShort}));

TEST(GltfLoader, SecondInfluenceSetGivesEightSlots) {
  TempDir dir;
  ModelSpec spec;
  spec.second_influence_set = true;
  spec.joint_type = test::kUnsignedShort;
  test::make_two_bone_model(spec).write_gltf(dir / "eight.gltf");
  const RestMesh mesh = load_gltf(dir / "eight.gltf").parts[0].mesh;
  EXPECT_EQ(mesh.influences_per_vertex, 8);
  ASSERT_EQ(mesh.joints.size(), 32u);
  // Vertex 1: slots 0..3 from JOINTS_0/WEIGHTS_0, slots 4..7 from JOINTS_1/WEIGHTS_1.
  const std::vector<uint16_t> joints(mesh.joints.begin() + 8, mesh.joints.begin() + 16);
  const std::vector<float> weights(mesh.weights.begin() + 8, mesh.weights.begin() + 16);
  EXPECT_EQ(joints, (std::vector<uint16_t>{0, 1, 0, 0, 1, 0, 0, 0}));
  EXPECT_EQ(weights, (std::vector<float>{0.5f, 0.25f, 0, 0, 0.25f, 0, 0, 0}));
  EXPECT_EQ(mesh.weights[0], 1.0f);  // vertex 0 unchanged
}

TEST(GltfLoader, InterleavedAttributesWithByteStride) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  // One bufferView holding position (12 bytes), normal (12) and 8 bytes of padding per vertex,
  // and one holding joints (4 x ubyte) + weights (4 x float) per vertex: strides 32 and 20.
  struct PositionNormal {
    float p[3], n[3], pad[2];
  };
  std::vector<PositionNormal> pn(4);
  struct JointWeight {
    uint8_t j[4];
    float w[4];
  };
  static_assert(sizeof(JointWeight) == 20);
  std::vector<JointWeight> jw(4);
  for (int v = 0; v < 4; ++v) {
    for (int c = 0; c < 3; ++c) pn[v].p[c] = test::kQuadPositions[3 * v + c];
    pn[v].n[0] = 0, pn[v].n[1] = 0, pn[v].n[2] = v + 1.0f;  // distinct, to check the offset
    pn[v].pad[0] = pn[v].pad[1] = NAN;                      // must never be read
    for (int k = 0; k < 4; ++k) {
      jw[v].j[k] = static_cast<uint8_t>(test::kQuadJoints[4 * v + k]);
      jw[v].w[k] = static_cast<float>(test::kQuadWeights[4 * v + k]);
    }
  }
  const int pn_view = file.add_view(pn, sizeof(PositionNormal));
  const int jw_view = file.add_view(jw, sizeof(JointWeight));
  auto& attributes = file.doc["meshes"][0]["primitives"][0]["attributes"];
  attributes["POSITION"] = file.add_accessor(pn_view, 0, test::kFloat, 4, "VEC3");
  attributes["NORMAL"] = file.add_accessor(pn_view, 12, test::kFloat, 4, "VEC3");
  attributes["JOINTS_0"] = file.add_accessor(jw_view, 0, test::kUnsignedByte, 4, "VEC4");
  attributes["WEIGHTS_0"] = file.add_accessor(jw_view, 4, test::kFloat, 4, "VEC4");
  file.write_gltf(dir / "stride.gltf");

  const RestMesh mesh = load_gltf(dir / "stride.gltf").parts[0].mesh;
  ASSERT_EQ(mesh.positions.size(), 4u);
  for (int v = 0; v < 4; ++v) {
    expect_vec3(mesh.positions[v], {test::kQuadPositions[3 * v], test::kQuadPositions[3 * v + 1],
                                    test::kQuadPositions[3 * v + 2]});
    expect_vec3(mesh.normals[v], {0, 0, v + 1.0f});
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(mesh.joints[4 * v + k], test::kQuadJoints[4 * v + k]);
      EXPECT_EQ(mesh.weights[4 * v + k], static_cast<float>(test::kQuadWeights[4 * v + k]));
    }
  }
}

TEST(GltfLoader, SparseAccessorsOverrideAndFillZeros) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  // POSITION: a base of zeros-but-vertex-3, with sparse values for vertices 2, 0 and 1
  // (indices in any order). TEXCOORD_0: no bufferView at all (zeros) plus one sparse value.
  const std::vector<float> base = {9, 9, 9, 9, 9, 9, 9, 9, 9, 1, 2, 0};
  const int position = file.add_data(base, test::kFloat, "VEC3");
  const int indices_view = file.add_view(std::vector<uint16_t>{2, 0, 1, 0});
  const int values_view = file.add_view(std::vector<float>{2, 0, 0, 1, 0, 0, 1, 1.5f, 0});
  file.accessor(position)["sparse"] = {
      {"count", 3},
      {"indices", {{"bufferView", indices_view}, {"componentType", test::kUnsignedShort}}},
      {"values", {{"bufferView", values_view}}}};
  const int uv = file.add_accessor(-1, 0, test::kFloat, 4, "VEC2");
  const int uv_index = file.add_view(std::vector<uint8_t>{3, 0, 0, 0});
  const int uv_value = file.add_view(std::vector<float>{0.25f, 0.75f});
  file.accessor(uv)["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", uv_index}, {"componentType", test::kUnsignedByte}}},
      {"values", {{"bufferView", uv_value}}}};
  auto& attributes = file.doc["meshes"][0]["primitives"][0]["attributes"];
  attributes["POSITION"] = position;
  attributes["TEXCOORD_0"] = uv;
  file.write_gltf(dir / "sparse.gltf");

  const RestMesh mesh = load_gltf(dir / "sparse.gltf").parts[0].mesh;
  ASSERT_EQ(mesh.positions.size(), 4u);
  for (int v = 0; v < 4; ++v)
    expect_vec3(mesh.positions[v], {test::kQuadPositions[3 * v], test::kQuadPositions[3 * v + 1],
                                    test::kQuadPositions[3 * v + 2]});
  ASSERT_EQ(mesh.uvs.size(), 4u);
  EXPECT_EQ(mesh.uvs[0], glm::vec2(0, 0));
  EXPECT_EQ(mesh.uvs[2], glm::vec2(0, 0));
  EXPECT_EQ(mesh.uvs[3], glm::vec2(0.25f, 0.75f));
}

TEST(GltfLoader, MissingIndicesGiveSequentialTriangles) {
  TempDir dir;
  ModelSpec spec;
  spec.indexed = false;
  test::make_two_bone_model(spec).write_gltf(dir / "soup.gltf");
  const Character c = load_gltf(dir / "soup.gltf");
  const RestMesh& mesh = c.parts[0].mesh;
  ASSERT_EQ(mesh.positions.size(), 6u);
  EXPECT_EQ(mesh.triangles, (std::vector<glm::uvec3>{{0, 1, 2}, {3, 4, 5}}));
  expect_vec3(mesh.positions[4], {1, 1.5f, 0});  // corner 4 is quad vertex 1
  EXPECT_TRUE(note_contains(c, "1 of 2 primitives not indexed")) << all_notes(c);
}

TEST(GltfLoader, GlbAndExternalBufferReadTheSameData) {
  TempDir dir;
  const GltfFile file = test::make_two_bone_model();
  file.write_glb(dir / "model.glb");
  GltfFile(file).write_gltf(dir / "external.gltf", "external.bin");
  const Character glb = load_gltf(dir / "model.glb");
  const Character external = load_gltf(dir / "external.gltf");
  for (const Character* c : {&glb, &external}) {
    ASSERT_EQ(c->parts.size(), 2u);
    EXPECT_EQ(c->parts[0].mesh.positions,
              std::vector<glm::vec3>({{1, 0, 0}, {1, 1.5f, 0}, {2, 0, 0}, {1, 2, 0}}));
    EXPECT_EQ(c->parts[0].mesh.weights[5], 0.5f);
    EXPECT_EQ(c->skins[0].inverse_bind[0][3], glm::dvec4(-1, 0, 0, 1));
  }
  EXPECT_EQ(glb.name, "model");
}

TEST(GltfLoader, MaterialsKeepBaseColorFactorAndDecodedTexture) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  const int image_view = file.add_view(test::tiny_bmp());
  file.doc["images"] = {{{"bufferView", image_view}, {"mimeType", "image/bmp"}}};
  file.doc["textures"] = {{{"source", 0}}};
  file.doc["materials"] = {
      {{"name", "skin"},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.5, 0.25, 1.0, 1.0}}, {"baseColorTexture", {{"index", 0}}}}}},
      {{"name", "plain"}}};
  file.doc["meshes"][0]["primitives"][0]["material"] = 0;
  file.doc["meshes"][1]["primitives"][0]["material"] = 1;
  file.write_gltf(dir / "mat.gltf");

  const Character c = load_gltf(dir / "mat.gltf");
  ASSERT_EQ(c.materials.size(), 2u);
  EXPECT_EQ(c.parts[0].material, 0);
  EXPECT_EQ(c.parts[1].material, 1);
  EXPECT_EQ(c.materials[0].name, "skin");
  EXPECT_EQ(c.materials[0].base_color_factor, glm::vec4(0.5f, 0.25f, 1.0f, 1.0f));
  EXPECT_EQ(c.materials[1].base_color_factor, glm::vec4(1.0f));
  EXPECT_EQ(c.materials[1].base_color_texture, -1);
  ASSERT_EQ(c.materials[0].base_color_texture, 0);
  ASSERT_EQ(c.textures.size(), 1u);
  const Texture& t = c.textures[0];
  EXPECT_EQ(t.width, 2);
  EXPECT_EQ(t.height, 1);
  // tinygltf's stb_image path expands to RGBA.
  ASSERT_EQ(t.channels, 4);
  EXPECT_EQ(t.pixels, (std::vector<uint8_t>{255, 0, 0, 255, 0, 0, 255, 255}));

  const Character untextured = load_gltf(dir / "mat.gltf", GltfLoadOptions{false});
  EXPECT_TRUE(untextured.textures.empty());
  EXPECT_EQ(untextured.materials[0].base_color_texture, -1);
}

TEST(GltfLoader, MetallicRoughnessFactorsAndTheirTextureOnlyWhenAskedFor) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  const int image_view = file.add_view(test::tiny_bmp());
  file.doc["images"] = {{{"bufferView", image_view}, {"mimeType", "image/bmp"}}};
  file.doc["textures"] = {{{"source", 0}}};
  file.doc["materials"] = {
      {{"name", "metal"},
       {"pbrMetallicRoughness",
        {{"metallicFactor", 0.75},
         {"roughnessFactor", 0.25},
         {"metallicRoughnessTexture", {{"index", 0}}}}}},
      {{"name", "defaults"}},
      {{"name", "out of range"},
       {"pbrMetallicRoughness", {{"metallicFactor", 3.0}, {"roughnessFactor", -1.0}}}}};
  file.doc["meshes"][0]["primitives"][0]["material"] = 0;
  file.doc["meshes"][1]["primitives"][0]["material"] = 1;
  file.write_gltf(dir / "pbr.gltf");

  const Character plain = load_gltf(dir / "pbr.gltf");
  ASSERT_EQ(plain.materials.size(), 3u);
  EXPECT_EQ(plain.materials[0].metallic_factor, 0.75f);
  EXPECT_EQ(plain.materials[0].roughness_factor, 0.25f);
  EXPECT_EQ(plain.materials[0].metallic_roughness_texture, -1);  // not decoded unless asked
  EXPECT_TRUE(plain.textures.empty());
  // The specification's defaults, and its range [0, 1].
  EXPECT_EQ(plain.materials[1].metallic_factor, 1.0f);
  EXPECT_EQ(plain.materials[1].roughness_factor, 1.0f);
  EXPECT_EQ(plain.materials[2].metallic_factor, 1.0f);
  EXPECT_EQ(plain.materials[2].roughness_factor, 0.0f);

  GltfLoadOptions options;
  options.load_metallic_roughness_textures = true;
  const Character textured = load_gltf(dir / "pbr.gltf", options);
  ASSERT_EQ(textured.materials[0].metallic_roughness_texture, 0);
  EXPECT_EQ(textured.textures.at(0).width, 2);
}

TEST(GltfLoader, ARequiredExtensionThatMayChangeTheGeometryIsRefusedByName) {
  TempDir dir;
  for (const char* extension : {"EXT_mesh_gpu_instancing", "ACME_unknown_geometry"}) {
    GltfFile file = test::make_two_bone_model();
    file.doc["extensionsUsed"] = {extension};
    file.doc["extensionsRequired"] = {extension};
    file.write_gltf(dir / "required.gltf");
    try {
      load_gltf(dir / "required.gltf");
      ADD_FAILURE() << extension << " was loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("required.gltf: requires ") + extension +
                                           ", which skinray cannot read"),
                std::string::npos)
          << e.what();
    }
    // Used but not required: the file stays readable without it.
    file.doc["extensionsRequired"] = nlohmann::json::array();
    file.write_gltf(dir / "used.gltf");
    EXPECT_NO_THROW(load_gltf(dir / "used.gltf"));
  }
}

TEST(GltfLoader, TextureTransformsAreReadAndApplyAsTheExtensionWrites) {
  // uv' = T R S uv with R = [cos, sin; -sin, cos]: a quarter turn takes (1, 0) to (0, -1).
  const UvTransform turn{.offset = {0.5f, 0.25f}, .rotation = float(M_PI / 2), .scale = {2, 3}};
  const glm::vec2 moved = turn.apply({1.0f, 1.0f});  // scaled (2, 3), turned (3, -2)
  EXPECT_NEAR(moved.x, 3.5f, 1e-6f);
  EXPECT_NEAR(moved.y, -1.75f, 1e-6f);
  EXPECT_TRUE(UvTransform{}.identity());

  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  const int image_view = file.add_view(test::tiny_bmp());
  file.doc["images"] = {{{"bufferView", image_view}, {"mimeType", "image/bmp"}}};
  file.doc["textures"] = {{{"source", 0}}};
  const nlohmann::json transform = {
      {"offset", {0.5, 0.25}}, {"rotation", 0.3}, {"scale", {2.0, 3.0}}};
  file.doc["materials"] = {
      {{"pbrMetallicRoughness",
        {{"baseColorTexture",
          {{"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}}}}}},
      // Its texCoord override: TEXCOORD_1, which a base colour cannot read.
      {{"pbrMetallicRoughness",
        {{"baseColorTexture",
          {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"texCoord", 1}}}}}}}}}},
      {{"pbrMetallicRoughness",
        {{"baseColorTexture",
          {{"index", 0},
           {"extensions", {{"KHR_texture_transform", {{"offset", {1.0, "x"}}}}}}}}}}}};
  file.doc["extensionsUsed"] = {"KHR_texture_transform"};
  file.write_gltf(dir / "transform.gltf");
  const Character c = load_gltf(dir / "transform.gltf");
  const UvTransform& t = c.materials[0].base_color_transform;
  EXPECT_EQ(t.offset, glm::vec2(0.5f, 0.25f));
  EXPECT_FLOAT_EQ(t.rotation, 0.3f);
  EXPECT_EQ(t.scale, glm::vec2(2.0f, 3.0f));
  EXPECT_EQ(c.materials[0].base_color_texture, 0);
  EXPECT_EQ(c.materials[1].base_color_texture, -1);
  EXPECT_TRUE(note_contains(c, "material 1: base color texture uses TEXCOORD_1")) << all_notes(c);
  EXPECT_TRUE(c.materials[2].base_color_transform.identity());
  EXPECT_TRUE(note_contains(c, "material 2: base color texture: malformed KHR_texture_transform"))
      << all_notes(c);
  ASSERT_EQ(c.extensions.size(), 1u);
  EXPECT_TRUE(c.extensions[0].supported);
}

TEST(GltfLoader, UnsupportedFeaturesBecomeOneLineWarnings) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  const int offsets = file.add_data(std::vector<float>(12, 0.1f), test::kFloat, "VEC3");
  file.doc["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", offsets}}};
  file.doc["meshes"][0]["weights"] = {0.5};
  file.doc["extensionsUsed"] = {"KHR_materials_variants", "KHR_materials_pbrSpecularGlossiness",
                                "KHR_mesh_quantization", "KHR_draco_mesh_compression"};
  file.doc["extensionsRequired"] = {"KHR_materials_pbrSpecularGlossiness"};
  // A points primitive next to the triangles.
  file.doc["meshes"][1]["primitives"].push_back(file.doc["meshes"][1]["primitives"][0]);
  file.doc["meshes"][1]["primitives"][1]["mode"] = 0;
  const int times = file.add_data(std::vector<float>{0, 1}, test::kFloat, "SCALAR");
  const int morph = file.add_data(std::vector<float>{0, 1}, test::kFloat, "SCALAR");
  file.doc["animations"] = {
      {{"name", "blink"},
       {"samplers", {{{"input", times}, {"output", morph}}}},
       {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}}};
  file.write_gltf(dir / "warn.gltf");

  const Character c = load_gltf(dir / "warn.gltf");
  ASSERT_EQ(c.parts.size(), 2u);  // the points primitive is skipped
  // Morph targets and their animation are read (gltf_morph_test.cpp), no longer warned about;
  // the rest positions stay as stored.
  EXPECT_EQ(c.parts[0].mesh.positions[0], glm::vec3(1, 0, 0));
  ASSERT_EQ(c.parts[0].mesh.morph_targets.size(), 1u);
  EXPECT_EQ(c.parts[0].mesh.morph_targets[0].positions[0], glm::vec3(0.1f));
  EXPECT_EQ(c.nodes[0].morph_weights, std::vector<float>{0.5f});
  ASSERT_EQ(c.animations.at(0).channels.size(), 1u);
  EXPECT_EQ(c.animations[0].channels[0].path, AnimatedPath::kWeights);
  EXPECT_FALSE(note_contains(c, "morph")) << all_notes(c);
  EXPECT_TRUE(note_contains(c, "warning: unsupported extensions ignored: KHR_materials_variants"))
      << all_notes(c);
  // A required material extension: the core material is the fallback.
  EXPECT_TRUE(note_contains(c,
                            "warning: required extensions not supported, shading falls back to the "
                            "core material: KHR_materials_pbrSpecularGlossiness"))
      << all_notes(c);
  ASSERT_EQ(c.extensions.size(), 4u);
  EXPECT_EQ(c.extensions[1].name, "KHR_materials_pbrSpecularGlossiness");
  EXPECT_TRUE(c.extensions[1].required);
  EXPECT_FALSE(c.extensions[1].supported);
  EXPECT_TRUE(c.extensions[2].supported);  // KHR_mesh_quantization
  EXPECT_FALSE(c.extensions[2].required);
  EXPECT_FALSE(note_contains(c, "KHR_mesh_quantization")) << all_notes(c);
  EXPECT_FALSE(note_contains(c, "KHR_draco_mesh_compression"))
      << all_notes(c);  // used by none here
  EXPECT_TRUE(note_contains(c, "mesh 1 'tri' primitive 1: mode 0 (not triangles) ignored"))
      << all_notes(c);
  ASSERT_EQ(c.animations.size(), 1u);
  for (const std::string& note : c.notes) EXPECT_EQ(note.find('\n'), std::string::npos);
}

TEST(GltfLoader, Vrm0AvatarsFaceMinusZ) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  file.write_gltf(dir / "plain.gltf");
  EXPECT_FALSE(load_gltf(dir / "plain.gltf").front_faces_minus_z);
  // VRM 1.0 (VRMC_vrm) faces glTF's +Z.
  file.doc["extensionsUsed"] = {"VRMC_vrm"};
  file.write_gltf(dir / "vrm1.gltf");
  EXPECT_FALSE(load_gltf(dir / "vrm1.gltf").front_faces_minus_z);
  // VRM 0.x faces -Z; the extension is still named as ignored.
  file.doc["extensionsUsed"] = {"KHR_materials_unlit", "VRM"};
  file.write_gltf(dir / "vrm0.gltf");
  const Character vrm0 = load_gltf(dir / "vrm0.gltf");
  EXPECT_TRUE(vrm0.front_faces_minus_z);
  EXPECT_TRUE(
      note_contains(vrm0, "warning: unsupported extensions ignored: KHR_materials_unlit, VRM"))
      << all_notes(vrm0);
}

TEST(GltfLoader, FileWithoutSkinLoadsRigidParts) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  file.doc.erase("skins");
  file.doc["nodes"][0].erase("skin");
  file.write_gltf(dir / "rigid.gltf");
  const Character c = load_gltf(dir / "rigid.gltf");
  EXPECT_TRUE(c.skins.empty());
  ASSERT_EQ(c.parts.size(), 2u);
  EXPECT_EQ(c.parts[0].skin, -1);
  EXPECT_EQ(c.parts[0].node, 0);
  EXPECT_EQ(c.parts[0].mesh.influences_per_vertex, 0);
  EXPECT_TRUE(note_contains(c, "has JOINTS_0 but its node has no skin")) << all_notes(c);
}

TEST(GltfLoader, SeveralSkinsAndNoSceneListTraversesRoots) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  // A second skin over the same joints in the other order, used by a second skinned node.
  file.doc["skins"].push_back({{"joints", {2, 1}}});
  file.doc["nodes"].push_back({{"mesh", 0}, {"skin", 1}});
  file.doc.erase("scenes");
  file.doc.erase("scene");
  file.write_gltf(dir / "skins.gltf");
  const Character c = load_gltf(dir / "skins.gltf");
  ASSERT_EQ(c.skins.size(), 2u);
  EXPECT_EQ(c.skins[1].joints, (std::vector<int>{2, 1}));
  EXPECT_EQ(c.skins[1].inverse_bind[0], glm::dmat4(1.0));  // no inverseBindMatrices: identity
  ASSERT_EQ(c.parts.size(), 3u);                           // roots 0, 1 (-> 3), 4
  EXPECT_EQ(c.parts[0].node, 0);
  EXPECT_EQ(c.parts[1].node, 3);
  EXPECT_EQ(c.parts[2].node, 4);
  EXPECT_EQ(c.parts[2].skin, 1);
  EXPECT_EQ(c.parts[2].source_mesh, 0);
}

}  // namespace
}  // namespace skinray

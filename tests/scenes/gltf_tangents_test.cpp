// Tangents and normal maps in glTF: TANGENT read as stored, ignored without NORMAL, MikkTSpace
// tangents generated for normal-mapped primitives over the map's texture coordinates (checked
// against the reference code's output through the loader), and the normal texture's fields.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "scenes/gltf_loader.h"
#include "tests/scenes/character_notes.h"
#include "tests/scenes/gltf_sheet_model.h"

namespace skinray {
namespace {

using test::GltfFile;
using test::sheet_model;
using test::SheetSpec;
using test::TempDir;

Character load(GltfFile file, const TempDir& dir, GltfLoadOptions options = {}) {
  file.write_gltf(dir / "sheet.gltf");
  return load_gltf(dir / "sheet.gltf", options);
}

using test::all_notes;

// The tangent each corner of the loaded part reads through its vertex.
std::vector<glm::vec4> corner_tangents(const RestMesh& mesh) {
  std::vector<glm::vec4> corners;
  for (const glm::uvec3& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) corners.push_back(mesh.tangents[t[k]]);
  return corners;
}

TEST(GltfTangents, NormalMappedPrimitiveGetsTheReferenceMikkTSpaceTangents) {
  TempDir dir;
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  const Character c = load(sheet_model(sheet, {}), dir);
  ASSERT_EQ(c.parts.size(), 1u);
  const RestMesh& mesh = c.parts[0].mesh;
  EXPECT_EQ(mesh.tangent_source, RestMesh::TangentSource::kGenerated);
  ASSERT_EQ(mesh.tangents.size(), mesh.positions.size());
  test::expect_reference_tangents(sheet, corner_tangents(mesh), "loaded");
  // The five vertices of the mirror line are copied, and the loader says so.
  EXPECT_EQ(mesh.positions.size(), test::rest_mesh(sheet, true).positions.size() + 5);
  EXPECT_NE(
      all_notes(c).find("tangents generated (MikkTSpace) for 1 of 1 primitives without "
                        "TANGENT; 5 vertices copied where their triangles give them two frames"),
      std::string::npos)
      << all_notes(c);
  // The normal texture: its scale and set kept, its pixels decoded for shading.
  ASSERT_EQ(c.materials.size(), 1u);
  EXPECT_EQ(c.materials[0].normal_texcoord, 0);
  EXPECT_FLOAT_EQ(c.materials[0].normal_scale, 0.75f);
  ASSERT_EQ(c.textures.size(), 1u);
  EXPECT_EQ(c.materials[0].normal_texture, 0);
  EXPECT_EQ(c.textures[0].pixels.size(),
            std::size_t(c.textures[0].width) * c.textures[0].height * 4);
}

TEST(GltfTangents, TheMapsOwnTexcoordSetIsUsed) {
  TempDir dir;
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  SheetSpec spec;
  spec.normal_texcoord = 1;
  const Character c = load(sheet_model(sheet, spec), dir);
  const RestMesh& mesh = c.parts[0].mesh;
  ASSERT_EQ(mesh.normal_map_uvs.size(), mesh.positions.size());
  ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
  EXPECT_EQ(mesh.normal_map_texcoords().data(), mesh.normal_map_uvs.data());
  test::expect_reference_tangents(sheet, corner_tangents(mesh), "TEXCOORD_1");
}

TEST(GltfTangents, AMissingTexcoordSetMeansNoNormalMapAndSaysSo) {
  TempDir dir;
  SheetSpec spec;
  spec.normal_texcoord = 1;
  spec.write_texcoord = false;
  const Character c = load(sheet_model(test::reference_mesh("mirrored_sheet"), spec), dir);
  EXPECT_TRUE(c.parts[0].mesh.tangents.empty());
  EXPECT_EQ(c.parts[0].mesh.tangent_source, RestMesh::TangentSource::kNone);
  EXPECT_NE(all_notes(c).find("warning: mesh 0 'sheet' primitive 0: its material's normal map "
                              "reads TEXCOORD_1, which the primitive lacks: no normal map"),
            std::string::npos)
      << all_notes(c);
}

TEST(GltfTangents, ANormalMapOnAnUnreadTexcoordSetIsAWarningNotAFailure) {
  TempDir dir;
  SheetSpec spec;
  spec.normal_texcoord = 9;
  spec.write_texcoord = false;
  const Character c = load(sheet_model(test::reference_mesh("mirrored_sheet"), spec), dir);
  EXPECT_EQ(c.materials[0].normal_texcoord, -1);
  EXPECT_TRUE(c.parts[0].mesh.tangents.empty());
  EXPECT_NE(all_notes(c).find("warning: material 0: normal texture reads TEXCOORD_9 (at most "
                              "TEXCOORD_7 is read): no normal map"),
            std::string::npos)
      << all_notes(c);
}

TEST(GltfTangents, ATangentAccessorOfTheWrongCountIsRefused) {
  TempDir dir;
  SheetSpec spec;
  spec.tangents.assign(4 * 3, 1.0f);  // 3 elements for 45 vertices
  GltfFile file = sheet_model(test::reference_mesh("mirrored_sheet"), spec);
  file.write_gltf(dir / "sheet.gltf");
  try {
    load_gltf(dir / "sheet.gltf");
    FAIL() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("TANGENT: 3 elements for 45 vertices"), std::string::npos)
        << e.what();
  }
}

TEST(GltfTangents, FileTangentsAreReadAsStoredWithTheirSign) {
  TempDir dir;
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  const std::size_t vertices = test::rest_mesh(sheet, true).positions.size();
  SheetSpec spec;
  for (std::size_t v = 0; v < vertices; ++v) {
    // Unnormalized on purpose, and w written as 0.5 / -2 (its sign is what counts).
    spec.tangents.insert(spec.tangents.end(), {0.0f, 2.0f, 0.5f, v % 2 ? -2.0f : 0.5f});
  }
  const Character c = load(sheet_model(sheet, spec), dir);
  const RestMesh& mesh = c.parts[0].mesh;
  EXPECT_EQ(mesh.tangent_source, RestMesh::TangentSource::kFile);
  ASSERT_EQ(mesh.tangents.size(), vertices);  // nothing generated, nothing copied
  for (std::size_t v = 0; v < vertices; ++v)
    EXPECT_EQ(mesh.tangents[v], glm::vec4(0.0f, 2.0f, 0.5f, v % 2 ? -1.0f : 1.0f)) << v;
  EXPECT_EQ(all_notes(c).find("tangents generated"), std::string::npos);
}

TEST(GltfTangents, TangentsWithoutNormalsAreIgnoredAsGltfSays) {
  TempDir dir;
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  SheetSpec spec;
  spec.normals = false;
  spec.tangents.assign(4 * test::rest_mesh(sheet, true).positions.size(), 1.0f);
  const Character c = load(sheet_model(sheet, spec), dir);
  EXPECT_TRUE(c.parts[0].mesh.tangents.empty());
  EXPECT_NE(all_notes(c).find("1 of 1 primitives have TANGENT but no NORMAL: tangents ignored"),
            std::string::npos)
      << all_notes(c);
}

TEST(GltfTangents, WithoutANormalMapTangentsAreGeneratedOnlyWhenAsked) {
  TempDir dir;
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  SheetSpec spec;
  spec.normal_map = false;
  const GltfFile file = sheet_model(sheet, spec);
  const Character plain = load(file, dir);
  EXPECT_TRUE(plain.parts[0].mesh.tangents.empty());
  EXPECT_EQ(plain.materials[0].normal_texcoord, -1);
  GltfLoadOptions all;
  all.tangents = TangentGeneration::kTextured;
  const Character textured = load(file, dir, all);
  test::expect_reference_tangents(sheet, corner_tangents(textured.parts[0].mesh), "asked");
}

TEST(GltfTangents, NormalMapTexcoordSetIsKnownWithoutDecodingTextures) {
  TempDir dir;
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  GltfLoadOptions no_textures;
  no_textures.load_textures = false;
  const Character c = load(sheet_model(sheet, {}), dir, no_textures);
  EXPECT_EQ(c.materials[0].normal_texcoord, 0);
  EXPECT_TRUE(c.textures.empty());
  test::expect_reference_tangents(sheet, corner_tangents(c.parts[0].mesh), "no textures");
}

TEST(GltfTangents, TheNormalMapsTextureTransformMovesItsCoordinatesAndTheTangentsFollow) {
  TempDir dir;
  SheetSpec spec;
  spec.texture_transform = true;  // scale (2, 2)
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  const Character c = load(sheet_model(sheet, spec), dir);
  const RestMesh& mesh = c.parts[0].mesh;
  EXPECT_EQ(c.materials[0].normal_transform.scale, glm::vec2(2.0f));
  ASSERT_EQ(mesh.normal_map_uvs.size(), mesh.uvs.size());
  for (std::size_t v = 0; v < mesh.uvs.size(); ++v)
    EXPECT_EQ(mesh.normal_map_uvs[v], 2.0f * mesh.uvs[v]) << "vertex " << v;
  // A uniform scale leaves every tangent's direction: the reference code's, as untransformed.
  test::expect_reference_tangents(sheet, corner_tangents(mesh), "scaled normal map");
  EXPECT_EQ(all_notes(c).find("KHR_texture_transform"), std::string::npos) << all_notes(c);
}

// The shared character with UVs and normals, CesiumMan (none has a normal map, so tangents are
// asked for every textured primitive): every corner's tangent is the reference code's
// (tests/reference/mikktspace_cesium_man.*), a unit vector in the tangent plane.
TEST(GltfTangents, CesiumManGetsTheReferenceMikkTSpaceTangents) {
  const std::filesystem::path model =
      std::filesystem::path(SKINRAY_SHARED_MODELS) / "CesiumMan.glb";
  if (!std::filesystem::exists(model))
    GTEST_SKIP() << "shared model " << model << " is absent; real-file test skipped";
  GltfLoadOptions options;
  options.load_textures = false;
  options.tangents = TangentGeneration::kTextured;
  const Character c = load_gltf(model, options);
  ASSERT_EQ(c.parts.size(), 1u);
  const RestMesh& mesh = c.parts[0].mesh;
  ASSERT_EQ(mesh.tangent_source, RestMesh::TangentSource::kGenerated);
  // 284 of its 3273 vertices get 299 copies: the frames of its mirrored UV layout.
  ASSERT_EQ(mesh.positions.size(), 3273u + 299u);
  ASSERT_EQ(mesh.tangents.size(), mesh.positions.size());
  std::ifstream in(std::string(SKINRAY_SOURCE_DIR) + "/tests/reference/mikktspace_cesium_man.f32",
                   std::ios::binary);
  std::vector<glm::vec4> expected(3 * mesh.triangles.size());
  in.read(reinterpret_cast<char*>(expected.data()),
          static_cast<std::streamsize>(expected.size() * sizeof(glm::vec4)));
  ASSERT_TRUE(in && in.peek() == EOF) << "the reference holds another corner count";
  test::ReferenceMesh reference;
  reference.name = "CesiumMan";
  reference.tangents = expected;
  test::expect_reference_tangents(reference, corner_tangents(mesh), "loaded");
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::vec4 t = mesh.tangents[v];
    ASSERT_NEAR(glm::length(glm::vec3(t)), 1.0f, 1e-5f) << v;
    ASSERT_NEAR(glm::dot(glm::vec3(t), glm::normalize(mesh.normals[v])), 0.0f, 1e-3f) << v;
  }
  EXPECT_NE(
      all_notes(c).find("tangents generated (MikkTSpace) for 1 of 1 primitives without "
                        "TANGENT; 284 vertices copied where their triangles give them two frames"),
      std::string::npos)
      << all_notes(c);
}

}  // namespace
}  // namespace skinray

// Valid glTF that the loader used to refuse: textures it cannot decode (WebP, KTX2, a corrupt
// PNG: the file loads, with a fallback or the base colour factor and a note), a buffer with no
// uri that nothing reads, and indices without a bufferView (zeros, maybe sparse).
#include <algorithm>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "scenes/gltf_loader.h"
#include "tests/scenes/character_notes.h"
#include "tests/scenes/gltf_model.h"

namespace skinray {
namespace {

using test::GltfFile;
using test::TempDir;

// Bytes that start like a WebP (RIFF....WEBPVP8 ) but that stb_image does not decode.
std::vector<uint8_t> webp_bytes() {
  const std::string text = std::string("RIFF\x1a\0\0\0WEBPVP8 \x0e\0\0\0", 20) + "0123456789abcd";
  return std::vector<uint8_t>(text.begin(), text.end());
}

// A PNG signature and IHDR chunk start, then garbage.
std::vector<uint8_t> corrupt_png() {
  const std::string text = std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16) + "not an image";
  return std::vector<uint8_t>(text.begin(), text.end());
}

// The two-bone model whose quad has material 0 (factor 0.5, 0.25, 1, 1) with base colour
// texture 0 = `texture`; `images` are (bytes, mimeType) in bufferViews.
GltfFile textured_model(const nlohmann::json& texture,
                        const std::vector<std::pair<std::vector<uint8_t>, std::string>>& images,
                        const std::vector<std::string>& extensions) {
  GltfFile file = test::make_two_bone_model();
  file.doc["images"] = nlohmann::json::array();
  for (const auto& [bytes, mime] : images)
    file.doc["images"].push_back({{"bufferView", file.add_view(bytes)}, {"mimeType", mime}});
  file.doc["textures"] = {texture};
  file.doc["materials"] = {
      {{"pbrMetallicRoughness",
        {{"baseColorFactor", {0.5, 0.25, 1.0, 1.0}}, {"baseColorTexture", {{"index", 0}}}}}}};
  file.doc["meshes"][0]["primitives"][0]["material"] = 0;
  if (!extensions.empty()) file.doc["extensionsUsed"] = extensions;
  return file;
}

using test::all_notes;

bool has_note(const Character& c, const std::string& note) {
  return std::find(c.notes.begin(), c.notes.end(), note) != c.notes.end();
}

// A WebP base colour texture whose core fallback source is a BMP (kBmpPixels).
void write_webp_with_bmp_fallback(const std::filesystem::path& path) {
  textured_model({{"source", 1}, {"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}},
                 {{webp_bytes(), "image/webp"}, {test::tiny_bmp(), "image/bmp"}},
                 {"EXT_texture_webp"})
      .write_gltf(path);
}

const std::vector<uint8_t> kBmpPixels = {255, 0, 0, 255, 0, 0, 255, 255};

TEST(GltfValidFiles, WebpTextureUsesItsCoreFallbackSource) {
  TempDir dir;
  write_webp_with_bmp_fallback(dir / "webp.gltf");
  const Character c = load_gltf(dir / "webp.gltf");
  ASSERT_EQ(c.materials[0].base_color_texture, 0);
  ASSERT_EQ(c.textures.size(), 1u);
  EXPECT_EQ(c.textures[0].pixels, kBmpPixels);
}

// `info` reads textures' headers only: the same textures and notes, no pixels.
TEST(GltfValidFiles, TextureHeadersWithoutPixelsGiveTheSameTexturesAndNotes) {
  TempDir dir;
  write_webp_with_bmp_fallback(dir / "webp.gltf");
  GltfLoadOptions headers;
  headers.decode_texture_pixels = false;
  const Character decoded = load_gltf(dir / "webp.gltf"),
                  checked = load_gltf(dir / "webp.gltf", headers);
  ASSERT_EQ(checked.materials[0].base_color_texture, 0);
  ASSERT_EQ(checked.textures.size(), 1u);
  EXPECT_EQ(checked.textures[0].width, decoded.textures[0].width);
  EXPECT_EQ(checked.textures[0].height, decoded.textures[0].height);
  EXPECT_TRUE(checked.textures[0].pixels.empty());
  EXPECT_EQ(checked.notes, decoded.notes);
  textured_model({{"source", 0}}, {{corrupt_png(), "image/png"}}, {}).write_gltf(dir / "bad.gltf");
  EXPECT_EQ(load_gltf(dir / "bad.gltf", headers).notes, load_gltf(dir / "bad.gltf").notes);
}

TEST(GltfValidFiles, WebpTextureWithoutFallbackKeepsTheFactorAndSaysSo) {
  TempDir dir;
  textured_model({{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}},
                 {{webp_bytes(), "image/webp"}}, {"EXT_texture_webp"})
      .write_gltf(dir / "webp.gltf");
  const Character c = load_gltf(dir / "webp.gltf");
  EXPECT_EQ(c.materials[0].base_color_texture, -1);
  EXPECT_EQ(c.materials[0].base_color_factor, glm::vec4(0.5f, 0.25f, 1.0f, 1.0f));
  EXPECT_TRUE(c.textures.empty());
  EXPECT_TRUE(has_note(c,
                       "warning: material 0: base color texture 0 could not be decoded (image 0 "
                       "(image/webp): unknown image type): base colour factor used"))
      << all_notes(c);
  EXPECT_EQ(c.parts.size(), 2u);
}

TEST(GltfValidFiles, Ktx2AndCorruptPngTexturesKeepTheFactor) {
  TempDir dir;
  const std::string ktx2("\xabKTX 20\xbb\r\n\x1a\n", 12);
  textured_model({{"extensions", {{"KHR_texture_basisu", {{"source", 0}}}}}},
                 {{std::vector<uint8_t>(ktx2.begin(), ktx2.end()), "image/ktx2"}},
                 {"KHR_texture_basisu"})
      .write_gltf(dir / "ktx2.gltf");
  const Character ktx = load_gltf(dir / "ktx2.gltf");
  EXPECT_EQ(ktx.materials[0].base_color_texture, -1);
  EXPECT_TRUE(has_note(ktx,
                       "warning: material 0: base color texture 0 could not be decoded (image 0 "
                       "(image/ktx2): unknown image type): base colour factor used"))
      << all_notes(ktx);

  textured_model({{"source", 0}}, {{corrupt_png(), "image/png"}}, {})
      .write_gltf(dir / "corrupt.gltf");
  const Character png = load_gltf(dir / "corrupt.gltf");
  EXPECT_EQ(png.materials[0].base_color_texture, -1);
  EXPECT_EQ(png.materials[0].base_color_factor, glm::vec4(0.5f, 0.25f, 1.0f, 1.0f));
  EXPECT_TRUE(has_note(png,
                       "warning: material 0: base color texture 0 could not be decoded (image 0 "
                       "(image/png): unknown image type): base colour factor used"))
      << all_notes(png);
}

// A .gltf whose second buffer has no uri: valid while nothing reads it.
TEST(GltfValidFiles, BufferWithoutUriThatNothingReadsIsAccepted) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  file.write_gltf(dir / "m.gltf");
  std::ifstream in(dir / "m.gltf");
  nlohmann::json doc = nlohmann::json::parse(in);
  doc["buffers"].push_back({{"byteLength", 64}});
  std::ofstream(dir / "m.gltf") << doc.dump();
  const Character c = load_gltf(dir / "m.gltf");
  EXPECT_EQ(c.parts.size(), 2u);
  EXPECT_EQ(c.parts[0].mesh.positions[1], glm::vec3(1, 1.5f, 0));

  // Read through a bufferView, it is an error that says why.
  doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 48}});
  doc["accessors"][0]["bufferView"] = doc["bufferViews"].size() - 1;
  std::ofstream(dir / "m.gltf") << doc.dump();
  try {
    load_gltf(dir / "m.gltf");
    FAIL() << "read a buffer with no data";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("POSITION (accessor 0): bufferView " +
                                         std::to_string(doc["bufferViews"].size() - 1) +
                                         " names buffer 1, which has no data (no uri)"),
              std::string::npos)
        << e.what();
  }
}

TEST(GltfValidFiles, IndicesWithoutBufferViewAreZerosPlusSparseValues) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  const int indices = file.add_accessor(-1, 0, test::kUnsignedShort, 6, "SCALAR");
  file.doc["meshes"][0]["primitives"][0]["indices"] = indices;
  file.write_gltf(dir / "zeros.gltf");
  const Character zeros = load_gltf(dir / "zeros.gltf");
  EXPECT_EQ(zeros.parts[0].mesh.triangles, (std::vector<glm::uvec3>{{0, 0, 0}, {0, 0, 0}}));

  // Sparse values at positions 1, 2, 3, 4 (0 and 5 stay zero): 0 1 2 2 1 0.
  file.accessor(indices)["sparse"] = {
      {"count", 4},
      {"indices",
       {{"bufferView", file.add_view(std::vector<uint8_t>{1, 2, 3, 4})},
        {"componentType", test::kUnsignedByte}}},
      {"values", {{"bufferView", file.add_view(std::vector<uint16_t>{1, 2, 2, 1})}}}};
  file.write_gltf(dir / "sparse.gltf");
  const Character sparse = load_gltf(dir / "sparse.gltf");
  EXPECT_EQ(sparse.parts[0].mesh.triangles, (std::vector<glm::uvec3>{{0, 1, 2}, {2, 1, 0}}));
  file.write_glb(dir / "sparse.glb");
  EXPECT_EQ(load_gltf(dir / "sparse.glb").parts[0].mesh.triangles, sparse.parts[0].mesh.triangles);
}

}  // namespace
}  // namespace skinray

#include "tests/golden/checker_quad_model.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

namespace skinray::golden {

namespace {

namespace fs = std::filesystem;

// 64 x 64 texels, 8 x 8 cells, orange and dark blue, one white cell at the texture's origin so
// that a turn or a mirror shows.
void write_checker(const fs::path& path) {
  constexpr int kSize = 64, kCell = 8;
  std::vector<uint8_t> pixels(std::size_t(kSize) * kSize * 3);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const bool origin = x < kCell && y < kCell;
      const bool light = ((x / kCell) + (y / kCell)) % 2 == 0;
      const uint8_t rgb[3] = {uint8_t(origin  ? 255
                                      : light ? 230
                                              : 30),
                              uint8_t(origin  ? 255
                                      : light ? 140
                                              : 50),
                              uint8_t(origin  ? 255
                                      : light ? 40
                                              : 110)};
      std::memcpy(&pixels[(std::size_t(y) * kSize + x) * 3], rgb, 3);
    }
  const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
  const OIIO::ImageSpec spec(kSize, kSize, 3, OIIO::TypeDesc::UINT8);
  if (!out || !out->open(path.string(), spec) ||
      !out->write_image(OIIO::TypeDesc::UINT8, pixels.data()) || !out->close())
    throw std::runtime_error("cannot write " + path.string());
}

void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

void write_checker_quads(const fs::path& folder) {
  // A 2 x 2 square in z = 0 facing +Z, uv (0, 0) at its lower left.
  const float positions[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  const float normals[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const float uvs[] = {0, 1, 1, 1, 1, 0, 0, 0};
  const uint16_t indices[] = {0, 1, 2, 0, 2, 3};
  std::string bin;
  bin.append(reinterpret_cast<const char*>(positions), sizeof positions);
  bin.append(reinterpret_cast<const char*>(normals), sizeof normals);
  bin.append(reinterpret_cast<const char*>(uvs), sizeof uvs);
  bin.append(reinterpret_cast<const char*>(indices), sizeof indices);
  write_file(folder / "checker.bin", bin);
  write_checker(folder / "checker.png");

  nlohmann::json doc = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"uri", "checker.bin"}, {"byteLength", bin.size()}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 32}},
        {{"buffer", 0}, {"byteOffset", 128}, {"byteLength", 12}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"min", {-1, -1, 0}},
         {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
        {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
      {"images", {{{"uri", "checker.png"}}}},
      {"textures", {{{"source", 0}}}},
      {"meshes",
       {{{"name", "quad"},
         {"primitives",
          {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
            {"indices", 3},
            {"material", 0}}}}}}},
      {"nodes", {{{"name", "quad"}, {"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  nlohmann::json texture = {{"index", 0}};
  doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", texture}}}}};
  write_file(folder / "checker_plain.gltf", doc.dump(1));
  texture["extensions"] = {{"KHR_texture_transform",
                            {{"offset", {kCheckerOffset[0], kCheckerOffset[1]}},
                             {"rotation", kCheckerRotation},
                             {"scale", {kCheckerScale, kCheckerScale}}}}};
  doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", texture}}}}};
  doc["extensionsUsed"] = {"KHR_texture_transform"};
  write_file(folder / "checker_transformed.gltf", doc.dump(1));
}

}  // namespace skinray::golden

#include "tests/golden/normal_mapped_model.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "skinning/normal_map.h"

namespace skinray::golden {

namespace {

uint32_t read_u32(const std::string& bytes, std::size_t at) {
  uint32_t value = 0;
  std::memcpy(&value, bytes.data() + at, 4);
  return value;
}

void append_u32(std::string& out, uint32_t value) {
  char bytes[4];
  std::memcpy(bytes, &value, 4);
  out.append(bytes, 4);
}

// Domes on a 16 x 16 grid of the texture, h = sin(pi x) sin(pi y) per cell: the slope (and so
// the tilt of the normal, up to about 20 degrees) is the same in every cell.
void write_bump_map(const std::filesystem::path& path) {
  constexpr int kSize = 256, kCells = 16;
  constexpr double kSlope = 0.35;
  const double pi = std::numbers::pi;
  std::vector<uint8_t> pixels(std::size_t(kSize) * kSize * 3);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double u = kCells * (x + 0.5) / kSize, v = kCells * (y + 0.5) / kSize;
      const double dx = kSlope * std::cos(pi * u) * std::sin(pi * v);
      const double dy = kSlope * std::sin(pi * u) * std::cos(pi * v);
      const glm::dvec3 n = glm::normalize(glm::dvec3(-dx, dy, 1.0));  // +y up the image
      for (int c = 0; c < 3; ++c)
        pixels[(std::size_t(y) * kSize + x) * 3 + c] = encode_normal_channel(n[c]);
    }
  const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path.string());
  const OIIO::ImageSpec spec(kSize, kSize, 3, OIIO::TypeDesc::UINT8);
  if (!out || !out->open(path.string(), spec) ||
      !out->write_image(OIIO::TypeDesc::UINT8, pixels.data()) || !out->close())
    throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

void write_normal_mapped_model(const std::filesystem::path& source,
                               const std::filesystem::path& folder, const std::string& name) {
  std::ifstream in(source, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 28 || bytes.compare(0, 4, "glTF") != 0)
    throw std::runtime_error(source.string() + ": not a binary glTF");
  const uint32_t json_length = read_u32(bytes, 12);
  if (read_u32(bytes, 16) != 0x4E4F534Au || 20 + std::size_t(json_length) + 8 > bytes.size())
    throw std::runtime_error(source.string() + ": no JSON chunk first");
  nlohmann::json doc = nlohmann::json::parse(bytes.substr(20, json_length));
  const std::string bin = bytes.substr(20 + json_length);  // the BIN chunk, header included

  const std::string image_name = name + "_normal.png";
  write_bump_map(folder / image_name);
  doc["images"].push_back({{"uri", image_name}, {"mimeType", "image/png"}});
  doc["textures"].push_back({{"source", doc["images"].size() - 1}});
  const std::size_t texture = doc["textures"].size() - 1;
  for (nlohmann::json& material : doc["materials"])
    material["normalTexture"] = {{"index", texture}, {"texCoord", 0}, {"scale", 1.0}};

  std::string json = doc.dump();
  while (json.size() % 4) json.push_back(' ');
  std::string out;
  out.append("glTF", 4);
  append_u32(out, 2);
  append_u32(out, uint32_t(12 + 8 + json.size() + bin.size()));
  append_u32(out, uint32_t(json.size()));
  append_u32(out, 0x4E4F534Au);  // "JSON"
  out += json;
  out += bin;
  std::ofstream file(folder / (name + ".glb"), std::ios::binary | std::ios::trunc);
  file.write(out.data(), std::streamsize(out.size()));
  file.close();
  if (!file) throw std::runtime_error("cannot write " + (folder / (name + ".glb")).string());
}

}  // namespace skinray::golden

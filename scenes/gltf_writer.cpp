#include "scenes/gltf_writer.h"

namespace skinray {

std::string base64_encode(const uint8_t* bytes, std::size_t size) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const uint32_t chunk = uint32_t(bytes[i]) << 16 |
                           (i + 1 < size ? uint32_t(bytes[i + 1]) << 8 : 0) |
                           (i + 2 < size ? uint32_t(bytes[i + 2]) : 0);
    out += table[chunk >> 18 & 63];
    out += table[chunk >> 12 & 63];
    out += i + 1 < size ? table[chunk >> 6 & 63] : '=';
    out += i + 2 < size ? table[chunk & 63] : '=';
  }
  return out;
}

GltfWriter::GltfWriter() {
  doc["asset"]["version"] = "2.0";
  doc["bufferViews"] = nlohmann::json::array();
  doc["accessors"] = nlohmann::json::array();
}

int GltfWriter::add_view(const void* data, std::size_t size, int stride) {
  while (bin.size() % 4) bin.push_back(0);
  nlohmann::json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
  if (stride) view["byteStride"] = stride;
  const auto* bytes = static_cast<const uint8_t*>(data);
  bin.insert(bin.end(), bytes, bytes + size);
  doc["bufferViews"].push_back(view);
  return static_cast<int>(doc["bufferViews"].size()) - 1;
}

int GltfWriter::add_accessor(int view, std::size_t byte_offset, int component_type,
                             std::size_t count, const std::string& type, bool normalized) {
  nlohmann::json accessor = {{"componentType", component_type}, {"count", count}, {"type", type}};
  if (view >= 0) {
    accessor["bufferView"] = view;
    accessor["byteOffset"] = byte_offset;
  }
  if (normalized) accessor["normalized"] = true;
  doc["accessors"].push_back(accessor);
  return static_cast<int>(doc["accessors"].size()) - 1;
}

int GltfWriter::components(const std::string& type) {
  return type == "SCALAR" ? 1
         : type == "VEC2" ? 2
         : type == "VEC3" ? 3
         : type == "VEC4" ? 4
         : type == "MAT4" ? 16
                          : 0;
}

std::string GltfWriter::gltf_text() const {
  nlohmann::json out = doc;
  std::vector<uint8_t> padded = bin;
  while (padded.size() % 4) padded.push_back(0);
  out["buffers"] = {{{"byteLength", padded.size()},
                     {"uri", "data:application/octet-stream;base64," +
                                 base64_encode(padded.data(), padded.size())}}};
  return out.dump();
}

}  // namespace skinray

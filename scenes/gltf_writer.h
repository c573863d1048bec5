// glTF out: a document under construction with one binary buffer, written as .gltf (the
// buffer as a data URI). What skinray writes glTF with (scenes/builtin_gltf.h); the tests'
// files build on it (tests/scenes/gltf_test_file.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace skinray {

inline constexpr int kGltfByte = 5120, kGltfUnsignedByte = 5121, kGltfShort = 5122,
                     kGltfUnsignedShort = 5123, kGltfUnsignedInt = 5125, kGltfFloat = 5126;

// RFC 4648 base64 (data URIs).
std::string base64_encode(const uint8_t* bytes, std::size_t size);

class GltfWriter {
 public:
  nlohmann::json doc;
  std::vector<uint8_t> bin;

  GltfWriter();

  // Appends raw bytes (4-byte aligned) as a bufferView; returns its index.
  int add_view(const void* data, std::size_t size, int stride = 0);
  template <typename T>
  int add_view(const std::vector<T>& values, int stride = 0) {
    return add_view(values.data(), values.size() * sizeof(T), stride);
  }
  int add_accessor(int view, std::size_t byte_offset, int component_type, std::size_t count,
                   const std::string& type, bool normalized = false);
  // A tightly packed accessor of `values` (count = values.size() / components of `type`).
  template <typename T>
  int add_data(const std::vector<T>& values, int component_type, const std::string& type,
               bool normalized = false) {
    return add_accessor(add_view(values), 0, component_type, values.size() / components(type), type,
                        normalized);
  }
  nlohmann::json& accessor(int index) { return doc["accessors"][index]; }

  // The .gltf text: the document with its buffer as one data URI.
  std::string gltf_text() const;

  static int components(const std::string& type);
};

}  // namespace skinray

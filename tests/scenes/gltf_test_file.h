// Small glTF files that the tests write themselves: JSON built with nlohmann::json, one binary
// buffer stored as a base64 data URI, an external .bin, or a .glb chunk.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace skinray::test {

inline constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
                     kUnsignedInt = 5125, kFloat = 5126;

inline std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t chunk = uint32_t(bytes[i]) << 16 |
                           (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                           (i + 2 < bytes.size() ? uint32_t(bytes[i + 2]) : 0);
    out += table[chunk >> 18 & 63];
    out += table[chunk >> 12 & 63];
    out += i + 1 < bytes.size() ? table[chunk >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? table[chunk & 63] : '=';
  }
  return out;
}

// A 2x1 24-bit BMP (stb_image decodes it): left pixel red, right pixel blue.
inline std::vector<uint8_t> tiny_bmp() {
  std::vector<uint8_t> bmp = {'B', 'M'};
  auto put = [&](uint32_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) bmp.push_back(static_cast<uint8_t>(v >> (8 * i)));
  };
  put(54 + 8, 4), put(0, 4), put(54, 4);                    // file header
  put(40, 4), put(2, 4), put(1, 4), put(1, 2), put(24, 2);  // info header: 2x1, 24 bpp
  put(0, 4), put(8, 4), put(2835, 4), put(2835, 4), put(0, 4), put(0, 4);
  // BGR BGR, row padded to 4 bytes.
  for (uint8_t b : {0, 0, 255, 255, 0, 0, 0, 0}) bmp.push_back(b);
  return bmp;
}

inline std::vector<uint8_t> padded_to_4(std::vector<uint8_t> bytes) {
  while (bytes.size() % 4) bytes.push_back(0);
  return bytes;
}

// A .glb: header, the JSON chunk of `doc` (its buffers as given), the BIN chunk of `bin`.
inline std::vector<uint8_t> glb_container(const nlohmann::json& doc,
                                          const std::vector<uint8_t>& bin) {
  std::string json = doc.dump();
  while (json.size() % 4) json += ' ';
  const std::vector<uint8_t> padded = padded_to_4(bin);
  std::vector<uint8_t> bytes;
  auto put32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<uint8_t>(v >> (8 * i)));
  };
  put32(0x46546C67u);  // "glTF"
  put32(2);
  put32(static_cast<uint32_t>(12 + 8 + json.size() + 8 + padded.size()));
  put32(static_cast<uint32_t>(json.size()));
  put32(0x4E4F534Au);  // "JSON"
  bytes.insert(bytes.end(), json.begin(), json.end());
  put32(static_cast<uint32_t>(padded.size()));
  put32(0x004E4942u);  // "BIN\0"
  bytes.insert(bytes.end(), padded.begin(), padded.end());
  return bytes;
}

// A glTF document under construction with a single buffer.
class GltfFile {
 public:
  nlohmann::json doc;
  std::vector<uint8_t> bin;

  GltfFile() {
    doc["asset"]["version"] = "2.0";
    doc["bufferViews"] = nlohmann::json::array();
    doc["accessors"] = nlohmann::json::array();
  }

  // Appends raw bytes (4-byte aligned) as a bufferView; returns its index.
  int add_view(const void* data, std::size_t size, int stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    nlohmann::json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (stride) view["byteStride"] = stride;
    const auto* bytes = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), bytes, bytes + size);
    doc["bufferViews"].push_back(view);
    return static_cast<int>(doc["bufferViews"].size()) - 1;
  }
  template <typename T>
  int add_view(const std::vector<T>& values, int stride = 0) {
    return add_view(values.data(), values.size() * sizeof(T), stride);
  }

  int add_accessor(int view, std::size_t byte_offset, int component_type, std::size_t count,
                   const std::string& type, bool normalized = false) {
    nlohmann::json accessor = {{"componentType", component_type}, {"count", count}, {"type", type}};
    if (view >= 0) {
      accessor["bufferView"] = view;
      accessor["byteOffset"] = byte_offset;
    }
    if (normalized) accessor["normalized"] = true;
    doc["accessors"].push_back(accessor);
    return static_cast<int>(doc["accessors"].size()) - 1;
  }

  // A tightly packed accessor of `values` (count = values.size() / components).
  template <typename T>
  int add_data(const std::vector<T>& values, int component_type, const std::string& type,
               bool normalized = false) {
    const int components = type == "SCALAR" ? 1
                           : type == "VEC2" ? 2
                           : type == "VEC3" ? 3
                           : type == "VEC4" ? 4
                           : type == "MAT4" ? 16
                                            : 0;
    return add_accessor(add_view(values), 0, component_type, values.size() / components, type,
                        normalized);
  }

  nlohmann::json& accessor(int index) { return doc["accessors"][index]; }

  // Writes a .gltf; the buffer as a data URI, or as `external_bin` beside the file.
  void write_gltf(const std::filesystem::path& path, const std::string& external_bin = "") {
    nlohmann::json out = doc;
    std::vector<uint8_t> padded = bin;
    while (padded.size() % 4) padded.push_back(0);
    if (external_bin.empty()) {
      out["buffers"] = {{{"byteLength", padded.size()},
                         {"uri", "data:application/octet-stream;base64," + base64(padded)}}};
    } else {
      out["buffers"] = {{{"byteLength", padded.size()}, {"uri", external_bin}}};
      std::ofstream(path.parent_path() / external_bin, std::ios::binary)
          .write(reinterpret_cast<const char*>(padded.data()), padded.size());
    }
    std::ofstream(path) << out.dump();
  }

  // The .glb container bytes: header, JSON chunk, BIN chunk.
  std::vector<uint8_t> glb_bytes() const {
    nlohmann::json out = doc;
    out["buffers"] = {{{"byteLength", padded_to_4(bin).size()}}};
    return glb_container(out, bin);
  }
  void write_glb(const std::filesystem::path& path) const {
    const std::vector<uint8_t> bytes = glb_bytes();
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
};

// A fresh folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = std::filesystem::temp_directory_path() /
            ("skinray_scenes_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace skinray::test

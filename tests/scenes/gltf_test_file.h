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

#include "scenes/gltf_writer.h"

namespace skinray::test {

inline constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
                     kUnsignedInt = 5125, kFloat = 5126;

inline std::string base64(const std::vector<uint8_t>& bytes) {
  return base64_encode(bytes.data(), bytes.size());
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

// A glTF document under construction with a single buffer (scenes/gltf_writer.h), and the
// ways the tests write it.
class GltfFile : public GltfWriter {
 public:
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

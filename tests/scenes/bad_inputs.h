// Broken glTF files, each written by the test, with what the error message must say.
// Shared by the loader tests and the command-line tests.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tests/scenes/gltf_model.h"

namespace skinray::test {

struct BadInput {
  std::string name;                                         // test name
  std::string file;                                         // file name to write
  std::string problem;                                      // must appear in the error message
  std::function<void(const std::filesystem::path&)> write;  // writes `file` at this path
};

inline void PrintTo(const BadInput& bad, std::ostream* out) {
  *out << bad.name;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The two-bone model with one primitive attribute replaced by `values`.
template <typename T>
GltfFile with_attribute(const std::string& attribute, const std::vector<T>& values,
                        int component_type, const std::string& type, bool normalized = false) {
  GltfFile file = make_two_bone_model();
  file.doc["meshes"][0]["primitives"][0]["attributes"][attribute] =
      file.add_data(values, component_type, type, normalized);
  return file;
}

inline std::vector<BadInput> bad_inputs() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<BadInput> cases;
  cases.push_back({"TruncatedGlb", "truncated.glb", "truncated .glb", [](const auto& path) {
                     std::vector<uint8_t> bytes = make_two_bone_model().glb_bytes();
                     bytes.resize(bytes.size() - 40);
                     std::ofstream(path, std::ios::binary)
                         .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
                   }});
  cases.push_back({"TruncatedGlbHeader", "header.glb", "truncated .glb",
                   [](const auto& path) { write_text(path, std::string("glTF\x02\0\0\0", 8)); }});
  cases.push_back({"GlbBinChunkPastEnd", "binchunk.glb", "BIN chunk", [](const auto& path) {
                     std::vector<uint8_t> bytes = make_two_bone_model().glb_bytes();
                     const uint32_t json_length =
                         bytes[12] | bytes[13] << 8 | bytes[14] << 16 | uint32_t(bytes[15]) << 24;
                     bytes[20 + json_length + 1] = 0x40;  // BIN chunk length + 16 KiB
                     std::ofstream(path, std::ios::binary)
                         .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
                   }});
  cases.push_back({"InvalidJson", "invalid.gltf", "invalid JSON", [](const auto& path) {
                     write_text(path, "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [ {] }");
                   }});
  cases.push_back(
      {"BufferShorterThanAccessor", "short.gltf", "buffer too short", [](const auto& path) {
         GltfFile file = make_two_bone_model();
         const int a = file.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
         file.accessor(a)["count"] = 1000;
         file.doc["meshes"][0]["primitives"][0].erase("indices");
         file.write_gltf(path);
       }});
  // A count with no bufferView to bound it: an error, not a multi-gigabyte allocation.
  cases.push_back({"HugeCountWithoutBufferView", "huge.gltf",
                   "the accessors declare 24000000295 bytes of decoded data, more than the limit "
                   "of 1024 MB",
                   [](const auto& path) {
                     GltfFile file = make_two_bone_model();
                     const int a = file.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
                     file.accessor(a).erase("bufferView");
                     file.accessor(a)["count"] = 2000000000;
                     file.write_gltf(path);
                   }});
  cases.push_back(
      {"BufferViewPastBuffer", "view.gltf", "runs past the end of buffer", [](const auto& path) {
         GltfFile file = make_two_bone_model();
         file.doc["bufferViews"][0]["byteLength"] = 100000;
         file.write_gltf(path);
       }});
  cases.push_back({"IndexOutOfRange", "index.gltf", "index 7 at position 2 is out of range",
                   [](const auto& path) {
                     GltfFile file = make_two_bone_model();
                     file.doc["meshes"][0]["primitives"][0]["indices"] = file.add_data(
                         std::vector<uint16_t>{0, 1, 7, 2, 1, 3}, kUnsignedShort, "SCALAR");
                     file.write_gltf(path);
                   }});
  cases.push_back(
      {"JointIndexOutOfRange", "joint.gltf", "joint index 5 is out of range", [](const auto& path) {
         with_attribute("JOINTS_0",
                        std::vector<uint8_t>{0, 1, 0, 0, 0, 5, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0},
                        kUnsignedByte, "VEC4")
             .write_gltf(path);
       }});
  cases.push_back(
      {"NanInverseBindMatrix", "ibm.gltf", "inverseBindMatrices", [nan](const auto& path) {
         GltfFile file = make_two_bone_model();
         std::vector<float> m(32, 0.0f);
         m[0] = m[5] = m[10] = m[15] = m[16] = m[21] = m[26] = m[31] = 1.0f;
         m[28] = nan;
         file.doc["skins"][0]["inverseBindMatrices"] = file.add_data(m, kFloat, "MAT4");
         file.write_gltf(path);
       }});
  cases.push_back({"OverflowingNodeMatrix", "matrix.gltf", "invalid JSON: number overflow",
                   [](const auto& path) {
                     GltfFile file = make_two_bone_model();
                     file.doc["nodes"][2].erase("translation");
                     file.doc["nodes"][2].erase("scale");
                     file.doc["nodes"][2]["matrix"] = {1, 0, 0, 0, 0,     1, 0, 0,
                                                       0, 0, 1, 0, 12345, 0, 0, 1};
                     file.write_gltf(path.string() + ".tmp");
                     // JSON has no infinity; an overflowing literal parses to one.
                     std::ifstream in(path.string() + ".tmp");
                     std::string text((std::istreambuf_iterator<char>(in)), {});
                     text.replace(text.find("12345"), 5, "1e999");
                     write_text(path, text);
                     std::filesystem::remove(path.string() + ".tmp");
                   }});
  cases.push_back({"NanWeights", "nanweights.gltf", "NaN or infinite", [nan](const auto& path) {
                     with_attribute(
                         "WEIGHTS_0",
                         std::vector<float>{1, 0, 0, 0, nan, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0},
                         kFloat, "VEC4")
                         .write_gltf(path);
                   }});
  cases.push_back({"InfinitePositions", "infpos.gltf", "POSITION", [inf](const auto& path) {
                     with_attribute("POSITION",
                                    std::vector<float>{1, 0, 0, 1, inf, 0, 2, 0, 0, 1, 2, 0},
                                    kFloat, "VEC3")
                         .write_gltf(path);
                   }});
  cases.push_back({"WeightsAllZero", "zero.gltf", "vertex 2 has weights that are all zero",
                   [](const auto& path) {
                     with_attribute("WEIGHTS_0",
                                    std::vector<uint8_t>{255, 0, 0, 0, 128, 127, 0, 0, 0, 0, 0, 0,
                                                         255, 0, 0, 0},
                                    kUnsignedByte, "VEC4", true)
                         .write_gltf(path);
                   }});
  cases.push_back({"NegativeWeight", "negative.gltf", "negative weight", [](const auto& path) {
                     with_attribute(
                         "WEIGHTS_0",
                         std::vector<float>{1, 0, 0, 0, 1.5f, -0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0},
                         kFloat, "VEC4")
                         .write_gltf(path);
                   }});
  cases.push_back(
      {"NanAnimationRotation", "nanrotation.gltf", "animation 0 channel 0 output (accessor",
       [nan](const auto& path) {
         GltfFile file = make_two_bone_model();
         const int times = file.add_data(std::vector<float>{0, 1}, kFloat, "SCALAR");
         const int values =
             file.add_data(std::vector<float>{0, 0, 0, 1, 0, 0, nan, 1}, kFloat, "VEC4");
         file.doc["animations"] = {
             {{"samplers", {{{"input", times}, {"output", values}}}},
              {"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}}}}};
         file.write_gltf(path);
       }});
  cases.push_back({"MissingExternalBuffer", "nobuffer.gltf", "nobuffer.bin", [](const auto& path) {
                     make_two_bone_model().write_gltf(path, "nobuffer.bin");
                     std::filesystem::remove(path.parent_path() / "nobuffer.bin");
                   }});
  cases.push_back(
      {"SkinWithNoJoints", "nojoints.gltf", "skin 0 has no joints", [](const auto& path) {
         GltfFile file = make_two_bone_model();
         file.doc["skins"][0]["joints"] = nlohmann::json::array();
         file.doc["skins"][0].erase("inverseBindMatrices");
         file.write_gltf(path);
       }});
  // The committed Draco variant of the built-in arm with its compressed stream cut short:
  // the glb stays valid, the Draco data does not.
  cases.push_back(
      {"TruncatedDracoData", "draco.glb",
       "mesh 0 'arm' primitive 0 KHR_draco_mesh_compression: bad Draco data", [](const auto& path) {
         const std::filesystem::path arm =
             std::filesystem::path(SKINRAY_SOURCE_DIR) / "tests/data/compressed/arm.draco.glb";
         std::ifstream in(arm, std::ios::binary);
         std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
         const uint32_t json_length =
             bytes[12] | bytes[13] << 8 | bytes[14] << 16 | uint32_t(bytes[15]) << 24;
         auto json = nlohmann::json::parse(bytes.begin() + 20, bytes.begin() + 20 + json_length);
         GltfFile file;
         file.doc = json;
         file.doc.erase("buffers");
         const std::size_t bin = 20 + json_length + 8;
         file.bin.assign(bytes.begin() + bin, bytes.end());
         const int view = json["meshes"][0]["primitives"][0]["extensions"]
                              ["KHR_draco_mesh_compression"]["bufferView"];
         auto& length = file.doc["bufferViews"][view]["byteLength"];
         length = length.get<std::size_t>() / 2;
         file.write_glb(path);
       }});
  return cases;
}

}  // namespace skinray::test

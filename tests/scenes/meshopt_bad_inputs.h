// Broken EXT_meshopt_compression files (the two-bone model through meshoptimizer's encoder,
// gltf_meshopt_file.h), each with what the error message must say: the bufferView by number
// and the problem. Shared by the loader tests and the command-line tests.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tests/scenes/bad_inputs.h"
#include "tests/scenes/gltf_meshopt_file.h"

namespace skinray::test {

// In the two-bone model: view 0 POSITION (12-byte ATTRIBUTES), view 3 the quad's indices
// (TRIANGLES).
inline constexpr int kMeshoptPositionView = 0, kMeshoptIndexView = 3;

inline MeshoptFile meshopt_two_bone_model() {
  return compress_with_meshopt(make_two_bone_model());
}

// The meshopt two-bone model, changed by `edit` before it is written as .glb.
inline BadInput meshopt_case(const std::string& name, const std::string& problem,
                             std::function<void(MeshoptFile&)> edit) {
  return {name, "meshopt_" + name + ".glb", problem, [edit](const std::filesystem::path& path) {
            MeshoptFile file = meshopt_two_bone_model();
            edit(file);
            file.write_glb(path);
          }};
}

inline std::vector<BadInput> meshopt_bad_inputs() {
  const std::string position = "bufferView 0: EXT_meshopt_compression ";
  const std::string indices = "bufferView 3: EXT_meshopt_compression ";
  std::vector<BadInput> cases;
  cases.push_back(meshopt_case(
      "MeshoptTruncatedStream", position + "mode ATTRIBUTES: the ", [](MeshoptFile& file) {
        nlohmann::json& extension = file.extension(kMeshoptPositionView);
        extension["byteLength"] = extension["byteLength"].get<std::size_t>() / 2;
      }));
  cases.push_back(meshopt_case("MeshoptTruncatedIndexStream", indices + "mode TRIANGLES: the ",
                               [](MeshoptFile& file) {
                                 nlohmann::json& extension = file.extension(kMeshoptIndexView);
                                 extension["byteLength"] = 8;
                               }));
  cases.push_back(
      meshopt_case("MeshoptStreamPastItsBuffer", position + "bytes ", [](MeshoptFile& file) {
        file.extension(kMeshoptPositionView)["byteOffset"] = file.compressed.size() - 4;
      }));
  cases.push_back(meshopt_case(
      "MeshoptFlippedHeader", position + "mode ATTRIBUTES: the stream's header byte 0x5F",
      [](MeshoptFile& file) { file.stream(kMeshoptPositionView)[0] ^= 0xFF; }));
  cases.push_back(meshopt_case(
      "MeshoptFlippedIndexHeader", indices + "mode TRIANGLES: the stream's header byte 0x1F",
      [](MeshoptFile& file) { file.stream(kMeshoptIndexView)[0] ^= 0xFF; }));
  // A newer encoder's stream (the version is the header's low nibble) is refused by name.
  cases.push_back(meshopt_case(
      "MeshoptVertexCodecVersion1",
      position + "vertex codec version 1 needs a newer meshoptimizer than this build's 0.18",
      [](MeshoptFile& file) { file.stream(kMeshoptPositionView)[0] = 0xA1; }));
  cases.push_back(meshopt_case(
      "MeshoptKhrExtension", "bufferView 0: KHR_meshopt_compression is not supported",
      [](MeshoptFile& file) {
        nlohmann::json& extensions = file.doc["bufferViews"][kMeshoptPositionView]["extensions"];
        extensions["KHR_meshopt_compression"] = extensions["EXT_meshopt_compression"];
        extensions.erase("EXT_meshopt_compression");
      }));
  cases.push_back(
      meshopt_case("MeshoptIndexCodecVersion2", indices + "index codec version 2",
                   [](MeshoptFile& file) { file.stream(kMeshoptIndexView)[0] = 0xE2; }));
  cases.push_back(meshopt_case(
      "MeshoptUnknownMode", position + "mode 'STRIPS' is not ATTRIBUTES, TRIANGLES or INDICES",
      [](MeshoptFile& file) { file.extension(kMeshoptPositionView)["mode"] = "STRIPS"; }));
  cases.push_back(meshopt_case(
      "MeshoptUnknownFilter", position + "filter 'SPIRAL' is not NONE",
      [](MeshoptFile& file) { file.extension(kMeshoptPositionView)["filter"] = "SPIRAL"; }));
  cases.push_back(meshopt_case(
      "MeshoptFilterOnIndices", indices + "filter OCTAHEDRAL with mode TRIANGLES",
      [](MeshoptFile& file) { file.extension(kMeshoptIndexView)["filter"] = "OCTAHEDRAL"; }));
  // meshoptimizer only assert()s these: unchecked, they would read out of bounds.
  cases.push_back(meshopt_case(
      "MeshoptQuaternionStride", position + "filter QUATERNION: byteStride 12 is not 8",
      [](MeshoptFile& file) { file.extension(kMeshoptPositionView)["filter"] = "QUATERNION"; }));
  cases.push_back(meshopt_case(
      "MeshoptOddAttributeStride",
      position + "mode ATTRIBUTES: byteStride 6 is not a multiple of 4",
      [](MeshoptFile& file) { file.extension(kMeshoptPositionView)["byteStride"] = 6; }));
  cases.push_back(meshopt_case(
      "MeshoptStrideUnlikeTheView",
      position + "byteStride 12 differs from the bufferView's own, 16",
      [](MeshoptFile& file) { file.doc["bufferViews"][kMeshoptPositionView]["byteStride"] = 16; }));
  cases.push_back(
      meshopt_case("MeshoptIndexStride", indices + "mode TRIANGLES: byteStride 1 is not 2 or 4",
                   [](MeshoptFile& file) { file.extension(kMeshoptIndexView)["byteStride"] = 1; }));
  cases.push_back(meshopt_case(
      "MeshoptTrianglesCount", indices + "mode TRIANGLES: count 7 is not a multiple of 3",
      [](MeshoptFile& file) { file.extension(kMeshoptIndexView)["count"] = 7; }));
  // More elements than the stream holds: the decoder runs out of input.
  cases.push_back(meshopt_case(
      "MeshoptCountPastTheStream", position + "mode ATTRIBUTES: the ",
      [](MeshoptFile& file) { file.extension(kMeshoptPositionView)["count"] = 100000; }));
  cases.push_back(
      meshopt_case("MeshoptNegativeCount", position + "count is not an integer",
                   [](MeshoptFile& file) { file.extension(kMeshoptPositionView)["count"] = -4; }));
  cases.push_back(meshopt_case(
      "MeshoptMissingBuffer", position + "buffer is missing",
      [](MeshoptFile& file) { file.extension(kMeshoptPositionView).erase("buffer"); }));
  cases.push_back(
      meshopt_case("MeshoptNoSuchBuffer", position + "buffer 9 does not exist",
                   [](MeshoptFile& file) { file.extension(kMeshoptPositionView)["buffer"] = 9; }));
  // tinygltf would keep 2^32 + 3 as the int 3: refused before it reads the extension.
  cases.push_back(meshopt_case(
      "MeshoptCountPast32Bits",
      "bufferViews[0].extensions.EXT_meshopt_compression.count: 4294967299 is outside the 32-bit",
      [](MeshoptFile& file) {
        file.extension(kMeshoptPositionView)["count"] = std::size_t{4294967299u};
      }));
  // Two billion 252-byte vertices from a few bytes: refused by the budget before allocating.
  cases.push_back(meshopt_case(
      "MeshoptHugeCount", "bufferView 0 (EXT_meshopt_compression, decoded) brings the data read",
      [](MeshoptFile& file) {
        nlohmann::json& extension = file.extension(kMeshoptPositionView);
        extension["count"] = 2147483647;
        extension["byteStride"] = 252;
        file.doc["bufferViews"][kMeshoptPositionView]["byteStride"] = 252;
      }));
  // An uncompressed view on the fallback buffer has nothing to read.
  cases.push_back(
      meshopt_case("MeshoptFallbackReadUncompressed", "which has no data", [](MeshoptFile& file) {
        file.doc["bufferViews"][kMeshoptPositionView].erase("extensions");
      }));
  return cases;
}

}  // namespace skinray::test

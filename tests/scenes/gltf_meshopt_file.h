// Test files with EXT_meshopt_compression, made with meshoptimizer's own encoder (0.18: vertex
// codec version 0, index codec version 1): every bufferView of a GltfFile whose accessors allow
// it becomes a compressed stream, and the views name a `fallback` buffer that has no data, as
// gltfpack writes them. So a loader that ignored the extension could read nothing.
#pragma once

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <meshoptimizer.h>

#include "tests/scenes/gltf_test_file.h"

namespace skinray::test {

struct MeshoptFile {
  nlohmann::json doc;               // buffers included
  std::vector<uint8_t> compressed;  // buffer 0: the streams (the GLB's BIN chunk)
  std::vector<int> compressed_views;

  nlohmann::json& extension(int view) {
    return doc["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
  }
  // The stream of compressed view `view` inside `compressed`.
  uint8_t* stream(int view) {
    return compressed.data() + extension(view)["byteOffset"].get<std::size_t>();
  }

  void write_glb(const std::filesystem::path& path) {
    doc["buffers"][0]["byteLength"] = compressed.size();
    const std::vector<uint8_t> bytes = glb_container(doc, compressed);
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
};

// Compresses the views of `file` read by one tightly packed accessor at offset 0: ATTRIBUTES
// where the element size is a multiple of 4, `index_mode` (TRIANGLES, or INDICES: the index
// sequence codec) for 16-bit indices; other views (the rigid triangle's 8-bit indices) stay
// uncompressed in the fallback buffer.
inline MeshoptFile compress_with_meshopt(const GltfFile& file,
                                         const std::string& index_mode = "TRIANGLES") {
  MeshoptFile out;
  out.doc = file.doc;
  std::vector<uint8_t> fallback = file.bin;
  while (fallback.size() % 4) fallback.push_back(0);
  for (std::size_t v = 0; v < out.doc["bufferViews"].size(); ++v) {
    nlohmann::json& view = out.doc["bufferViews"][v];
    view["buffer"] = 1;
    const nlohmann::json* reader = nullptr;
    int readers = 0;
    for (const nlohmann::json& accessor : out.doc["accessors"])
      if (accessor.value("bufferView", -1) == int(v)) reader = &accessor, ++readers;
    if (readers != 1 || reader->value("byteOffset", 0) != 0) continue;
    const int component_type = (*reader)["componentType"];
    const std::string type = (*reader)["type"];
    const std::size_t count = (*reader)["count"];
    const std::size_t component = component_type == kFloat || component_type == kUnsignedInt ? 4
                                  : component_type == kUnsignedShort || component_type == kShort
                                      ? 2
                                      : 1;
    const std::size_t components = type == "SCALAR" ? 1
                                   : type == "VEC2" ? 2
                                   : type == "VEC3" ? 3
                                   : type == "VEC4" ? 4
                                                    : 16;
    const std::size_t element = component * components;
    if (view["byteLength"] != count * element) continue;
    const uint8_t* bytes = file.bin.data() + view["byteOffset"].get<std::size_t>();
    std::vector<uint8_t> stream;
    std::string mode;
    if (element % 4 == 0 && element <= 256) {
      mode = "ATTRIBUTES";
      stream.resize(meshopt_encodeVertexBufferBound(count, element));
      stream.resize(
          meshopt_encodeVertexBuffer(stream.data(), stream.size(), bytes, count, element));
    } else if (type == "SCALAR" && element == 2 && count % 3 == 0) {
      mode = index_mode;
      std::vector<uint32_t> indices(count);
      for (std::size_t i = 0; i < count; ++i) {
        uint16_t index;
        std::memcpy(&index, bytes + 2 * i, 2);
        indices[i] = index;
      }
      if (mode == "TRIANGLES") {
        stream.resize(meshopt_encodeIndexBufferBound(count, count));
        stream.resize(
            meshopt_encodeIndexBuffer(stream.data(), stream.size(), indices.data(), count));
      } else {
        stream.resize(meshopt_encodeIndexSequenceBound(count, count));
        stream.resize(
            meshopt_encodeIndexSequence(stream.data(), stream.size(), indices.data(), count));
      }
    } else {
      continue;
    }
    while (out.compressed.size() % 4) out.compressed.push_back(0);
    nlohmann::json extension = {{"buffer", 0},
                                {"byteOffset", out.compressed.size()},
                                {"byteLength", stream.size()},
                                {"byteStride", element},
                                {"count", count},
                                {"mode", mode}};
    view["extensions"]["EXT_meshopt_compression"] = extension;
    if (mode == "ATTRIBUTES") view["byteStride"] = element;
    out.compressed.insert(out.compressed.end(), stream.begin(), stream.end());
    out.compressed_views.push_back(static_cast<int>(v));
  }
  // The uncompressed views' bytes go into a data URI buffer; the fallback has no data.
  nlohmann::json uncompressed = {
      {"byteLength", fallback.size()},
      {"uri", "data:application/octet-stream;base64," + base64(fallback)}};
  out.doc["buffers"] = {{{"byteLength", 0}}, uncompressed};
  for (int v : out.compressed_views) {
    out.doc["bufferViews"][v]["buffer"] = 2;
    out.doc["bufferViews"][v]["byteOffset"] = 0;
  }
  out.doc["buffers"].push_back(
      {{"byteLength", fallback.size()},
       {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
  out.doc["extensionsUsed"] = {"EXT_meshopt_compression"};
  out.doc["extensionsRequired"] = {"EXT_meshopt_compression"};
  return out;
}

}  // namespace skinray::test

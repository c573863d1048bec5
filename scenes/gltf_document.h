// The first pass over a glTF file, before tinygltf or any decoder sees it: the JSON's nesting
// depth, every buffer and image URI (under the folder rules of gltf_files.h) and the budget of
// decoded data are checked here; buffers are read here too. tinygltf then gets JSON in which
// buffers are one-byte placeholders and images are absent, so it opens no file and decodes no
// image; restore() puts the real data back into its model.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <tiny_gltf.h>

#include "scenes/gltf_files.h"

namespace skinray::gltf {

// Deeper JSON is refused: parsers and converters recurse once per level (a crash by stack
// overflow at tens of thousands), and glTF itself needs fewer than ten.
inline constexpr int kMaxJsonNesting = 128;

// Where an image's encoded bytes are: a URI (data or file) or a bufferView.
struct ImageSource {
  std::string name;
  std::string mime_type;
  std::string data_uri;        // "data:..." when the image is embedded so
  std::filesystem::path file;  // resolved file, when the uri names one
  std::string uri;             // as written (for messages)
  int buffer_view = -1;
};

struct Document {
  std::string tinygltf_json;                  // what tinygltf parses (see above)
  std::vector<std::vector<uint8_t>> buffers;  // each buffer's bytes (byteLength of them)
  std::vector<std::string> buffer_uris;       // as written ("" for none, "data:" for data)
  std::vector<ImageSource> images;
  // Primitives whose indices accessor has no bufferView (zeros, maybe sparse): tinygltf
  // refuses them, so their "indices" is hidden from it and put back by restore().
  struct HiddenIndices {
    int mesh, primitive, accessor;
  };
  std::vector<HiddenIndices> hidden_indices;
  std::size_t backing_bytes = 0;   // the file and its external buffers
  std::size_t decoded_bytes = 0;   // all accessors, each once
  std::size_t unbacked_bytes = 0;  // accessors without a bufferView
};

// A .glb container's chunks (views into its bytes), its own sizes checked: throws InputError
// naming `file` on a truncated or malformed container.
struct GlbChunks {
  std::string_view json;
  const uint8_t* bin = nullptr;  // null: no BIN chunk
  std::size_t bin_length = 0;
};
GlbChunks split_glb(const std::string& file, const std::vector<uint8_t>& bytes);

// Reads `bytes` (the whole file: .gltf JSON or .glb container). Throws InputError naming the
// model: truncated .glb, invalid JSON, nesting deeper than kMaxJsonNesting, a refused or
// unreadable URI, an invalid data URI, a buffer shorter than its byteLength, decoded data over
// `max_decoded_bytes` or zeros over the InputBudget rule.
Document read_document(const std::vector<uint8_t>& bytes, const UriResolver& files,
                       std::size_t max_decoded_bytes);

// Moves the buffers' bytes into `model` and puts back the hidden indices.
void restore(Document& document, tinygltf::Model* model);

}  // namespace skinray::gltf

// EXT_meshopt_compression: the decoded bytes of every compressed bufferView of a document,
// through Debian's meshoptimizer 0.18 (vertex codec version 0; index codec versions 0 and 1).
// The accessor reader takes a compressed bufferView's bytes from here, so accessors, sparse
// data and KHR_mesh_quantization read them as if the file held them uncompressed; the view's
// own buffer (often a `fallback` buffer without data) is never read.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"

namespace skinray::gltf {

inline constexpr const char* kMeshoptExtension = "EXT_meshopt_compression";

// Decoded bytes (count * byteStride of the extension) by bufferView index.
using DecodedViews = std::map<int, std::vector<uint8_t>>;

// Decodes every bufferView that has the extension, charging each decoded size to `budget`
// before decoding it. Throws InputError naming `file` and the bufferView: a missing or invalid
// property, an unknown mode or filter, a stride or count the mode does not allow, a source range
// outside its buffer, a codec version 0.18 cannot decode, or a stream that does not decode.
DecodedViews decode_meshopt_views(const tinygltf::Model& model, const std::string& file,
                                  InputBudget& budget);

}  // namespace skinray::gltf

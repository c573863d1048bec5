// KHR_draco_mesh_compression: one Draco-compressed primitive decoded (Debian's libdraco) to the
// plain attribute and index arrays the rest of the loader reads as if they were uncompressed.
#pragma once

#include <string>

#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"

namespace skinray::gltf {

inline constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";

// The accessors the primitive's Draco data backs (its indices and the attributes the
// extension names, JOINTS_n and WEIGHTS_n among them), each in its accessor's componentType
// and type (which, as the extension says, describe the decoded and dequantized data), in
// Draco's decoded point order; empty for a primitive without the extension. Morph targets stay
// plain accessors (the extension compresses `attributes` and `indices` only), read in the
// decoded point order: one whose count is not the decoded point count is refused, and so are
// targets of edgebreaker-encoded data, which reorders the points (sequential keeps them). The
// decoded size is charged to the reader's budget before decoding, from the counts the glTF and the
// Draco header declare. Errors (bad or truncated Draco data among them) are InputError naming
// the file and `label`.
DecodedAccessors decode_draco_primitive(const tinygltf::Model& model,
                                        const tinygltf::Primitive& primitive,
                                        const std::string& label, const AccessorReader& reader);

}  // namespace skinray::gltf

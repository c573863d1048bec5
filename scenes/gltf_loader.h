// glTF 2.0 (.gltf with external or data-URI buffers, .glb) to a Character, with tinygltf.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "skinning/character.h"

namespace skinray {

struct GltfLoadOptions {
  bool load_textures = true;
};

// Throws InputError with the file's path and what is wrong (truncated file, invalid JSON,
// accessor out of buffer, index or joint out of range, NaN/inf, zero weights, missing buffer,
// skin with no joints). Unsupported features (morph targets, KHR extensions) become one-line
// warnings in Character::notes (prefixed "warning: ").
Character load_gltf(const std::filesystem::path& path, const GltfLoadOptions& options = {});

}  // namespace skinray

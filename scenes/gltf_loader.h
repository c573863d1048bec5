// glTF 2.0 (.gltf with external or data-URI buffers, .glb) to a Character, with tinygltf.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "skinning/character.h"

namespace skinray {

// Which primitives without TANGENT get MikkTSpace tangents (glTF 2.0: clients should generate
// them for normal maps).
enum class TangentGeneration {
  kNone,          // none: every primitive keeps the file's vertices (skinray bake)
  kNormalMapped,  // those whose material has a normal map, over the map's texture coordinates
  kTextured,      // also those with NORMAL and TEXCOORD_0 (for `pose --tangents`)
};

struct GltfLoadOptions {
  bool load_textures = true;
  // With load_textures: false decodes the normal maps only (for `stats`, which samples them at
  // the vertices and draws nothing).
  bool load_base_color_textures = true;
  // With load_textures and load_base_color_textures: also the metallic-roughness textures
  // (for `--material gltf`, the only shading that reads them).
  bool load_metallic_roughness_textures = false;
  TangentGeneration tangents = TangentGeneration::kNormalMapped;
  // With load_textures: false reads and checks each texture's header (format, size, the
  // input budget) but decodes no pixels (Texture::pixels stays empty): for `info`, which
  // reports the textures and draws none. A texture whose data is corrupt past a valid header
  // is then kept, where decoding would have dropped it with a note.
  bool decode_texture_pixels = true;
  // Buffer and image URIs may name files outside the model's folder (absolute paths, `..`,
  // links leading out). Other schemes than data: stay refused either way.
  bool allow_outside_uris = false;
  // Most bytes of decoded accessor data (and texture pixels) a file may produce; the limit is
  // checked before anything is decoded. `--max-input-mb`, default 1024 MB.
  std::size_t max_input_bytes = std::size_t{1024} << 20;
};

// Throws InputError with the file's path and what is wrong (not a regular file, truncated
// file, invalid JSON, JSON nested deeper than 128 levels, a buffer or image URI outside the
// model's folder or with another scheme than data:, an invalid data URI, decoded data over the
// budget, accessor out of buffer, index or joint out of range, NaN/inf, zero weights, missing
// buffer, skin with no joints, morph targets or weights whose counts do not match).
// Unsupported features (KHR extensions, other primitive modes) and textures that cannot be
// decoded become one-line warnings in Character::notes (prefixed "warning: ").
Character load_gltf(const std::filesystem::path& path, const GltfLoadOptions& options = {});

}  // namespace skinray

// glTF materials (base colour factor and texture, normal texture) to Character materials and
// textures.
// Images are decoded here with stb_image; one that cannot be (WebP, KTX2, corrupt) never fails
// the load: the texture's core fallback `source` is tried, else the material keeps its base
// colour factor and a one-line warning says so.
#pragma once

#include <vector>

#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"
#include "scenes/gltf_document.h"
#include "scenes/gltf_loader.h"
#include "skinning/character.h"

namespace skinray::gltf {

// Highest TEXCOORD_n a normal map may read (files use 0 or 1).
inline constexpr int kMaxNormalMapTexcoord = 7;

// Fills character->materials, ->textures and adds notes, decoding the textures `options` asks
// for (GltfLoadOptions: load_textures false: factors only; load_base_color_textures false: the
// normal maps' textures only; load_metallic_roughness_textures; decode_texture_pixels).
// Decoded pixels are charged to `budget` before decoding.
void read_materials(const tinygltf::Model& model, const std::vector<ImageSource>& images,
                    const GltfLoadOptions& options, const AccessorReader& reader,
                    InputBudget& budget, Character* character);

}  // namespace skinray::gltf

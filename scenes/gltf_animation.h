// glTF animations (node translation, rotation, scale channels) to Character animations.
#pragma once

#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"
#include "skinning/character.h"

namespace skinray::gltf {

// Appends one Animation per glTF animation to character->animations (nodes must be read).
// Throws InputError naming `file` (unknown path or interpolation, bad keys, a zero rotation).
// Returns the names of animations whose morph-weight channels were ignored.
std::vector<std::string> read_animations(const tinygltf::Model& model, AccessorReader& reader,
                                         const std::string& file, Character* character);

}  // namespace skinray::gltf

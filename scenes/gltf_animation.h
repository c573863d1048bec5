// glTF animations (node translation, rotation, scale and morph weights channels) to Character
// animations.
#pragma once

#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"
#include "skinning/character.h"

namespace skinray::gltf {

// Appends one Animation per glTF animation to character->animations (nodes and their morph
// weights must be read: a weights channel has its node's target count). Throws InputError
// naming `file` (unknown path or interpolation, bad keys, a zero rotation, an output count that
// is not keys x targets). A weights channel of a node without morph targets is skipped with one
// warning in character->notes.
void read_animations(const tinygltf::Model& model, AccessorReader& reader, const std::string& file,
                     Character* character);

}  // namespace skinray::gltf

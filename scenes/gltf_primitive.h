// One glTF triangles primitive (positions, normals, UVs, indices, joints and weights, morph
// targets) to a Character part's rest mesh.
#pragma once

#include <cstddef>
#include <set>
#include <string>

#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"
#include "scenes/gltf_loader.h"
#include "skinning/character.h"
#include "skinning/tangent_generation.h"

namespace skinray::gltf {

// Vertices whose weights preparation renormalizes, over all primitives read.
struct PrimitiveCounts {
  std::size_t renormalized_vertices = 0;       // sum off one by more than 0.01
  std::size_t square_normalized_vertices = 0;  // of them, squares sum to one
};

struct PrimitiveRead {
  bool indexed = false;
  bool tangents_ignored = false;      // TANGENT without NORMAL (glTF: ignored)
  TangentGenerationReport generated;  // when tangents were generated
  // Morph target attributes without deltas read (TEXCOORD_n, COLOR_n; NORMAL or TANGENT where
  // the primitive has none).
  std::set<std::string> ignored_target_attributes;
};

// Fills part->mesh (and part->skin when the primitive is skinned by `skin`, the node's skin or
// -1), with tangents from the file or generated as `tangents` says (part->material must be
// set). Notes go to character->notes; errors are InputError naming character->source. `label`
// names the primitive in messages.
PrimitiveRead read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& primitive,
                             int skin, const std::string& label, TangentGeneration tangents,
                             AccessorReader& reader, Character* character, PrimitiveCounts* counts,
                             Part* part);

}  // namespace skinray::gltf

// A built-in character as a glTF document (its nodes, skin, meshes with positions, normals,
// tangents, JOINTS_0/WEIGHTS_0, indices and morph targets, and its animations, weights channels
// included): what `skinray bake --scene NAME` bakes, and what the test data's regenerate scripts
// write (tests/data/compressed/builtin_gltf.cpp).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "scenes/gltf_writer.h"
#include "skinning/character.h"

namespace skinray {

struct BuiltinGltfOptions {
  // No skin and no JOINTS_0/WEIGHTS_0: each mesh on a plain child of its part's node (a
  // morph-only character, as the three.js animals are).
  bool unskinned = false;
};

// Throws std::runtime_error for what glTF's JOINTS_0/WEIGHTS_0 cannot hold (more than four
// influences) or a weights channel without its targets.
GltfWriter builtin_to_gltf(const Character& character, const BuiltinGltfOptions& options = {});

// The mesh's normals, or (the built-ins have none: skinray computes them) area-weighted over
// the surface welded by position, as skinray would: so that the file is shaded as the built-in.
std::vector<glm::vec3> smooth_normals(const RestMesh& mesh);

}  // namespace skinray

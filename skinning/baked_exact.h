// A baked file's exact-normal data (`skinray bake`, RestMesh::baked_exact) evaluated as an
// engine's vertex shader does (skinning/shaders/exact_normal.glsl): for `stats --baked`, which
// checks a bake made by an older version or another tool against skinray's own exact normals.
#pragma once

#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/character.h"
#include "skinning/skinning_job.h"

namespace skinray {

// Per vertex of `mesh` (which must have baked_exact and normals): p_i = M_i v', v = sum w_i p_i,
// A = sum w_i Mbar_i, J t = A t + sum_i a_i (p_i - v) in the frame tangent_frame(n') of the
// normalized NORMAL, n = normalize(J t1 x J t2) ((0, 0, 0) where that is zero). `bones`: the
// part's palette at the pose. Throws InputError naming `what` for a joint outside the palette.
std::vector<glm::vec3> baked_exact_normals(const RestMesh& mesh, std::span<const BoneMatrix> bones,
                                           const std::string& what);

}  // namespace skinray

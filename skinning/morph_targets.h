// Morph targets before skinning (glTF 2.0; skinning/README.md, "Morph targets"): per prepared
// mesh, each target's deltas and the derivative of its position delta along the rest frame,
// stored only where the target moves a vertex or its one-ring; per frame, the morphed rest data
// the skinning loop reads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/character.h"

namespace skinray {

struct PreparedMesh;

// One target over a prepared mesh's vertices, sparse: `vertex` lists (ascending) the vertices
// where it has any effect; the other arrays are parallel to it.
struct PreparedMorphTarget {
  std::vector<uint32_t> vertex;
  std::vector<glm::vec3> position;  // d_k
  std::vector<glm::vec3> normal;    // dn_k; empty when the target has no NORMAL deltas
  std::vector<glm::vec3> tangent;   // dt_k; empty when the target has no TANGENT deltas
  // D_k t1 and D_k t2: the directional derivatives of the position-delta field along the rest
  // frame tangent_frame(n') (area-weighted mean of the faces' gradients over the welded point).
  // Empty on flat-shaded meshes (their normals are the posed faces').
  std::vector<glm::vec3> d_t1, d_t2;
};

// The targets of `mesh` (the rest mesh that `prepared` was made from: after the flat split, so
// that its vertices are the prepared ones). Throws InputError naming `what` on a delta array
// whose length is not the vertex count, or a non-finite delta.
std::vector<PreparedMorphTarget> prepare_morph_targets(const RestMesh& mesh,
                                                       const PreparedMesh& prepared,
                                                       const std::string& what);

// True when some weight is non-zero for a target that has a position, normal or tangent delta:
// otherwise the part is posed exactly as without targets.
bool morph_active(const std::vector<PreparedMorphTarget>& targets, std::span<const float> weights);

// The rest data of one frame's morph, for the skinning jobs (SkinningJob's rest and morph
// spans). Full arrays where a job reads them whole, sparse where only the morphed region differs.
struct MorphedRest {
  std::vector<float> x, y, z;  // v~ = v' + sum_k m_k d_k
  // n~' = normalize(n' + sum_k m_k dn_k): the rest normal the approximations start from, as
  // engines blend it; and the rest tangent t~ = t + sum_k m_k dt_k Gram-Schmidt against n~', as
  // its coordinates in tangent_frame(n~') (empty when the mesh has no tangent frame).
  std::vector<float> nx, ny, nz, tangent_c, tangent_s;
  // Where the morph moves the one-ring (ascending), sum_k m_k D_k t1 and sum_k m_k D_k t2: what
  // the exact method adds to the rest frame (empty on flat-shaded meshes).
  std::vector<uint32_t> region;
  std::vector<glm::vec3> dt1, dt2;
};

// `weights`: one per target (missing ones count as 0). Cost: a copy of the rest arrays plus the
// active targets' stored vertices.
MorphedRest morph_rest(const PreparedMesh& prepared, std::span<const float> weights);

// The true normal of the morphed rest surface at region vertex i, normalize((t1 + dt1) x
// (t2 + dt2)) in the frame of the un-morphed rest normal; the rest normal where that is zero.
glm::vec3 morphed_surface_normal(const PreparedMesh& prepared, const MorphedRest& morphed,
                                 std::size_t i);

// The morph weights of every node with targets at `time` of `animation` (sample_morph_weights,
// overrides included), with the names they go by: what stats, JSON and the report show.
struct NodeMorphWeights {
  int node = -1;
  std::string node_name;
  std::vector<std::string> target_names;  // "" where the file names none
  std::vector<float> weights;
};
std::vector<NodeMorphWeights> morph_weights_at(const Character& character, int animation,
                                               double time);

// "Head: Angry 0.3, Surprised 0, #2 0; Body: ..." (unnamed targets by index, at most
// `max_targets` per node with "... (N more)"), "" when there are none.
std::string morph_weights_text(const std::vector<NodeMorphWeights>& weights,
                               std::size_t max_targets = 8);

// Of each morphing vertex (in the region of a non-flat part whose weights are active): the angle
// in degrees between the morphed rest normal that engines blend (MorphedRest::nx..) and the true
// normal of the morphed rest surface (morphed_surface_normal). How far the file's normal deltas
// are from the shape they go with, before any skinning.
std::vector<double> morph_normal_errors(const PreparedMesh& prepared, const MorphedRest& morphed);

}  // namespace skinray

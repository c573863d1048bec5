// Rest preparation (paper section 4, skinning/README.md): weld coincident vertices, rest
// normals, tangent frames, weight gradients, extended influence lists, normalized weights.
// The result is struct-of-arrays, laid out for the skinning loop.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/character.h"
#include "skinning/morph_targets.h"
#include "skinning/welding.h"

namespace skinray {

// The right-handed orthonormal rest frame (t1, t2, n), t1 x t2 = n, as a function of the unit
// normal alone (Duff et al. 2017, "Building an Orthonormal Basis, Revisited"). Because it is
// a function of n, the skinning loop rebuilds it instead of loading two more vectors, and the
// per-influence gradient scalars a = g.t1, b = g.t2 are stored relative to it.
struct TangentFrame {
  glm::vec3 t1, t2;
};
inline TangentFrame tangent_frame(glm::vec3 n) {
  const float sign = n.z >= 0.0f ? 1.0f : -1.0f;
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  return {glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x),
          glm::vec3(b, sign + n.y * n.y * a, -n.y)};
}

struct PrepareOptions {
  int max_influences = kMaxInfluences;  // cap of the extended list (1..kMaxInfluences)
  float weld_epsilon = 0.0f;            // 0: weld bit-identical positions only
  float hard_edge_degrees = 10.0f;      // authored vs face-averaged normal: beyond, not "smooth"
  // A glTF primitive without NORMAL is flat shaded, as glTF 2.0 requires (prepare_character);
  // true welds and smooths it instead, to study the methods on such a mesh.
  bool smooth_missing_normals = false;
};

// What preparation did and found, for `skinray info` and `stats`.
struct PrepareReport {
  std::size_t input_vertices = 0;
  std::size_t welded_groups = 0;         // distinct surface points after welding
  bool normals_computed = false;         // the input had no normals
  bool flat_shaded = false;              // prepared flat (see PreparedMesh::flat_shaded)
  std::size_t renormalized_weights = 0;  // vertices whose weights did not sum to 1 (|s-1|>1e-6)
  std::size_t degenerate_triangles = 0;  // zero area: contribute nothing
  std::size_t isolated_vertices = 0;     // in no valid triangle: gradient 0
  std::size_t capped_vertices = 0;       // extended list longer than the cap
  double dropped_gradient_max = 0.0;     // largest |g| dropped by the cap
  double dropped_gradient_sum = 0.0;     // sum of |g| dropped over all vertices
  std::size_t hard_edge_vertices = 0;    // authored normal > hard_edge_degrees from face average
  int influence_count = 0;               // slots per vertex after extension (<= cap)
  // Of the input's tangents: zero, or along the normal (no tangent-plane part left): those
  // vertices take tangent_frame(n)'s t1 and w = +1.
  std::size_t degenerate_tangents = 0;
};

// Reports of several parts as one: counts added, maxima (dropped_gradient_max,
// influence_count) taken, and the flags counted in parts.
struct PrepareTotals {
  PrepareReport sum;  // its two flags are unused
  std::size_t parts = 0, computed_normal_parts = 0, flat_shaded_parts = 0;
  void add(const PrepareReport& report);
};

// Gradient slots per vertex of a K-influence list: K, or K - 1 where the last is implied.
constexpr int gradient_slot_count(int influence_count, bool implied_last_gradient) {
  return influence_count - (implied_last_gradient ? 1 : 0);
}

// Prepared rest data of one primitive. Struct-of-arrays; per-influence arrays are slot-major:
// joint[k * vertex_count + v]. Unused slots have joint 0, weight 0, gradient 0.
struct PreparedMesh {
  std::size_t vertex_count = 0;
  std::vector<float> x, y, z;     // rest positions
  std::vector<float> nx, ny, nz;  // unit rest normals
  int influence_count = 0;        // K: slots per vertex (all methods use the same slots)
  std::vector<uint16_t> joint;    // bone palette index
  std::vector<float> weight;      // normalized, sum 1 per vertex; 0 for gradient-only slots
  // The weight gradients of a whole influence list sum to zero, so where no vertex's list was
  // capped the last slot's is implied (minus the sum of the others) and not stored: the
  // gradient arrays hold gradient_slots() = K - 1 slots, a quarter less of the exact method's
  // gradient traffic at K = 4 (skinning/README.md, "The skinning loop"). Else all K.
  bool implied_last_gradient = false;
  std::vector<float> grad_t1;  // a_k = g_k . t1 (tangent_frame(n)), gradient_slots() slots
  std::vector<float> grad_t2;  // b_k = g_k . t2
  // The rest tangent frame where the input has tangents (RestMesh::tangents; empty otherwise):
  // the tangent Gram-Schmidt orthonormalized against the rest normal, as its coordinates in
  // tangent_frame(n) (t = tangent_c t1 + tangent_s t2, so that the loop rebuilds it from the
  // frame it already has), and the handedness w = +-1: bitangent b = w (n x t).
  std::vector<float> tangent_c, tangent_s, tangent_w;
  std::vector<glm::uvec3> triangles;  // as in the input (original vertex indices)
  std::vector<uint32_t> weld_group;   // vertex -> welded surface point, 0..weld_group_count-1
  std::size_t weld_group_count = 0;
  // 1 where the rest normal agrees with the face average; 0 at hard edges and at isolated
  // vertices (no face average): statistics against `recomputed` leave those out. In the rest
  // data of the limit surface (PreparedCharacter::limit_parts): 1 where its normal is defined.
  std::vector<uint8_t> smooth;
  // Flat shaded: nothing is welded, every vertex is a corner of one triangle, and after posing
  // every method's normal is the posed face normal (exact for a flat face).
  bool flat_shaded = false;
  // Flat parts of an indexed mesh get a copy of a vertex for each further triangle that uses
  // it, after the input's own vertices: vertex -> input vertex. Empty: the input's vertices
  // only (also when a flat input had one vertex per corner already).
  std::vector<uint32_t> source_vertex;
  // The mesh's morph targets over these vertices (morph_targets.h); empty when it has none.
  std::vector<PreparedMorphTarget> morph_targets;
  PrepareReport report;

  int gradient_slots() const { return gradient_slot_count(influence_count, implied_last_gradient); }
};

// (a_k, b_k) of slot k of vertex v, the implied last slot included (summed in the skinning
// loop's order, so that this is the value the loop uses).
glm::vec2 slot_gradient(const PreparedMesh& mesh, int k, std::size_t v);

// Each vertex's influences from the file's lists: joints ascending, zero weights dropped, a joint
// listed twice summed, weights normalized to sum 1 (a rigid mesh, influences_per_vertex 0: joint
// 0, weight 1). Throws InputError naming `what` for a negative or non-finite weight, or weights
// that are all zero; counts the lists that did not sum to 1 (within 1e-6) in `renormalized`.
std::vector<std::vector<Influence>> normalized_influences(const RestMesh& mesh,
                                                          const std::string& what,
                                                          std::size_t* renormalized = nullptr);

// The faces that carry gradients (of weights, of morph deltas): not degenerate, and no two
// corners in one welded group (`groups`). On such a face the linear interpolant of corner values
// f_k has the gradient sum_k f_k basis[k] (skinning/README.md, "Rest normals and weight
// gradients"); returns its area, or 0 (basis not set) for a face that carries none.
double face_gradient_basis(const glm::dvec3 (&x)[3], const std::array<uint32_t, 3>& groups,
                           glm::dvec3 (&basis)[3]);

// Zero area at float resolution relative to the longest edge: such a triangle's normal and
// weight gradient would be noise, and it contributes nothing.
bool degenerate_triangle(const glm::dvec3& x0, const glm::dvec3& x1, const glm::dvec3& x2);

// Throws InputError (naming `what`, e.g. the file and primitive) for out-of-range indices,
// NaN/infinite positions, normals or weights, weights that are all zero or negative.
// `flat_shaded`: prepare for face normals (authored normals, if any, are ignored).
PreparedMesh prepare_rest_mesh(const RestMesh& mesh, const PrepareOptions& options,
                               const std::string& what, bool flat_shaded = false);

// The same surface with no vertex shared by two triangle corners: the input's vertices keep
// their indices (for their first use), and each further use gets a copy appended (attributes
// copied; `source_vertex`, if given, receives the copied vertex of each). Throws
// std::out_of_range on an index outside the vertices.
RestMesh split_shared_vertices(const RestMesh& mesh, std::vector<uint32_t>* source_vertex);

// Area-weighted vertex normals over the welded surface: every copy of a welded point gets the
// same normal. Used for rest normals and for the `recomputed` method. A point with no valid
// face gets `fallback[v]` (normalized) when given, else (0, 0, 1); returns how many did.
std::size_t area_weighted_normals(const float* x, const float* y, const float* z,
                                  std::size_t vertex_count,
                                  const std::vector<glm::uvec3>& triangles,
                                  const std::vector<uint32_t>& weld_group,
                                  std::size_t weld_group_count, const float* fallback_x,
                                  const float* fallback_y, const float* fallback_z, float* out_x,
                                  float* out_y, float* out_z);

}  // namespace skinray

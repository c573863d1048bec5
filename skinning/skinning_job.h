// The per-frame skinning loop, in the manner of ozz-animation's SkinningJob: a struct of spans
// (it owns no buffers) with Validate() and Run(). Positions by linear blend skinning; normals
// by one of the per-vertex methods (exact, eq2, eq3, blended). `recomputed` needs the whole
// posed mesh and lives in posing.h. The loop itself is skinning_kernel.h (see README.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include <glm/glm.hpp>

#include "skinning/cpu_features.h"
#include "skinning/degenerate_normal.h"
#include "skinning/normal_methods.h"
#include "skinning/rest_preparation.h"

namespace skinray {

// An affine bone matrix M_i as three rows: p = (row[r] . (v, 1))_r. Bone matrices are given
// relative to a frame origin (see posing.h) so that float precision does not depend on where
// the character stands in the world.
struct BoneMatrix {
  glm::vec4 row[3];
};

// Per frame, per bone: what the methods need besides M_i. eq3 uses the true inverse-transpose
// of each bone's upper 3x3 (not the cofactor: relative scale between bones matters).
struct BoneNormalMatrix {
  glm::mat3 inverse_transpose;  // Mbar_i^{-T}; the cofactor direction when singular
};

// Per frame, per bone, for dual quaternion skinning: the bone matrix split as
// M_i = [R_i | t_i] [S_i | 0], a rigid part (R_i, t_i) as a unit dual quaternion and the rest
// S_i = R_i^T Mbar_i (scale and shear; symmetric, with a negative eigenvalue where Mbar_i
// mirrors). Quaternions as (x, y, z, w); `dual` = (1/2) (t_i, 0) * real.
struct BoneDualQuaternion {
  glm::vec4 real, dual;
  glm::mat3 scale_shear;  // S_i, column-major
};

// What a run did. A normal is never NaN: where a method's result is zero-length
// (degenerate_normal.h) the vertex takes the next method of its fallback chain
// (method_fallbacks(), normal_methods.h), ending at the rest normal n', which is always defined.
struct SkinningCounters {
  std::size_t fallback_vertices = 0;
  // Vertices whose posed tangent had no part left off the normal (or was zero): they get
  // tangent_frame(N)'s t1, a valid if arbitrary direction.
  std::size_t tangent_fallback_vertices = 0;
  // Vertices whose tangent the scalar pass computed (skinning_job.cpp): all of them where the
  // kernel writes no tangents, else only those the kernel left at zero.
  std::size_t scalar_tangent_vertices = 0;
  // The kernel the last Run() used (kAuto: no run yet). Not merged by callers that sum
  // counters over threads.
  SkinningKernel kernel = SkinningKernel::kAuto;
};

struct SkinningJob {
  // Linear blend (the positions glTF specifies) or dual quaternion skinning.
  SkinningModel skinning = SkinningModel::kLinearBlend;
  // The method of the normal outputs: one of the model's that the loop computes per vertex
  // (NormalSource::kSkinningLoop: exact, eq2, eq3, blended; exact, rotation). Not read when the
  // job has no normal outputs.
  NormalMethod method = NormalMethod::kExact;
  // Which loop runs (cpu_features.h): kAuto picks by CPU and palette size; any other value
  // forces that kernel, and Validate() fails where the CPU or the palette does not allow it.
  SkinningKernel kernel = SkinningKernel::kAuto;

  // Per bone (palette of the part's skin), relative to the frame origin.
  std::span<const BoneMatrix> bones;
  std::span<const BoneNormalMatrix> bone_normals;  // required for kEq3, else may be empty
  // Required for kDualQuaternion; scale_shear symmetric (as compute_bone_dual_quaternions gives).
  std::span<const BoneDualQuaternion> bone_dqs;

  // Prepared rest data (rest_preparation.h); all spans vertex_count long, per-influence spans
  // influence_count * vertex_count long, slot-major; the gradients one slot shorter when the
  // last slot's is implied (minus the sum of the others; only where they sum to zero).
  std::size_t vertex_count = 0;
  int influence_count = 0;
  std::span<const float> rest_x, rest_y, rest_z;
  std::span<const float> rest_nx, rest_ny, rest_nz;
  std::span<const uint16_t> joint;
  std::span<const float> weight, grad_t1, grad_t2;  // grad_* needed for kExact only
  bool implied_last_gradient = false;

  // Outputs, each vertex_count long or empty: posed positions (relative to the frame origin)
  // and unit normals, at least one of the two. Without normals the job skins positions only
  // (what recomputed and the limit reference start from: their normals come from elsewhere,
  // posing.h). Without positions it writes normals only: for the methods a frame poses after
  // the first, on the positions an earlier job wrote (every method but exact, which writes the
  // positions it skins).
  std::span<float> out_x, out_y, out_z;
  std::span<float> out_nx, out_ny, out_nz;

  // Optional, for tangent frames: the rest tangent t = c t1 + d t2 in tangent_frame(n')
  // (PreparedMesh::tangent_c, tangent_s), and the posed unit tangents, vertex_count long each.
  // The posed tangent is the method's (exact J t; eq2, eq3 and blended A t; rotation the
  // blended rotation of S t) orthonormalized against the method's posed normal, so that with
  // the rest handedness w, B = w (N x T) completes the frame. All empty: no tangents, and the
  // loop runs exactly as without them. They need the normal outputs (recomputed's come from
  // posing.h).
  std::span<const float> rest_tc, rest_td;
  std::span<float> out_tx, out_ty, out_tz;

  // Optional, exact (either model) with the tangent inputs above, for the exact mapping
  // of a normal map (skinning/normal_map.h): cof(J) applied to the rest t, s = n' x t and n',
  // all three divided by |cof(J) n'| (so the last is the unit exact normal; zero where that is
  // zero), vertex_count long each. All empty: not computed.
  std::span<float> out_cof_tx, out_cof_ty, out_cof_tz;
  std::span<float> out_cof_sx, out_cof_sy, out_cof_sz;
  std::span<float> out_cof_nx, out_cof_ny, out_cof_nz;

  // Optional, for a morphed rest surface (skinning/README.md, "Morph targets"; morph_targets.h):
  // the rest positions are then the morphed ones, and for the exact method the rest normal and
  // gradients stay the un-morphed surface's, while at `morph_vertices` (ascending, each below
  // vertex_count) its A t becomes A (t + dt), so that J t = A T + sum_i (g_i . t)(p~_i - v): the
  // normal, tangent and cofactor of the morph-then-skin map. morph_dt1[i], morph_dt2[i] are
  // sum_k m_k D_k t1 and sum_k m_k D_k t2 at vertex morph_vertices[i]. Read by exact only (the
  // approximations start from a morphed rest normal instead); all empty: no morph.
  std::span<const uint32_t> morph_vertices;
  std::span<const glm::vec3> morph_dt1, morph_dt2;

  // True when every span has the right length and every joint index is inside `bones`.
  // On false, `why` (if given) says what is wrong.
  bool Validate(std::string* why = nullptr) const;
  // Runs the loop; returns false (doing nothing) when Validate() fails.
  bool Run(SkinningCounters* counters = nullptr) const;
  // The same for vertices [begin, end) only, so that threads can share one job (the per-
  // influence arrays are slot-major, so a vertex range is not a sub-span).
  bool Run(std::size_t begin, std::size_t end, SkinningCounters* counters = nullptr) const;

  // Fills the rest-data spans from a prepared mesh (its tangent frame too, when it has one).
  void SetRest(const PreparedMesh& mesh);
};

// The per-bone normal matrices for eq3 from the bone matrices: the true inverse-transpose of
// each upper 3x3, computed in double. A singular bone (|det| <= 1e-12 |Mbar|_F^3) gets its
// cofactor matrix instead (det * inverse-transpose in the limit: the right direction, and 0
// for a bone scaled to zero), so eq3 stays finite.
void compute_bone_normals(std::span<const BoneMatrix> bones, std::span<BoneNormalMatrix> out);

// The dual quaternion split of each bone matrix, computed in double: R_i is the rotation
// closest to Mbar_i (the polar factor when det Mbar_i > 0; defined for singular and mirroring
// matrices too), S_i = R_i^T Mbar_i. Of the two unit quaternions of R_i, the one with w >= 0.
void compute_bone_dual_quaternions(std::span<const BoneMatrix> bones,
                                   std::span<BoneDualQuaternion> out);

}  // namespace skinray

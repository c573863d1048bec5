// A whole character at one time: bone palettes from the sampled animation, every part posed,
// normals by any set of methods. This is the entry point the renderer and the CLI use.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/base/bounds.h"
#include "skinning/character.h"
#include "skinning/normal_methods.h"
#include "skinning/rest_preparation.h"
#include "skinning/skinning_job.h"

namespace skinray {

// What building the limit-surface reference found (scenes/limit_surface.h), for notes and JSON.
struct LimitSurfaceReport {
  std::size_t parts = 0;         // parts with a limit surface (flat-shaded parts have none)
  std::size_t vertices = 0;      // their vertices
  std::size_t crease_edges = 0;  // welded edges made infinitely sharp (hard edges of the normals)
  // Vertices where the limit normal is not defined, left out of vs_limit (their reference is
  // the exact normal of the coarse mesh, so that images stay whole):
  std::size_t creased = 0;       // on a crease: the surface has a normal on either side
  std::size_t non_manifold = 0;  // on a non-manifold edge or vertex
  std::size_t degenerate = 0;    // on a zero-area face, isolated, or with parallel tangents
  // Vertices whose limit influence list was longer than kMaxInfluences: the smallest weights
  // (then gradients) dropped, the rest renormalized.
  std::size_t capped = 0;
  bool rest_normals_from_limit = false;  // the methods start from the limit's rest normals
  std::size_t excluded() const { return creased + non_manifold + degenerate; }
};

struct PreparedCharacter {
  const Character* character = nullptr;  // not owned; must outlive this
  std::vector<PreparedMesh> parts;       // parallel to character->parts
  // The limit-surface reference as rest data of the skinning loop: per part, per prepared
  // vertex, the limit position and normal, the limit weights and their surface gradients, so
  // that the exact method of the loop poses the limit surface's normal (kLimit). `smooth` is 1
  // where that normal is defined. Empty when not built (scenes/limit_surface.h builds it).
  std::vector<PreparedMesh> limit_parts;
  LimitSurfaceReport limit_report;
  bool has_limit() const { return !limit_parts.empty(); }
  // Parts prepared flat (glTF primitives without NORMAL), and their vertices: for captions.
  std::size_t flat_shaded_parts() const;
  std::size_t flat_shaded_vertices() const;
  std::size_t triangle_count() const;
  // Throws InputError naming the character's source when it has no triangle of non-zero area at
  // rest: nothing to render or measure (a file of POINTS or LINES only, or of degenerate or
  // empty primitives).
  void check_has_triangles() const;
};

// "FILE: part P 'NAME'", how errors about a part name it.
std::string part_label(const Character& character, std::size_t p);

// True for a primitive from a file that has no NORMAL, unless the options ask for smooth
// normals: glTF 2.0 says such a primitive is flat shaded. Procedural parts (source_mesh -1)
// without normals are smooth by design.
bool flat_shaded(const Part& part, const PrepareOptions& options);

// Throws InputError naming the character's source and the part on bad rest data. Parts for
// which flat_shaded() holds are prepared flat.
PreparedCharacter prepare_character(const Character& character, const PrepareOptions& options = {});

// Splits the shared vertices of every flat-shaded part in the Character itself (see
// split_shared_vertices), so that whatever indexes the Character's meshes (texture coordinates,
// mesh export) matches the prepared vertices. prepare_character does the same internally when
// this was not called; the input's vertex indices keep their meaning either way.
void unweld_flat_shaded_parts(Character& character, const PrepareOptions& options);

// Bone matrices of every part at one time. Computed in double from the node hierarchy, then
// made relative to `origin` and rounded to float, so that positions and normals do not lose
// precision when the character stands far from the world origin.
struct FramePose {
  SkinningModel skinning = SkinningModel::kLinearBlend;
  glm::dvec3 origin{0.0};
  std::vector<glm::dmat4> node_world;
  std::vector<std::vector<BoneMatrix>> part_bones;  // per part: its palette (1 bone if rigid)
  std::vector<std::vector<BoneNormalMatrix>> part_bone_normals;  // linear blend only (eq3)
  std::vector<std::vector<BoneDualQuaternion>> part_bone_dqs;    // dual quaternion skinning only
  // Per part: its node's morph weights at this time (sample_morph_weights), empty for a part
  // without morph targets.
  std::vector<std::vector<float>> part_morph_weights;
};

// animation -1: rest pose (the morph weights are then the file's and the overrides). `origin`:
// the world point the bones are made relative to; none: the
// mean bone translation of this frame (near the character). Throws InputError on non-finite
// matrices.
FramePose sample_frame_pose(const Character& character, int animation, double time,
                            SkinningModel skinning = SkinningModel::kLinearBlend,
                            std::optional<glm::dvec3> origin = std::nullopt);

struct Vec3Soa {
  std::vector<float> x, y, z;
  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) { x.resize(n), y.resize(n), z.resize(n); }
  glm::vec3 operator[](std::size_t i) const { return {x[i], y[i], z[i]}; }
};

struct PosedPart {
  Vec3Soa positions;                          // relative to PosedCharacter::origin
  std::array<Vec3Soa, kMethodCount> normals;  // indexed by method_index; empty if not asked
  // With tangents asked for, where the part has a rest tangent frame: each method's posed unit
  // tangent, orthogonal to its normal (SkinningJob's out_t*; recomputed: MikkTSpace on the
  // posed mesh). The handedness is the rest one, PreparedMesh::tangent_w.
  std::array<Vec3Soa, kMethodCount> tangents;
  // With tangents and exact asked for (either skinning model), where the part has a rest
  // tangent frame: cof(J) t, cof(J) (n' x t), cof(J) n' over |cof(J) n'| (SkinningJob::
  // out_cof_*), the exact mapping of a normal map. Empty otherwise.
  std::array<Vec3Soa, 3> exact_cofactor;
  bool has_exact_cofactor() const { return !exact_cofactor[0].x.empty(); }
};

struct PosedCharacter {
  std::vector<PosedPart> parts;                               // parallel to character->parts
  std::array<std::size_t, kMethodCount> fallback_vertices{};  // per method
  std::array<std::size_t, kMethodCount> tangent_fallback_vertices{};  // per method
  // Per part: the morph weights it was posed with (FramePose::part_morph_weights).
  std::vector<std::vector<float>> part_morph_weights;
  // The world point the positions and bounds are relative to (FramePose::origin): what the ray
  // tracer and the camera see, so that an image does not depend on where the character stands.
  glm::dvec3 origin{0.0};
  Bounds bounds{glm::vec3(0.0f), glm::vec3(0.0f)};  // of all posed positions (none: the origin)

  // Vertex v of `part` and the bounds in world space.
  glm::dvec3 world_position(std::size_t part, std::size_t v) const {
    return glm::dvec3(parts[part].positions[v]) + origin;
  }
  Bounds world_bounds() const {
    return Bounds{glm::vec3(glm::dvec3(bounds.lo) + origin),
                  glm::vec3(glm::dvec3(bounds.hi) + origin)};
  }
  // Every vertex of `part` in world space, rounded to float (for comparisons and exports).
  Vec3Soa world_positions(std::size_t part) const;
};

// Poses every part by pose.skinning and computes normals for each method in `methods`, which
// must all be the model's (skinning_has_method) or kLimit when prepared.has_limit() (else
// std::invalid_argument: callers validate user input first). kLimit is the model's exact
// method run on the limit rest data. In a flat-shaded part every method's normal is the posed
// face normal. A part with active morph weights is morphed first (morph_targets.h): the exact
// method follows the morph-then-skin map, the others start from the morphed rest normal, as
// engines do; kLimit is then refused (InputError: the limit reference does not follow morphs).
// How posing spreads the skinning of a large part over threads: `parallel(count, body)` must call
// body(begin, end) for disjoint ranges covering [0, count), on any threads, and return when all
// are done. Empty: one range on the calling thread. skinning/ starts no threads itself; the
// renderer passes TBB's (renderer/parallel.h), so that --threads holds for posing too.
using ParallelRanges = std::function<void(
    std::size_t count, const std::function<void(std::size_t begin, std::size_t end)>& body)>;

// `tangents`: also the posed tangents of every method but kLimit, in the parts that have a rest
// tangent frame (not flat-shaded ones).
PosedCharacter pose_character(const PreparedCharacter& prepared, const FramePose& pose,
                              std::span<const NormalMethod> methods,
                              const ParallelRanges& parallel = {}, bool tangents = false);

// The prepared character posed at `time` of `animation` (-1: rest pose) by `skinning`:
// sample_frame_pose (with `origin`), then pose_character. What every command and the turntable
// loop call.
PosedCharacter pose_at(const PreparedCharacter& prepared, int animation, double time,
                       std::span<const NormalMethod> methods, const ParallelRanges& parallel = {},
                       SkinningModel skinning = SkinningModel::kLinearBlend, bool tangents = false,
                       std::optional<glm::dvec3> origin = std::nullopt);

}  // namespace skinray

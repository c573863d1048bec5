// The smooth reference: the Loop limit surface of each part's welded rest mesh, built with
// OpenSubdiv, with the skin weights carried as vertex primvars (skinning/README.md, "The
// limit-surface reference"). It is laid out as rest data of the skinning loop
// (PreparedCharacter::limit_parts), so that a pose costs one run of the exact method.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "skinning/character.h"
#include "skinning/posing.h"
#include "skinning/rest_preparation.h"

namespace skinray {

// Which rest normals the methods start from.
enum class RestNormals {
  kAuthored,  // the file's (or computed when it has none): figures include how far they are
              // from the smooth surface
  kLimit,     // the limit surface's: at the bind pose every method equals the reference
};

struct LimitOptions {
  // Hard edges of the authored normals become infinitely sharp creases (their vertices are then
  // left out: two normals meet there). false: one smooth surface over every edge, for faceted
  // models whose split normals are a style rather than a crease.
  bool hard_edge_creases = true;
};

// The limit rest data of one prepared part (not flat-shaded): per prepared vertex, the limit
// position P and unit normal of the welded vertex's limit point, the limit weights w_i of every
// joint of its one-ring and their surface gradients (dw_i/du = g_i . dP/du, the same for v), in
// the slot layout of PreparedMesh, relative to tangent_frame(normal). `smooth` is 1 where the
// limit normal is defined; elsewhere the row is the coarse vertex's own (see LimitSurfaceReport).
// `rigid`: the part is not skinned (one bone, weight 1), whatever joints `mesh` holds.
// Hard edges of the authored normals (copies of a welded vertex whose normals differ by more
// than options.hard_edge_degrees on the two faces of an edge) become infinitely sharp creases
// unless `limit_options` says not; boundaries are interpolated. Adds to `report`.
PreparedMesh limit_rest_mesh(const RestMesh& mesh, bool rigid, const PreparedMesh& prepared,
                             const PrepareOptions& options, const LimitOptions& limit_options,
                             LimitSurfaceReport& report);

// prepare_character, then limit_parts for every part. With RestNormals::kLimit the parts are
// prepared again from the limit normals where they are defined (the file's elsewhere), keeping
// the first preparation's `smooth` flags, which say where the file has hard edges.
PreparedCharacter prepare_character_with_limit(const Character& character,
                                               const PrepareOptions& options,
                                               RestNormals rest_normals,
                                               const LimitOptions& limit_options = {});

}  // namespace skinray

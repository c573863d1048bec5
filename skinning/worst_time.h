// When in an animation a method is furthest from exact (the area-weighted mean angle over the
// whole character, found by a coarse-to-fine search over time), and which way the character
// faces then (the skeleton root's yaw), so that a caller can frame its worst moment.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/character.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// Each vertex's share of the rest surface: one third of the rest areas of the triangles it is a
// corner of. Computed once per character and reused for every pose, since the weights of an
// area-weighted error are the rest areas (the posed areas would move with the error measured).
struct RestVertexAreas {
  // Per part (parallel to prepared.parts), per prepared vertex; empty for flat-shaded parts,
  // which every statistic leaves out (every method gives the face normal there).
  std::vector<std::vector<double>> per_part;
  double total = 0;  // the sum of every entry: the rest area of the parts measured
};

// The rest vertex areas of every part that is not flat-shaded, in double from the prepared rest
// positions.
RestVertexAreas rest_vertex_areas(const PreparedCharacter& prepared);

// sum_v a_v angle(n_method(v), n_exact(v)) / sum_v a_v in degrees, a_v the rest vertex areas,
// over every part that is not flat-shaded; 0 when those parts have no area. `posed` must hold
// exact's and `method`'s normals (std::invalid_argument otherwise, as grouped_angles).
double area_weighted_error_deg(const PreparedCharacter& prepared, const PosedCharacter& posed,
                               NormalMethod method);
// The same with the areas computed once (`areas` from rest_vertex_areas of the same prepared
// character), what a search over many poses calls.
double area_weighted_error_deg(const RestVertexAreas& areas, const PosedCharacter& posed,
                               NormalMethod method);

// How finely worst_error_time searches: a coarse pass, then rounds that zoom in on its best.
// Errors within this relative difference are a tie for worst_error_time (float noise).
inline constexpr double kWorstTimeTieTolerance = 1e-6;

struct WorstTimeSearch {
  int samples = 64;         // evenly spaced times over the whole animation (>= 2)
  int refine_samples = 16;  // times per refinement round (>= 2 when there are rounds)
  int refine_rounds = 2;    // rounds, each around the best so far (>= 0)
};

// The worst time found and what finding it cost.
struct WorstTime {
  double time = 0;       // seconds, in [0, end_time()] of the animation
  double error_deg = 0;  // area_weighted_error_deg of the method at `time`
  int poses = 0;         // poses evaluated
};

// The time in [0, end_time()] of `animation` with the largest area_weighted_error_deg
// of `method` against exact under `skinning`: the best of `samples` evenly spaced times
// (evenly_spaced_times), then `refine_rounds` times the best of `refine_samples` evenly spaced
// times in [best - h, best + h] clamped to the animation, h the spacing of the previous pass;
// a time replaces the best only when its error is larger by more than kWorstTimeTieTolerance,
// so the first evaluated wins a tie: the coarse grid's (the earliest of them), whose times
// include the clip's ends, where a growing bend peaks. A search, not a proof: a peak narrower than
// the coarse spacing can be missed. Each time costs one pose_at with exact and `method` only, so
// the cost is poses = samples + refine_rounds * refine_samples poses (96 by default); a pose (end
// time 0: every channel keyed at 0 only) is posed once, at 0. Animation -1 (none): {0, the error at
// rest, 1 pose}. Throws InputError for an animation that does not exist or search settings out of
// range.
WorstTime worst_error_time(const PreparedCharacter& prepared, int animation, NormalMethod method,
                           SkinningModel skinning, const ParallelRanges& parallel = {},
                           const WorstTimeSearch& search = {});

// The unit horizontal (y = 0) world direction the character's front faces at `time` of
// `animation` (-1: rest): the rest front (glTF's +Z, or -Z when front_faces_minus_z: how the
// asset faces as drawn at rest) turned by the skeleton root's motion from its rest pose,
// M = world(root, time) * inverse(world(root, rest)), its 3x3 applied to the rest front,
// normalized, projected on the XZ plane and normalized again. The root is that of the first skin
// with joints: its first joint whose parent is not one of the skin's joints. Measured from the
// rest pose, not the bind pose (the inverse bind matrix): a Z-up export whose root is rotated
// -90 degrees about X at rest, or whose bind pose is not its rest pose, faces the rest front at
// rest.
// The rest front when there is no skin, or when the turned front is within 1e-3 of vertical
// (the root pitched straight up or down: no yaw to speak of). Throws InputError for an
// animation that does not exist.
glm::dvec3 front_direction(const Character& character, int animation, double time);

}  // namespace skinray

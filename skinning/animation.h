// Animation sampling (glTF 2.0 rules) and the node hierarchy to world matrices.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "skinning/character.h"

namespace skinray {

// Value of one channel at `time` seconds, following the glTF 2.0 spec: times before the
// channel's own first key and after its own last clamp to those keys' values; STEP holds the
// previous key; LINEAR lerps (rotations slerp); CUBICSPLINE is the Hermite spline with tangents
// scaled by the key interval; rotations are normalized after interpolation. Returns xyz (w = 0) or
// a quaternion as xyzw.
glm::dvec4 sample_channel(const AnimationChannel& channel, double time);

// Values of a `weights` channel (AnimatedPath::kWeights) at `time`, weight_count of them, by
// the same rules as sample_channel (no normalization).
std::vector<float> sample_weights(const AnimationChannel& channel, double time);

// Morph weights of every node at `time` in `animation` (-1: the rest pose), one vector per node
// (empty for a node without morph targets): Node::morph_weights, replaced by the animation's
// `weights` channel of that node where it has one, then Node::morph_weight_overrides over both.
// Throws InputError on a channel whose weight count is not its node's target count.
std::vector<std::vector<float>> sample_morph_weights(const Character& character, int animation,
                                                     double time);

// Local transforms of every node at `time` in animation `animation` (-1: the rest pose).
std::vector<NodeTransform> sample_local_transforms(const Character& character, int animation,
                                                   double time);

// World matrices from local transforms; works for any node order (parents need not come
// first). Throws InputError on a cycle.
std::vector<glm::dmat4> world_matrices(const Character& character,
                                       const std::vector<NodeTransform>& local);

glm::dmat4 local_matrix(const NodeTransform& transform);

// The time in [0, end_time()] at which the skinned joints are bent furthest from the bind
// pose: the largest sum, over every skin's joints, of the rotation angle of the bone matrix
// world(joint) * inverse_bind (its polar rotation factor, so scale does not count). Candidates
// are `samples` evenly spaced times plus the animation's key times (piecewise animations peak
// at keys; at most 16 * samples of them), both reduced when the animated joints are so many
// that the product of times and moving nodes would exceed about a million; the earliest
// maximum wins. Only the skinned joints' animated chains are recomputed per time, in one
// linear pass. Used as the default `--time`; 0 for animation -1.
double most_bent_time(const Character& character, int animation, int samples = 64);

}  // namespace skinray

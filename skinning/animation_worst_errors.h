// Every animation of a character at its own worst moment (skinning/worst_time.h): what a report's
// table of clips shows, so that a file's quiet clips and its violent one are told apart.
#pragma once

#include <span>
#include <vector>

#include "skinning/error_over_time.h"
#include "skinning/worst_time.h"

namespace skinray {

// The poses a table of every clip may cost, searches and statistics included: 16 clips at
// worst_error_time's full search (96 poses each, so a clip's time is the one `compare` and `stats`
// choose), more clips with a coarser search each (animation_search).
inline constexpr int kAnimationTablePoses = 16 * 96;

struct AnimationWorstError {
  int animation = -1;       // into Character::animations
  WorstTime worst;          // worst_error_time of the ranking method
  WorstTimeSearch search;   // how finely it was searched (animation_search)
  TimeErrorStats at_worst;  // every method's statistics against exact at worst.time
};

// The search for each of `animations` clips within `max_poses` poses: WorstTimeSearch{} (96
// poses) when all fit, else per clip max(12, max_poses / animations) poses, a sixth of them in
// each of the 2 refinement rounds (at least 2), the rest on the coarse grid. Past max_poses / 12
// clips the cost grows by 12 poses a clip.
WorstTimeSearch animation_search(int animations, int max_poses = kAnimationTablePoses);

// For every animation of `prepared`'s character, in file order: worst_error_time of `ranked`
// under `skinning` (animation_search of the clip count) and errors_at that time of `methods`.
// Costs per clip its search's poses plus one. Empty without animations.
std::vector<AnimationWorstError> animation_worst_errors(const PreparedCharacter& prepared,
                                                        NormalMethod ranked,
                                                        std::span<const NormalMethod> methods,
                                                        SkinningModel skinning,
                                                        const ParallelRanges& parallel = {},
                                                        int max_poses = kAnimationTablePoses);

}  // namespace skinray

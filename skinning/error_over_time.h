// When in the animation each method goes wrong: the whole-character angle error against exact
// at evenly spaced times.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "skinning/angle_error.h"
#include "skinning/character.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

struct TimeErrorStats {
  double time = 0.0;  // seconds
  // Indexed by method_index; filled for the methods asked for, as character_error_stats does.
  std::array<AngleErrorStats, kMethodCount> vs_exact;
};

// `samples` (>= 2) evenly spaced times from 0 to end_time() of `animation`, both included (all
// 0 for a pose: a clip whose keys are all at 0). Throws InputError when samples < 2 or the
// animation does not exist.
std::vector<double> evenly_spaced_times(const Animation& animation, int samples);

// Each method's statistics against exact at `time` of `animation` (-1: rest): one pose_at with
// exact added to `methods`.
TimeErrorStats errors_at(const PreparedCharacter& prepared, int animation, double time,
                         std::span<const NormalMethod> methods, const ParallelRanges& parallel = {},
                         SkinningModel skinning = SkinningModel::kLinearBlend);

// At each of evenly_spaced_times() (errors_at): the prepared character posed (pose_at, with exact
// added to `methods`) and each method's statistics against exact. The rest data is prepared once;
// each sample costs one pose.
std::vector<TimeErrorStats> error_over_time(const PreparedCharacter& prepared, int animation,
                                            int samples, std::span<const NormalMethod> methods,
                                            const ParallelRanges& parallel = {},
                                            SkinningModel skinning = SkinningModel::kLinearBlend);

}  // namespace skinray

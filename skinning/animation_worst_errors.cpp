#include "skinning/animation_worst_errors.h"

#include <algorithm>

namespace skinray {

WorstTimeSearch animation_search(int animations, int max_poses) {
  const WorstTimeSearch full;
  const int full_poses = full.samples + full.refine_rounds * full.refine_samples;
  if (animations <= 0 || animations * full_poses <= max_poses) return full;
  const int poses = std::max(12, max_poses / animations);
  WorstTimeSearch coarse;
  coarse.refine_rounds = 2;
  coarse.refine_samples = std::max(2, poses / 6);
  coarse.samples = std::max(2, poses - coarse.refine_rounds * coarse.refine_samples);
  return coarse;
}

std::vector<AnimationWorstError> animation_worst_errors(
    const PreparedCharacter& prepared, NormalMethod ranked, std::span<const NormalMethod> methods,
    SkinningModel skinning, const ParallelRanges& parallel, int max_poses) {
  const int animations = static_cast<int>(prepared.character->animations.size());
  const WorstTimeSearch search = animation_search(animations, max_poses);
  std::vector<AnimationWorstError> table;
  for (int a = 0; a < animations; ++a) {
    AnimationWorstError& row = table.emplace_back();
    row.animation = a;
    row.search = search;
    row.worst = worst_error_time(prepared, a, ranked, skinning, parallel, search);
    row.at_worst = errors_at(prepared, a, row.worst.time, methods, parallel, skinning);
  }
  return table;
}

}  // namespace skinray

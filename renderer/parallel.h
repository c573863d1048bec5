// The project's one threading policy: TBB. The skinray command caps TBB's workers for the
// whole process at --threads (tbb::global_control, renderer/cli/render_options.h); library
// code creates no threads or arenas of its own and runs its loops with TBB, so every stage
// (posing, tracing, shading, encoding) holds to --threads.
#pragma once

#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "skinning/posing.h"

namespace skinray {

// ParallelRanges for posing: ranges of at least `grain` vertices, run by TBB.
inline ParallelRanges tbb_ranges(std::size_t grain = std::size_t{1} << 14) {
  return [grain](std::size_t count, const std::function<void(std::size_t, std::size_t)>& body) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, grain),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  };
}

}  // namespace skinray

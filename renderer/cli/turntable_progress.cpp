#include "renderer/cli/turntable_progress.h"

#include <cstdio>

namespace skinray::cli {

TurntableProgress::TurntableProgress(int frames_to_render, bool enabled)
    : total_(frames_to_render), enabled_(enabled) {}

void TurntableProgress::frame_done() {
  ++done_;
  if (!enabled_) return;
  const double elapsed = timer_.seconds();
  const double left = elapsed / done_ * (total_ - done_);
  std::fprintf(stderr, "\rframe %d of %d, %.1f s elapsed, about %.1f s left   ", done_, total_,
               elapsed, left);
  std::fflush(stderr);
}

void TurntableProgress::finish() {
  if (enabled_ && done_ > 0) std::fputc('\n', stderr);
}

std::string turntable_summary(int rendered, int skipped, const FrameTimes& total,
                              double wall_seconds) {
  char line[256];
  const double per = rendered > 0 ? 1.0 / rendered : 0.0;
  std::snprintf(line, sizeof line,
                "rendered %d frame%s (%d already complete, skipped) in %.2f s: %.3f s/frame "
                "(posing %.3f, BVH %.3f, tracing %.3f, writing %.3f)",
                rendered, rendered == 1 ? "" : "s", skipped, wall_seconds, wall_seconds * per,
                total.posing * per, total.bvh * per, total.tracing * per, total.writing * per);
  return line;
}

}  // namespace skinray::cli

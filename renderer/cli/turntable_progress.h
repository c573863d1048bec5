// What `skinray turntable` prints while and after it renders.
#pragma once

#include <string>

#include "renderer/turntable/turntable.h"
#include "skinning/base/timer.h"

namespace skinray::cli {

// "frame k of N, elapsed, time left" on one terminal line, rewritten as frames finish; silent
// unless `enabled` (the CLI passes isatty(2)).
class TurntableProgress {
 public:
  TurntableProgress(int frames_to_render, bool enabled);
  void frame_done();
  void finish();  // ends the progress line

 private:
  int total_, done_ = 0;
  bool enabled_;
  Timer timer_;
};

// "rendered 24 frames (0 skipped) in 1.92 s: 0.080 s/frame (posing 0.004, BVH 0.001,
// tracing 0.070, writing 0.005)".
std::string turntable_summary(int rendered, int skipped, const FrameTimes& total,
                              double wall_seconds);

}  // namespace skinray::cli

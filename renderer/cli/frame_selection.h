// Which frames of a turntable this run renders: --range A-B and --shard K/N.
#pragma once

#include <string>
#include <vector>

namespace skinray::cli {

// `range` "A-B" (inclusive, 0-based) keeps frames A..B; `shard` "K/N" keeps frames whose index
// modulo N is K, so that N jobs given shards 0/N .. N-1/N split the frames between them. Both may
// be given; empty means all.
struct FrameSelection {
  int frame_count = 24;
  std::string range = {};
  std::string shard = {};
};

// The chosen frame indices, ascending. Throws InputError naming the option and what is wrong
// (malformed text, A > B, B >= frame_count, K >= N, frame_count < 1).
std::vector<int> select_frames(const FrameSelection& selection);

}  // namespace skinray::cli

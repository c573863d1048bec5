// Which frames of a turntable this run renders: --range A-B, --shard K/N and --shard auto
// (K from a job array's index variable).
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

namespace skinray::cli {

// The index variables of a Slurm job array and of a Kubernetes Indexed Job, in the order
// --shard auto looks for them.
inline constexpr std::array<const char*, 2> kShardIndexVariables = {"SLURM_ARRAY_TASK_ID",
                                                                    "JOB_COMPLETION_INDEX"};

// `range` "A-B" (inclusive, 0-based) keeps frames A..B; `shard` "K/N" keeps frames whose index
// modulo N is K, so that N jobs given shards 0/N .. N-1/N split the frames between them. Both may
// be given; empty means all. `shard` "auto" takes K from the first of kShardIndexVariables set
// in `environment` and N from `shard_count` (a job array's own counts cannot give N: an index
// resubmitted alone is an array of one).
struct FrameSelection {
  int frame_count = 24;
  std::string range = {};
  std::string shard = {};
  int shard_count = 0;                                  // --shard-count; 0: not given
  std::map<std::string, std::string> environment = {};  // variable -> value, for --shard auto
};

// The kShardIndexVariables set in this process's environment (for FrameSelection::environment;
// the selection itself never reads the environment).
std::map<std::string, std::string> shard_index_environment();

// The chosen frame indices, ascending. Throws InputError naming the option and what is wrong
// (malformed text, A > B, B >= frame_count, K >= N, frame_count < 1, --shard auto without
// --shard-count or without an index variable, --shard-count without --shard auto).
std::vector<int> select_frames(const FrameSelection& selection);

}  // namespace skinray::cli

// The turntable command's own parts: frame selection (--range, --shard), the progress line and
// the closing summary.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/cli/frame_selection.h"
#include "renderer/cli/turntable_progress.h"
#include "skinning/base/input_error.h"
#include "tests/cli/cli_runner.h"

namespace skinray::cli {
namespace {

namespace fs = std::filesystem;

std::vector<int> iota(int first, int last, int step = 1) {
  std::vector<int> v;
  for (int i = first; i <= last; i += step) v.push_back(i);
  return v;
}

TEST(SelectFrames, AllFramesByDefault) {
  EXPECT_EQ(select_frames({.frame_count = 24}), iota(0, 23));
  EXPECT_EQ(select_frames({.frame_count = 1}), std::vector<int>{0});
}

TEST(SelectFrames, RangeIsInclusive) {
  EXPECT_EQ(select_frames({.frame_count = 24, .range = "3-7"}), iota(3, 7));
  EXPECT_EQ(select_frames({.frame_count = 24, .range = "23-23"}), std::vector<int>{23});
  EXPECT_EQ(select_frames({.frame_count = 24, .range = "0-23"}), iota(0, 23));
}

TEST(SelectFrames, ShardTakesEveryNthFrameStartingAtK) {
  EXPECT_EQ(select_frames({.frame_count = 10, .shard = "0/3"}), (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(select_frames({.frame_count = 10, .shard = "2/3"}), (std::vector<int>{2, 5, 8}));
  EXPECT_EQ(select_frames({.frame_count = 10, .shard = "0/1"}), iota(0, 9));
  EXPECT_TRUE(select_frames({.frame_count = 2, .shard = "3/4"}).empty());
}

TEST(SelectFrames, ShardsPartitionTheFrames) {
  for (int count : {1, 2, 3, 7}) {
    std::vector<int> seen(50, 0);
    for (int k = 0; k < count; ++k)
      for (int f : select_frames(
               {.frame_count = 50, .shard = std::to_string(k) + "/" + std::to_string(count)}))
        ++seen[f];
    for (int f = 0; f < 50; ++f) EXPECT_EQ(seen[f], 1) << "frame " << f << " shards " << count;
  }
}

TEST(SelectFrames, RangeAndShardCombine) {
  // Shards go by the frame index, so the same shard of a range is a subset of the whole shard.
  EXPECT_EQ(select_frames({.frame_count = 24, .range = "5-14", .shard = "1/4"}),
            (std::vector<int>{5, 9, 13}));
}

TEST(SelectFrames, BadInputNamesTheOption) {
  const auto message = [](const FrameSelection& s) {
    try {
      select_frames(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({.frame_count = 0}).find("--frames"), std::string::npos);
  EXPECT_NE(message({.frame_count = 24, .range = "7-3"}).find("--range 7-3"), std::string::npos);
  EXPECT_NE(message({.frame_count = 24, .range = "0-24"}).find("past the last frame 23"),
            std::string::npos);
  for (const char* bad : {"5", "a-b", "-3", "3-", "1-2-3", "1.5-3", " 1-3", "1--3"}) {
    EXPECT_NE(message({.frame_count = 24, .range = bad}).find("expected A-B"), std::string::npos)
        << bad;
  }
  for (const char* bad : {"1", "a/b", "1/0", "/2", "1/", "-1/2"})
    EXPECT_NE(message({.frame_count = 24, .shard = bad}).find("expected K/N"), std::string::npos)
        << bad;
  EXPECT_NE(message({.frame_count = 24, .shard = "4/4"}).find("K must be below N"),
            std::string::npos);
}

std::string selection_error(const FrameSelection& s) {
  try {
    select_frames(s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SelectFrames, ShardAutoTakesKFromTheJobArrayIndex) {
  EXPECT_EQ(select_frames({.frame_count = 10,
                           .shard = "auto",
                           .shard_count = 3,
                           .environment = {{"SLURM_ARRAY_TASK_ID", "2"}}}),
            (std::vector<int>{2, 5, 8}));
  EXPECT_EQ(select_frames({.frame_count = 10,
                           .shard = "auto",
                           .shard_count = 4,
                           .environment = {{"JOB_COMPLETION_INDEX", "1"}}}),
            (std::vector<int>{1, 5, 9}));
  // Slurm's variable comes first; an empty one counts as unset.
  EXPECT_EQ(
      select_frames({.frame_count = 6,
                     .shard = "auto",
                     .shard_count = 2,
                     .environment = {{"SLURM_ARRAY_TASK_ID", "1"}, {"JOB_COMPLETION_INDEX", "0"}}}),
      (std::vector<int>{1, 3, 5}));
  EXPECT_EQ(
      select_frames({.frame_count = 6,
                     .shard = "auto",
                     .shard_count = 2,
                     .environment = {{"SLURM_ARRAY_TASK_ID", ""}, {"JOB_COMPLETION_INDEX", "0"}}}),
      (std::vector<int>{0, 2, 4}));
  // A task resubmitted alone (--array=8, an array of one) still takes its 8th share.
  EXPECT_EQ(select_frames({.frame_count = 20,
                           .shard = "auto",
                           .shard_count = 9,
                           .environment = {{"SLURM_ARRAY_TASK_ID", "8"}}}),
            (std::vector<int>{8, 17}));
}

TEST(SelectFrames, ShardAutoRefusesWhatCannotBeAShard) {
  const std::string none = selection_error({.frame_count = 10, .shard = "auto", .shard_count = 3});
  EXPECT_NE(none.find("SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX is set"), std::string::npos)
      << none;
  EXPECT_NE(selection_error({.frame_count = 10,
                             .shard = "auto",
                             .shard_count = 3,
                             .environment = {{"SLURM_ARRAY_TASK_ID", "3"}}})
                .find("SLURM_ARRAY_TASK_ID=3 is not below --shard-count 3"),
            std::string::npos);
  EXPECT_NE(selection_error({.frame_count = 10,
                             .shard = "auto",
                             .shard_count = 3,
                             .environment = {{"JOB_COMPLETION_INDEX", "x1"}}})
                .find("JOB_COMPLETION_INDEX='x1' is not a shard index"),
            std::string::npos);
  EXPECT_NE(selection_error(
                {.frame_count = 10, .shard = "auto", .environment = {{"SLURM_ARRAY_TASK_ID", "0"}}})
                .find("needs --shard-count N"),
            std::string::npos);
  EXPECT_NE(selection_error({.frame_count = 10, .shard = "1/2", .shard_count = 2})
                .find("--shard-count 2: only with --shard auto"),
            std::string::npos);
}

TEST(TurntableSummary, SecondsPerFrameSplitByStage) {
  const FrameTimes times{.posing = 0.2, .bvh = 0.1, .tracing = 1.5, .writing = 0.2};
  EXPECT_EQ(turntable_summary(20, 4, times, 2.4),
            "rendered 20 frames (4 already complete, skipped) in 2.40 s: 0.120 s/frame "
            "(posing 0.010, BVH 0.005, tracing 0.075, writing 0.010)");
}

TEST(TurntableProgress, ShowsFrameElapsedAndTimeLeftOnOneLine) {
  const fs::path folder = test::fresh_test_folder();
  const fs::path log = folder / "stderr.txt";
  std::fflush(stderr);
  const int saved = ::dup(2);
  FILE* file = std::fopen(log.c_str(), "w");
  ::dup2(::fileno(file), 2);
  {
    TurntableProgress progress(3, true);
    progress.frame_done();
    progress.frame_done();
    progress.finish();
    TurntableProgress silent(3, false);
    silent.frame_done();
    silent.finish();
  }
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::fclose(file);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\rframe 1 of 3, "), std::string::npos) << text;
  EXPECT_NE(text.find("\rframe 2 of 3, "), std::string::npos) << text;
  EXPECT_NE(text.find(" s elapsed, about "), std::string::npos) << text;
  EXPECT_NE(text.find(" s left"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');                              // finish() ends the line
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 2);  // the silent one printed nothing
}

}  // namespace
}  // namespace skinray::cli

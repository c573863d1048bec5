#include "renderer/cli/frame_selection.h"

#include <charconv>
#include <optional>
#include <string_view>

#include "skinning/input_error.h"

namespace skinray::cli {

namespace {

// A whole non-negative decimal integer, or nullopt.
std::optional<int> parse_count(std::string_view text) {
  int value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < 0) return std::nullopt;
  return value;
}

}  // namespace

std::vector<int> select_frames(const FrameSelection& selection) {
  const int n = selection.frame_count;
  if (n < 1) throw InputError("--frames " + std::to_string(n) + ": need at least one frame");
  int first = 0, last = n - 1;
  if (!selection.range.empty()) {
    const std::string& text = selection.range;
    const std::size_t dash = text.find('-');
    const std::optional<int> a = dash == std::string::npos
                                     ? std::nullopt
                                     : parse_count(std::string_view(text).substr(0, dash));
    const std::optional<int> b = dash == std::string::npos
                                     ? std::nullopt
                                     : parse_count(std::string_view(text).substr(dash + 1));
    if (!a || !b)
      throw InputError("--range '" + text + "': expected A-B, two frame numbers such as 0-11");
    if (*a > *b) throw InputError("--range " + text + ": the first frame is after the last");
    if (*b >= n)
      throw InputError("--range " + text + ": frame " + std::to_string(*b) +
                       " is past the last frame " + std::to_string(n - 1) + " (--frames " +
                       std::to_string(n) + ")");
    first = *a, last = *b;
  }
  int shard_index = 0, shard_count = 1;
  if (!selection.shard.empty()) {
    const std::string& text = selection.shard;
    const std::size_t slash = text.find('/');
    const std::optional<int> k = slash == std::string::npos
                                     ? std::nullopt
                                     : parse_count(std::string_view(text).substr(0, slash));
    const std::optional<int> count = slash == std::string::npos
                                         ? std::nullopt
                                         : parse_count(std::string_view(text).substr(slash + 1));
    if (!k || !count || *count < 1)
      throw InputError("--shard '" + text + "': expected K/N with N >= 1, such as 0/4");
    if (*k >= *count)
      throw InputError("--shard " + text + ": K must be below N (shards 0/" +
                       std::to_string(*count) + " .. " + std::to_string(*count - 1) + "/" +
                       std::to_string(*count) + ")");
    shard_index = *k, shard_count = *count;
  }
  std::vector<int> frames;
  for (int f = first; f <= last; ++f)
    if (f % shard_count == shard_index) frames.push_back(f);
  return frames;
}

}  // namespace skinray::cli

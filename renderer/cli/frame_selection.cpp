#include "renderer/cli/frame_selection.h"

#include <cstdlib>
#include <limits>
#include <optional>
#include <string_view>
#include <utility>

#include "skinning/base/input_error.h"
#include "skinning/base/parse_integer.h"

namespace skinray::cli {

namespace {

// A whole non-negative decimal integer, or nullopt.
std::optional<int> parse_count(std::string_view text) {
  const std::optional<int64_t> value = parse_integer(text, 0, std::numeric_limits<int>::max());
  if (!value) return std::nullopt;
  return int(*value);
}

// "A<sep>B" (e.g. "0-11" with '-', "1/4" with '/'): two whole non-negative numbers, or nullopt.
std::optional<std::pair<int, int>> parse_pair(std::string_view text, char separator) {
  const std::size_t at = text.find(separator);
  if (at == std::string_view::npos) return std::nullopt;
  const std::optional<int> a = parse_count(text.substr(0, at));
  const std::optional<int> b = parse_count(text.substr(at + 1));
  if (!a || !b) return std::nullopt;
  return std::pair(*a, *b);
}

std::string variable_list() {
  std::string text;
  for (std::size_t i = 0; i < kShardIndexVariables.size(); ++i)
    text += std::string(i ? " or " : "") + kShardIndexVariables[i];
  return text;
}

// --shard auto: "K/N" with K from the first index variable set; --shard-count alone is refused.
std::string shard_text(const FrameSelection& selection) {
  if (selection.shard != "auto") {
    if (selection.shard_count != 0)
      throw InputError("--shard-count " + std::to_string(selection.shard_count) +
                       ": only with --shard auto (--shard K/N names N itself)");
    return selection.shard;
  }
  if (selection.shard_count < 1)
    throw InputError(
        "--shard auto: needs --shard-count N, the number of shards (the job array's size; the "
        "array's own variables cannot give it when tasks are resubmitted)");
  for (const char* name : kShardIndexVariables) {
    const auto found = selection.environment.find(name);
    if (found == selection.environment.end() || found->second.empty()) continue;
    const std::optional<int> k = parse_count(found->second);
    if (!k)
      throw InputError("--shard auto: " + std::string(name) + "='" + found->second +
                       "' is not a shard index (a whole number >= 0)");
    if (*k >= selection.shard_count)
      throw InputError("--shard auto: " + std::string(name) + "=" + found->second +
                       " is not below --shard-count " + std::to_string(selection.shard_count) +
                       " (indices 0 .. " + std::to_string(selection.shard_count - 1) + ")");
    return std::to_string(*k) + "/" + std::to_string(selection.shard_count);
  }
  throw InputError("--shard auto: none of " + variable_list() +
                   " is set (run it as a task of a Slurm job array or a Kubernetes Indexed Job, "
                   "or give --shard K/N)");
}

}  // namespace

std::map<std::string, std::string> shard_index_environment() {
  std::map<std::string, std::string> environment;
  for (const char* name : kShardIndexVariables)
    if (const char* value = std::getenv(name)) environment[name] = value;
  return environment;
}

std::vector<int> select_frames(const FrameSelection& selection) {
  const int n = selection.frame_count;
  if (n < 1) throw InputError("--frames " + std::to_string(n) + ": need at least one frame");
  int first = 0, last = n - 1;
  if (!selection.range.empty()) {
    const std::string& text = selection.range;
    const auto range = parse_pair(text, '-');
    if (!range)
      throw InputError("--range '" + text + "': expected A-B, two frame numbers such as 0-11");
    const auto [a, b] = *range;
    if (a > b) throw InputError("--range " + text + ": the first frame is after the last");
    if (b >= n)
      throw InputError("--range " + text + ": frame " + std::to_string(b) +
                       " is past the last frame " + std::to_string(n - 1) + " (--frames " +
                       std::to_string(n) + ")");
    first = a, last = b;
  }
  int shard_index = 0, shard_count = 1;
  const std::string shard = shard_text(selection);
  if (!shard.empty()) {
    const std::string& text = shard;
    const auto pair = parse_pair(text, '/');
    if (!pair || pair->second < 1)
      throw InputError("--shard '" + text + "': expected K/N with N >= 1, such as 0/4");
    const auto [k, count] = *pair;
    if (k >= count)
      throw InputError("--shard " + text + ": K must be below N (shards 0/" +
                       std::to_string(count) + " .. " + std::to_string(count - 1) + "/" +
                       std::to_string(count) + ")");
    shard_index = k, shard_count = count;
  }
  std::vector<int> frames;
  for (int f = first; f <= last; ++f)
    if (f % shard_count == shard_index) frames.push_back(f);
  return frames;
}

}  // namespace skinray::cli

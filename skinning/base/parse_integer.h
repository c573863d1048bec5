// Whole numbers read from text (options, SPEC values, environment variables) without wrapping:
// std::from_chars into 64 bits, then compared with the range, so that "4294967297" is refused
// rather than read as 1.
#pragma once

#include <charconv>
#include <cstdint>
#include <optional>
#include <string_view>

namespace skinray {

// `text` as a decimal integer in [lo, hi]: an optional '-' and digits, nothing else (no space,
// no '+', no fraction). nullopt otherwise, also for values beyond 64 bits.
inline std::optional<int64_t> parse_integer(std::string_view text, int64_t lo, int64_t hi) {
  int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || stop != end || value < lo || value > hi)
    return std::nullopt;
  return value;
}

}  // namespace skinray

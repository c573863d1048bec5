// Generous time and memory bounds for inputs that used to take minutes or gigabytes (issue 3).
// Not a benchmark: the bounds are an order of magnitude above the expected cost.
#pragma once

#include <sys/resource.h>

#include <chrono>
#include <cstddef>

namespace skinray::testing {

inline constexpr double kBoundSeconds = 2.0;
inline constexpr std::size_t kBoundBytes = std::size_t(1) << 30;

// Peak resident memory of this process so far (Linux reports ru_maxrss in KiB).
inline std::size_t peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::size_t>(usage.ru_maxrss) * 1024;
}

// Seconds that `work` takes.
template <class Work>
double seconds_of(Work&& work) {
  const auto start = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace skinray::testing

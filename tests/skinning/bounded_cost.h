// Generous time and memory bounds for inputs that used to take minutes or gigabytes (issue 3).
// Not a benchmark: the bounds are an order of magnitude above the expected cost.
#pragma once

#include <sys/resource.h>

#include <cstddef>
#include <ctime>

namespace skinray::testing {

inline constexpr double kBoundSeconds = 2.0;
inline constexpr std::size_t kBoundBytes = std::size_t(1) << 30;

// Peak resident memory of this process so far (Linux reports ru_maxrss in KiB).
inline std::size_t peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::size_t>(usage.ru_maxrss) * 1024;
}

// This process's CPU seconds (every thread's, user and system).
inline double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// The CPU seconds that `work` takes, not the wall clock: a busy machine (CI runs beside other
// work) does not inflate them, so the bound says how much work was done.
template <class Work>
double seconds_of(Work&& work) {
  const double start = process_cpu_seconds();
  work();
  return process_cpu_seconds() - start;
}

}  // namespace skinray::testing

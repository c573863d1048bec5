// Runs a load in a forked child, so that a test can bound its time and peak memory (the
// child's own maximum resident size) and survive a crash (a stack overflow before the fix).
#pragma once

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <string>

#include "skinning/character.h"

namespace skinray::test {

// What a bounded load may take in its child: CPU seconds and peak resident megabytes (the
// sanitizer build is several times slower, and its shadow memory is resident too).
#ifdef __SANITIZE_ADDRESS__
inline constexpr double kBoundedLoadSeconds = 10.0;
inline constexpr long kBoundedLoadMegabytes = 2048;
#else
inline constexpr double kBoundedLoadSeconds = 2.0;
inline constexpr long kBoundedLoadMegabytes = 1024;
#endif

struct ChildRun {
  int exit_code = -1;   // 0: body returned, 2: InputError, 3: another exception; -1: killed
  int signal = 0;       // the signal that killed it, if one did
  std::string message;  // the exception's message
  // The child's CPU seconds (user + system), not the wall clock: a busy machine (CI runs beside
  // other work) does not inflate them, so the bound says how much work the load did.
  double seconds = 0.0;
  long max_rss_mb = 0;  // peak resident memory of the child
};

// The child's address space is capped at `max_memory_mb` (not under AddressSanitizer): the
// cases that took gigabytes before the fix then fail quickly (bad_alloc) instead of swapping.
inline ChildRun run_in_child(const std::function<void()>& body, long max_memory_mb = 4096) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
#ifndef __SANITIZE_ADDRESS__  // AddressSanitizer's shadow memory is terabytes of address space
    const rlim_t cap = static_cast<rlim_t>(max_memory_mb) << 20;
    const rlimit limit{cap, cap};
    ::setrlimit(RLIMIT_AS, &limit);
#else
    (void)max_memory_mb;
#endif
    int code = 0;
    std::string message;
    try {
      body();
    } catch (const InputError& e) {
      code = 2, message = e.what();
    } catch (const std::exception& e) {
      code = 3, message = e.what();
    }
    for (std::size_t done = 0; done < message.size();) {
      const ssize_t n = ::write(fds[1], message.data() + done, message.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    ::_exit(code);
  }
  ::close(fds[1]);
  ChildRun run;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) > 0;) run.message.append(buffer, n);
  ::close(fds[0]);
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
  run.seconds = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  run.max_rss_mb = usage.ru_maxrss / 1024;
  if (WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) run.signal = WTERMSIG(status);
  return run;
}

}  // namespace skinray::test

#include "renderer/cli/signal_cleanup.h"

#include <pthread.h>
#include <unistd.h>

#include <csignal>
#include <thread>

#include "scenes/atomic_file.h"

namespace skinray::cli {

void clean_up_on_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  for (int number : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&signals, number);
  if (::pthread_sigmask(SIG_BLOCK, &signals, nullptr) != 0) return;
  std::thread([signals] {
    int number = 0;
    if (::sigwait(&signals, &number) != 0) return;
    remove_own_temporaries();
    // The default action of the same signal ends the process, as if nothing had caught it.
    std::signal(number, SIG_DFL);
    sigset_t one;
    sigemptyset(&one);
    sigaddset(&one, number);
    ::pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
    ::raise(number);
    ::_exit(128 + number);  // not reached
  }).detach();
}

}  // namespace skinray::cli

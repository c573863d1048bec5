#include "renderer/cli/signal_cleanup.h"

#include <pthread.h>
#include <unistd.h>

#include <csignal>
#include <system_error>
#include <thread>

#include "scenes/atomic_file.h"

namespace skinray::cli {

namespace {

// The thread that takes the signals: removes the temporaries, then ends the process by the same
// signal's default action, as if nothing had caught it.
void take_signals(sigset_t signals) {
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
}

}  // namespace

void clean_up_on_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  for (int number : {SIGINT, SIGTERM, SIGHUP}) {
    // One ignored when we started (nohup, a script's `&`) stays ignored: not taken.
    struct sigaction action {};
    if (::sigaction(number, nullptr, &action) == 0 && action.sa_handler != SIG_IGN)
      sigaddset(&signals, number);
  }
  if (::pthread_sigmask(SIG_BLOCK, &signals, nullptr) != 0) return;
  try {
    std::thread(take_signals, signals).detach();
  } catch (const std::system_error&) {
    ::pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);  // no thread: the defaults, as before
  }
}

}  // namespace skinray::cli

#include "run_signals.h"

#include <signal.h>
#include <unistd.h>

#include <cstring>
#include <initializer_list>

namespace myoface::run {
namespace {

volatile std::sig_atomic_t* g_stop = nullptr;
void (*g_emergency_flush)() = nullptr;

extern "C" void OnStopSignal(int sig) {
  if (g_stop == nullptr) return;
  if (*g_stop != 0) {
    // The second stop signal: the run is stuck somewhere the first could not reach.
    static const char kMessage[] =
        "myoface: second signal: writing what the files have buffered, exiting now\n";
    const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    (void)ignored;
    if (g_emergency_flush != nullptr) g_emergency_flush();
    ::_exit(ExitStatusForSignal(sig));
  }
  *g_stop = sig;
}

}  // namespace

void InstallRunSignals(volatile std::sig_atomic_t* stop) {
  g_stop = stop;
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking calls return EINTR
  sa.sa_handler = OnStopSignal;
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGALRM}) sigaction(sig, &sa, nullptr);
  sa.sa_handler = SIG_IGN;
  for (int sig : {SIGUSR1, SIGUSR2, SIGPIPE}) sigaction(sig, &sa, nullptr);
}

void SetEmergencyFlush(void (*flush)()) { g_emergency_flush = flush; }

}  // namespace myoface::run

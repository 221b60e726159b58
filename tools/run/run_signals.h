#pragma once
// The signals of `myoface run`, installed before anything slow happens (config, rig, the
// landmark model's seconds of loading), so a signal at any moment ends the run cleanly:
//   SIGINT, SIGTERM, SIGHUP, SIGALRM  stop: the frame in hand is finished, outputs are
//                                     flushed and closed whole, exit 128 + signal
//                                     (130, 143, 129, 142).
//   a second one of those             a best-effort flush of the record files' buffers
//                                     (SetEmergencyFlush), then exit 128 + signal at
//                                     once (_exit from the handler: for a run stuck
//                                     where the first cannot reach it).
//   SIGUSR1, SIGUSR2                  ignored (their default action would kill the run
//                                     and lose the files' buffers).
//   SIGPIPE                           ignored (a --record FIFO whose reader left fails
//                                     its writes instead).
// The handlers are installed without SA_RESTART: a blocking call of the thread the handler
// runs on (an open of a FIFO output with no reader) returns EINTR, and the run sees the
// stop flag. A read of the input (stdin, a FIFO) needs no EINTR: it waits in poll() and
// looks at the stop flag between waits (FrameSource::WatchStopFlag, RequestStop), on
// whichever thread it runs.
#include <csignal>

namespace myoface::run {

/// Installs the handlers above; `stop` becomes the signal number of the first one.
void InstallRunSignals(volatile std::sig_atomic_t* stop);

/// What the second stop signal runs before it exits: a best-effort flush of the outputs'
/// buffers. Must be async-signal-safe (sinks::RecordFile::EmergencyFlushAll is). Null =
/// nothing.
void SetEmergencyFlush(void (*flush)());

/// The exit status for a run stopped by signal `sig` (128 + sig).
inline int ExitStatusForSignal(int sig) { return 128 + sig; }

}  // namespace myoface::run

#pragma once
// SendStats and SendErrorLog: what a UDP destination counts, and the rate limit on what
// it prints. A board streams for weeks; a receiver that is off must cost a counter and an
// occasional log line, never a stall or a flood of messages.
#include <cstdint>

namespace myoface::sinks {

/// Kinds of send failure, counted separately.
enum class SendErrorKind : uint8_t {
  kRefused = 0,      ///< ECONNREFUSED: nothing listens on the port (ICMP port unreachable).
  kNetUnreachable,   ///< ENETUNREACH: no route to the network.
  kHostUnreachable,  ///< EHOSTUNREACH: the host does not answer (ICMP host unreachable).
  kBufferFull,       ///< EAGAIN / EWOULDBLOCK / ENOBUFS: socket or device queue full; dropped.
  kTooLong,          ///< EMSGSIZE: datagram larger than the path allows.
  kOther,            ///< Anything else (EACCES, EINVAL, ...), errno kept in last_errno.
};
constexpr int kNumSendErrorKinds = 6;

/// Short fixed name: "refused", "network unreachable", ...
const char* SendErrorKindName(SendErrorKind kind);
/// Maps an errno from send()/sendto()/connect() to its kind.
SendErrorKind ClassifySendErrno(int err);

/// Counters of one destination.
struct SendStats {
  uint64_t datagrams_sent = 0;
  uint64_t bytes_sent = 0;
  uint64_t errors[kNumSendErrorKinds] = {};
  int last_errno = 0;
  /// Sum of all error counters.
  uint64_t total_errors() const {
    uint64_t t = 0;
    for (uint64_t e : errors) t += e;
    return t;
  }
  uint64_t count(SendErrorKind k) const { return errors[static_cast<int>(k)]; }
};

/// Where log lines go: called with one NUL-terminated line (no newline).
using LogFn = void (*)(void* ctx, const char* line);
/// Default LogFn: writes the line and a newline to stderr.
void LogToStderr(void* ctx, const char* line);
/// Monotonic clock in seconds (injectable for tests).
using ClockFn = double (*)();
/// CLOCK_MONOTONIC in seconds.
double MonotonicSeconds();

/// Logs send errors at most once per `interval_s` per kind, each line saying how many
/// errors of that kind happened since the last line. Allocation-free.
class SendErrorLog {
 public:
  /// `log` null: silent (errors are still counted by the sender).
  explicit SendErrorLog(LogFn log = LogToStderr, void* ctx = nullptr, double interval_s = 5.0,
                        ClockFn clock = MonotonicSeconds);
  /// Records one error on `destination`; may emit one line.
  void Report(const char* destination, SendErrorKind kind, int err);
  /// Lines written so far.
  uint64_t lines() const { return lines_; }

 private:
  LogFn log_;
  void* ctx_;
  double interval_s_;
  ClockFn clock_;
  double last_logged_[kNumSendErrorKinds];
  uint64_t unlogged_[kNumSendErrorKinds] = {};
  uint64_t lines_ = 0;
};

}  // namespace myoface::sinks

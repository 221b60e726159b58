#include "myoface/platform/sinks/send_stats.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace myoface::sinks {

const char* SendErrorKindName(SendErrorKind kind) {
  switch (kind) {
    case SendErrorKind::kRefused:
      return "refused";
    case SendErrorKind::kNetUnreachable:
      return "network unreachable";
    case SendErrorKind::kHostUnreachable:
      return "host unreachable";
    case SendErrorKind::kBufferFull:
      return "buffer full";
    case SendErrorKind::kTooLong:
      return "too long";
    case SendErrorKind::kOther:
      return "other";
  }
  return "unknown";
}

SendErrorKind ClassifySendErrno(int err) {
  switch (err) {
    case ECONNREFUSED:
      return SendErrorKind::kRefused;
    case ENETUNREACH:
      return SendErrorKind::kNetUnreachable;
    case EHOSTUNREACH:
    case EHOSTDOWN:
      return SendErrorKind::kHostUnreachable;
    case EAGAIN:
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK:
#endif
    case ENOBUFS:
      return SendErrorKind::kBufferFull;
    case EMSGSIZE:
      return SendErrorKind::kTooLong;
    default:
      return SendErrorKind::kOther;
  }
}

void LogToStderr(void*, const char* line) {
  // stderr is unbuffered: fputs does not allocate a stream buffer.
  std::fputs(line, stderr);
  std::fputc('\n', stderr);
}

double MonotonicSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

SendErrorLog::SendErrorLog(LogFn log, void* ctx, double interval_s, ClockFn clock)
    : log_(log),
      ctx_(ctx),
      interval_s_(interval_s),
      clock_(clock != nullptr ? clock : MonotonicSeconds) {
  for (double& t : last_logged_) t = -1e300;
}

void SendErrorLog::Report(const char* destination, SendErrorKind kind, int err) {
  const int k = static_cast<int>(kind);
  ++unlogged_[k];
  const double now = clock_();
  if (now - last_logged_[k] < interval_s_) return;
  last_logged_[k] = now;
  if (log_ != nullptr) {
    char line[400];
    std::snprintf(line, sizeof line,
                  "udp %s: send failed: %s (%s), %llu time(s) since the last report", destination,
                  SendErrorKindName(kind), std::strerror(err),
                  static_cast<unsigned long long>(unlogged_[k]));
    log_(ctx_, line);
    ++lines_;
  }
  unlogged_[k] = 0;
}

}  // namespace myoface::sinks

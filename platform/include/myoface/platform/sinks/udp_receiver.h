#pragma once
// UdpReceiver: a bound UDP socket that waits for one datagram at a time with a timeout
// (poll), for `myoface receive` and the tests. Datagrams larger than the caller's buffer
// are reported as truncated (MSG_TRUNC), not silently cut.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"

namespace myoface::sinks {

/// Outcome of one UdpReceiver::Receive.
enum class ReceiveResult : uint8_t {
  kDatagram,     ///< A datagram was stored.
  kTimeout,      ///< Nothing arrived in time.
  kTruncated,    ///< A datagram larger than the buffer arrived (and was dropped).
  kInterrupted,  ///< A signal interrupted the wait.
  kError,        ///< The socket failed (errno in last_errno()).
};

/// A bound UDP socket.
class UdpReceiver {
 public:
  UdpReceiver() = default;
  ~UdpReceiver();
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;

  /// Binds to `address` (numeric IPv4/IPv6 or a host name; "127.0.0.1" by default in the
  /// CLI) and `port` (0: an ephemeral port, see port()).
  Status Bind(const char* address, uint16_t port);
  /// Waits up to timeout_ms (< 0: forever) for one datagram into buf.
  ReceiveResult Receive(uint8_t* buf, std::size_t capacity, std::size_t* size, int timeout_ms);
  void Close();

  /// The bound port (useful after binding port 0).
  uint16_t port() const { return port_; }
  int last_errno() const { return last_errno_; }

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
  int last_errno_ = 0;
};

}  // namespace myoface::sinks

#pragma once
// UdpSender: one non-blocking UDP destination. Resolves HOST:PORT once at Open (IPv4 or
// IPv6, getaddrinfo may allocate: init phase), then Send never blocks, never allocates,
// and never fails the caller: errors are classified, counted in SendStats and logged
// through a rate-limited SendErrorLog.
//
// The socket is connect()ed when the kernel has a route, so ICMP "port unreachable"
// from a closed port comes back as ECONNREFUSED on a later send and gets counted; with
// no route (ENETUNREACH at connect) it stays unconnected and every sendto() is counted
// as unreachable until a route appears.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"
#include "myoface/platform/sinks/send_stats.h"

namespace myoface::sinks {

/// Bytes of a "host:port" destination string, including the NUL.
constexpr int kMaxDestinationBytes = 280;

/// Splits "host:port", "[v6addr]:port" into host and port. Fails with a message naming
/// the text on a missing/zero/out-of-range port or an over-long host.
Status ParseHostPort(const char* text, char* host, std::size_t host_capacity, uint16_t* port);

/// A UDP destination.
class UdpSender {
 public:
  UdpSender() = default;
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;

  /// Resolves `destination` ("host:port") and opens the socket. `log` may be null.
  Status Open(const char* destination, SendErrorLog* log);
  /// Sends one datagram; false when the kernel refused it (counted, logged).
  bool Send(const uint8_t* data, std::size_t size);
  /// Closes the socket (also done by the destructor).
  void Close();

  bool is_open() const { return fd_ >= 0; }
  /// True when the socket is connected (a route existed at Open or since).
  bool connected() const { return connected_; }
  const SendStats& stats() const { return stats_; }
  /// The destination as given to Open.
  const char* destination() const { return destination_; }

 private:
  void CountError(int err);

  int fd_ = -1;
  bool connected_ = false;
  alignas(8) unsigned char addr_[128] = {};  ///< sockaddr_storage bytes (kept std-only here).
  unsigned addr_len_ = 0;
  char destination_[kMaxDestinationBytes] = {};
  SendStats stats_;
  SendErrorLog* log_ = nullptr;
};

}  // namespace myoface::sinks

// POSIX UDP sender: non-blocking, connected when routable, errors counted.
#include "myoface/platform/sinks/udp_sender.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace myoface::sinks {

static_assert(sizeof(sockaddr_storage) <= 128, "UdpSender::addr_ too small");

Status ParseHostPort(const char* text, char* host, std::size_t host_capacity, uint16_t* port) {
  if (text == nullptr || text[0] == '\0') {
    return Status::Error(StatusCode::kInvalidArgument, "empty destination, expected HOST:PORT");
  }
  const char* host_begin = text;
  const char* host_end = nullptr;
  const char* port_text = nullptr;
  if (text[0] == '[') {  // [v6]:port
    const char* close = std::strchr(text, ']');
    if (close == nullptr || close[1] != ':') {
      return Status::Error(StatusCode::kInvalidArgument, "destination \"%s\": expected [IPv6]:PORT",
                           text);
    }
    host_begin = text + 1;
    host_end = close;
    port_text = close + 2;
  } else {
    const char* colon = std::strrchr(text, ':');
    if (colon == nullptr) {
      return Status::Error(StatusCode::kInvalidArgument, "destination \"%s\" has no :PORT", text);
    }
    if (std::strchr(text, ':') != colon) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "destination \"%s\": write IPv6 addresses in brackets, [addr]:PORT",
                           text);
    }
    host_end = colon;
    port_text = colon + 1;
  }
  const std::size_t host_len = static_cast<std::size_t>(host_end - host_begin);
  if (host_len == 0)
    return Status::Error(StatusCode::kInvalidArgument, "destination \"%s\" has no host", text);
  if (host_len + 1 > host_capacity) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "destination \"%s\": host longer than %zu bytes", text, host_capacity - 1);
  }
  char* end = nullptr;
  errno = 0;
  long p = std::strtol(port_text, &end, 10);
  if (port_text[0] == '\0' || end == nullptr || *end != '\0' || errno != 0 || p < 1 || p > 65535) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "destination \"%s\": port \"%s\" is not 1..65535", text, port_text);
  }
  std::memcpy(host, host_begin, host_len);
  host[host_len] = '\0';
  *port = static_cast<uint16_t>(p);
  return Status::Ok();
}

UdpSender::~UdpSender() { Close(); }

void UdpSender::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  connected_ = false;
}

Status UdpSender::Open(const char* destination, SendErrorLog* log) {
  Close();
  stats_ = SendStats{};
  log_ = log;
  char host[256];
  uint16_t port = 0;
  MYOFACE_RETURN_IF_ERROR(ParseHostPort(destination, host, sizeof host, &port));
  std::snprintf(destination_, sizeof destination_, "%s", destination);

  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_protocol = IPPROTO_UDP;
  hints.ai_flags = AI_ADDRCONFIG | AI_NUMERICSERV;
  char port_text[8];
  std::snprintf(port_text, sizeof port_text, "%u", static_cast<unsigned>(port));
  addrinfo* res = nullptr;
  int rc = getaddrinfo(host, port_text, &hints, &res);
  if (rc == EAI_ADDRFAMILY || rc == EAI_NONAME || rc == EAI_NODATA) {
    // AI_ADDRCONFIG hides e.g. IPv6 literals on hosts with only loopback IPv6; retry without.
    hints.ai_flags = AI_NUMERICSERV;
    rc = getaddrinfo(host, port_text, &hints, &res);
  }
  if (rc != 0 || res == nullptr) {
    return Status::Error(StatusCode::kNotFound, "udp %s: cannot resolve host \"%s\": %s",
                         destination, host, gai_strerror(rc));
  }
  // First address the kernel gives a socket for; the first one resolved is the preferred.
  Status st = Status::Error(StatusCode::kIoError, "udp %s: no usable address", destination);
  for (addrinfo* ai = res; ai != nullptr; ai = ai->ai_next) {
    int fd =
        ::socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, ai->ai_protocol);
    if (fd < 0) {
      st = Status::Error(StatusCode::kIoError, "udp %s: socket(): %s", destination,
                         std::strerror(errno));
      continue;
    }
    fd_ = fd;
    std::memcpy(addr_, ai->ai_addr, ai->ai_addrlen);
    addr_len_ = static_cast<unsigned>(ai->ai_addrlen);
    st = Status::Ok();
    break;
  }
  freeaddrinfo(res);
  if (!st.ok()) return st;
  // connect() on UDP sends nothing: it fixes the peer and asks the kernel for a route.
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(addr_), addr_len_) == 0) {
    connected_ = true;
  } else {
    const int err = errno;
    if (err != ENETUNREACH && err != EHOSTUNREACH && err != EADDRNOTAVAIL) {
      Close();
      return Status::Error(StatusCode::kIoError, "udp %s: connect(): %s", destination,
                           std::strerror(err));
    }
    // No route now: keep the socket, count every send as unreachable until there is one.
    CountError(err);
  }
  return Status::Ok();
}

void UdpSender::CountError(int err) {
  const SendErrorKind kind = ClassifySendErrno(err);
  ++stats_.errors[static_cast<int>(kind)];
  stats_.last_errno = err;
  if (log_ != nullptr) log_->Report(destination_, kind, err);
}

bool UdpSender::Send(const uint8_t* data, std::size_t size) {
  if (fd_ < 0) {
    CountError(EBADF);
    return false;
  }
  ssize_t n;
  if (connected_) {
    n = ::send(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL);
  } else {
    n = ::sendto(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL,
                 reinterpret_cast<const sockaddr*>(addr_), addr_len_);
    if (n >= 0 && ::connect(fd_, reinterpret_cast<const sockaddr*>(addr_), addr_len_) == 0) {
      connected_ = true;  // a route appeared: connect so refusals are reported again
    }
  }
  if (n < 0) {
    CountError(errno);
    return false;
  }
  ++stats_.datagrams_sent;
  stats_.bytes_sent += static_cast<uint64_t>(n);
  return true;
}

}  // namespace myoface::sinks

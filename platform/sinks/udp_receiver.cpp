#include "myoface/platform/sinks/udp_receiver.h"

#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace myoface::sinks {

UdpReceiver::~UdpReceiver() { Close(); }

void UdpReceiver::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status UdpReceiver::Bind(const char* address, uint16_t port) {
  Close();
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  char port_text[8];
  std::snprintf(port_text, sizeof port_text, "%u", static_cast<unsigned>(port));
  addrinfo* res = nullptr;
  int rc = getaddrinfo(address, port_text, &hints, &res);
  if (rc != 0 || res == nullptr) {
    return Status::Error(StatusCode::kNotFound, "bind address \"%s\": %s",
                         address ? address : "(any)", gai_strerror(rc));
  }
  int fd = ::socket(res->ai_family, res->ai_socktype | SOCK_CLOEXEC, res->ai_protocol);
  if (fd < 0) {
    freeaddrinfo(res);
    return Status::Error(StatusCode::kIoError, "socket(): %s", std::strerror(errno));
  }
  if (::bind(fd, res->ai_addr, res->ai_addrlen) != 0) {
    const int err = errno;
    ::close(fd);
    freeaddrinfo(res);
    return Status::Error(StatusCode::kIoError, "bind %s port %u: %s", address ? address : "(any)",
                         static_cast<unsigned>(port), std::strerror(err));
  }
  freeaddrinfo(res);
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  if (bound.ss_family == AF_INET) {
    port_ = ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  } else {
    port_ = ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port);
  }
  fd_ = fd;
  return Status::Ok();
}

ReceiveResult UdpReceiver::Receive(uint8_t* buf, std::size_t capacity, std::size_t* size,
                                   int timeout_ms) {
  *size = 0;
  if (fd_ < 0) {
    last_errno_ = EBADF;
    return ReceiveResult::kError;
  }
  pollfd p{fd_, POLLIN, 0};
  int rc = ::poll(&p, 1, timeout_ms);
  if (rc == 0) return ReceiveResult::kTimeout;
  if (rc < 0) {
    last_errno_ = errno;
    return errno == EINTR ? ReceiveResult::kInterrupted : ReceiveResult::kError;
  }
  ssize_t n = ::recv(fd_, buf, capacity, MSG_TRUNC | MSG_DONTWAIT);
  if (n < 0) {
    last_errno_ = errno;
    if (errno == EINTR) return ReceiveResult::kInterrupted;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return ReceiveResult::kTimeout;
    return ReceiveResult::kError;
  }
  if (static_cast<std::size_t>(n) > capacity) {
    *size = static_cast<std::size_t>(n);
    return ReceiveResult::kTruncated;
  }
  *size = static_cast<std::size_t>(n);
  return ReceiveResult::kDatagram;
}

}  // namespace myoface::sinks

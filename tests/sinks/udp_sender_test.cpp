// UDP destinations: loopback delivery (IPv4 and IPv6), closed port, a receiver that goes
// away mid-run, no route, rate-limited logging, and no allocation per send. Traffic only
// ever goes to loopback; the no-route case runs in a child inside its own empty network
// namespace, from which nothing can leave the machine.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "myoface/platform/sinks/udp_receiver.h"
#include "myoface/platform/sinks/udp_sender.h"
#include "myoface/platform/sinks/udp_stream_sink.h"
#include "sink_test_util.h"

namespace myoface::sinks {
namespace {

TEST(ParseHostPort, AcceptsHostsAndBracketedIpv6) {
  char host[64];
  uint16_t port = 0;
  ASSERT_TRUE(ParseHostPort("127.0.0.1:9000", host, sizeof host, &port).ok());
  EXPECT_STREQ(host, "127.0.0.1");
  EXPECT_EQ(port, 9000);
  ASSERT_TRUE(ParseHostPort("[::1]:39539", host, sizeof host, &port).ok());
  EXPECT_STREQ(host, "::1");
  EXPECT_EQ(port, 39539);
  ASSERT_TRUE(ParseHostPort("localhost:1", host, sizeof host, &port).ok());
  for (const char* bad : {"", "localhost", "host:", "host:0", "host:65536", "host:12x", ":9000",
                          "::1:9000", "[::1]9000", "[::1"}) {
    Status st = ParseHostPort(bad, host, sizeof host, &port);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << "\"" << bad << "\"";
  }
  EXPECT_FALSE(ParseHostPort("averyveryverylonghostname:1", host, 8, &port).ok());
}

TEST(UdpSender, DeliversOnIpv4AndIpv6Loopback) {
  for (const char* addr : {"127.0.0.1", "::1"}) {
    UdpReceiver rx;
    Status st = rx.Bind(addr, 0);
    if (!st.ok() && std::strcmp(addr, "::1") == 0)
      GTEST_SKIP() << "no IPv6 loopback: " << st.message();
    ASSERT_TRUE(st.ok()) << st.message();
    std::string dest =
        std::strchr(addr, ':') ? "[" + std::string(addr) + "]:" : std::string(addr) + ":";
    dest += std::to_string(rx.port());
    UdpSender tx;
    ASSERT_TRUE(tx.Open(dest.c_str(), nullptr).ok()) << dest;
    EXPECT_TRUE(tx.connected());
    const uint8_t msg[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    ASSERT_TRUE(tx.Send(msg, sizeof msg));
    uint8_t buf[64];
    size_t n = 0;
    ASSERT_EQ(rx.Receive(buf, sizeof buf, &n, 5000), ReceiveResult::kDatagram) << dest;
    ASSERT_EQ(n, 8u);
    EXPECT_EQ(std::memcmp(buf, msg, 8), 0);
    EXPECT_EQ(tx.stats().datagrams_sent, 1u);
    EXPECT_EQ(tx.stats().bytes_sent, 8u);
  }
}

TEST(UdpSender, ClosedPortIsCountedAsRefused) {
  const uint16_t port = test::FreeUdpPort();  // nothing listens there any more
  UdpSender tx;
  ASSERT_TRUE(tx.Open(("127.0.0.1:" + std::to_string(port)).c_str(), nullptr).ok());
  const uint8_t msg[4] = {0, 0, 0, 1};
  for (int i = 0; i < 20; ++i) tx.Send(msg, sizeof msg);
  // Loopback delivers the ICMP port-unreachable before the next send, which then fails.
  EXPECT_GE(tx.stats().count(SendErrorKind::kRefused), 5u);
  EXPECT_EQ(tx.stats().datagrams_sent + tx.stats().total_errors(), 20u);
  EXPECT_EQ(tx.stats().last_errno, ECONNREFUSED);
}

TEST(UdpSender, ReceiverVanishingMidRunIsCountedAndTheSinkKeepsGoing) {
  test::TestRig rig;
  auto rx = std::make_unique<UdpReceiver>();
  ASSERT_TRUE(rx->Bind("127.0.0.1", 0).ok());
  const std::string dest = "127.0.0.1:" + std::to_string(rx->port());
  UdpSinkConfig cfg;
  cfg.protocol = Protocol::kVmc;
  cfg.destination = dest.c_str();
  std::vector<std::string> logged;
  SendErrorLog log(
      [](void* ctx, const char* line) {
        static_cast<std::vector<std::string>*>(ctx)->push_back(line);
      },
      &logged, 1000.0);
  UdpStreamSink sink;
  ASSERT_TRUE(sink.Init(cfg, rig.names(), &log).ok());
  uint8_t buf[2048];
  for (int n = 0; n < 5; ++n) {
    FaceState s = test::MakeState(rig, n);
    ASSERT_TRUE(sink.Send({&s, nullptr, nullptr, 0}).ok());
    size_t size;
    ASSERT_EQ(rx->Receive(buf, sizeof buf, &size, 5000), ReceiveResult::kDatagram);
  }
  rx.reset();  // the receiver goes away
  for (int n = 5; n < 30; ++n) {
    FaceState s = test::MakeState(rig, n);
    ASSERT_TRUE(sink.Send({&s, nullptr, nullptr, 0}).ok()) << "network errors never fail the frame";
  }
  EXPECT_EQ(sink.frames(), 30u);
  EXPECT_EQ(sink.stats().datagrams_sent, 5u + (25u - sink.stats().total_errors()));
  EXPECT_GE(sink.stats().count(SendErrorKind::kRefused), 5u);
  ASSERT_EQ(logged.size(), 1u) << "one line per kind per interval";
  EXPECT_NE(logged[0].find("refused"), std::string::npos) << logged[0];
  EXPECT_NE(logged[0].find(dest), std::string::npos) << logged[0];
}

// What the child of UnroutableDestinationIsCountedNotFatal saw, sent back through a pipe
// (plain bytes: the child must not run gtest assertions, the parent judges).
struct NoRouteReport {
  int unshare_errno = 0;  ///< 0: the child entered a fresh network namespace.
  int probe_errno = 0;    ///< errno of a bare connect() to the destination there.
  bool open_ok = false;
  char open_message[160] = {};
  uint64_t frames = 0;         ///< Frames handed to the sink.
  uint64_t frames_failed = 0;  ///< Frames whose Send() returned an error (must stay 0).
  uint64_t datagrams = 0;      ///< Datagrams the sink tried to send.
  SendStats stats;
};

constexpr int kNoRouteFrames = 300;
// TEST-NET-3 (RFC 5737). IPv6 is left out: with no address at all in the namespace the
// kernel answers EADDRNOTAVAIL (no source address) before it looks for a route.
const char* const kNoRouteHost = "203.0.113.1";

int BareConnectErrno(const char* host) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return errno;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(9);
  ::inet_pton(AF_INET, host, &a.sin_addr);
  const int rc = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  const int err = rc == 0 ? 0 : errno;
  ::close(fd);
  return err;
}

// Runs in the forked child, inside its own network namespace: no interface but a down
// loopback, so no route to anything and no way for a packet to leave the machine.
void RunUnroutableChild(NoRouteReport* r) {
  if (::unshare(CLONE_NEWNET) != 0) {
    r->unshare_errno = errno;
    return;
  }
  r->probe_errno = BareConnectErrno(kNoRouteHost);
  if (r->probe_errno != ENETUNREACH) return;  // the parent reports it; nothing is sent
  test::TestRig rig;
  SendErrorLog log(nullptr);
  UdpSinkConfig cfg;
  cfg.protocol = Protocol::kVmc;
  const std::string dest = std::string(kNoRouteHost) + ":9";
  cfg.destination = dest.c_str();
  UdpStreamSink sink;
  const Status st = sink.Init(cfg, rig.names(), &log);
  r->open_ok = st.ok();
  // Truncation is fine (the text is only shown on failure); using the result keeps
  // GCC's -Wformat-truncation (an error under -Werror) quiet.
  if (std::snprintf(r->open_message, sizeof r->open_message, "%s", st.message()) < 0)
    r->open_message[0] = '\0';
  if (!st.ok()) return;
  for (int n = 0; n < kNoRouteFrames; ++n) {
    FaceState s = test::MakeState(rig, n);
    if (!sink.Send({&s, nullptr, nullptr, 0}).ok()) ++r->frames_failed;
    ++r->frames;
    r->datagrams += static_cast<uint64_t>(sink.last_batch().count);
  }
  r->stats = sink.stats();
}

TEST(UdpSender, UnroutableDestinationIsCountedNotFatal) {
  // A forked child enters a fresh network namespace (root or CAP_SYS_ADMIN: unshare -n),
  // which has no interface but a down loopback, so 203.0.113.1 has no route and nothing
  // can leave the machine; a VMC sink streams a few hundred frames there. The parent waits with a
  // deadline, so a send that blocked would fail this test instead of hanging it.
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0) << std::strerror(errno);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0) << std::strerror(errno);
  if (pid == 0) {
    ::close(fds[0]);
    static NoRouteReport report;
    RunUnroutableChild(&report);
    const char* p = reinterpret_cast<const char*>(&report);
    size_t left = sizeof report;
    while (left > 0) {
      const ssize_t n = ::write(fds[1], p, left);
      if (n <= 0) ::_exit(3);
      p += n;
      left -= static_cast<size_t>(n);
    }
    ::_exit(0);  // no atexit handlers, no gtest teardown in the child
  }
  ::close(fds[1]);
  NoRouteReport r;
  char* p = reinterpret_cast<char*>(&r);
  size_t got = 0;
  bool timed_out = false;
  while (got < sizeof r) {
    pollfd pfd{fds[0], POLLIN, 0};
    if (::poll(&pfd, 1, 120000) == 0) {
      timed_out = true;
      break;
    }
    const ssize_t n = ::read(fds[0], p + got, sizeof r - got);
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_FALSE(timed_out) << "the child did not finish in 120 s: a send blocked";
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  ASSERT_EQ(got, sizeof r);
  if (r.unshare_errno == EPERM) {
    GTEST_SKIP()
        << "unshare(CLONE_NEWNET) not permitted (needs root or CAP_SYS_ADMIN); not sending "
           "to a non-loopback address from the host's namespace";
  }
  ASSERT_EQ(r.unshare_errno, 0) << "unshare(CLONE_NEWNET): " << std::strerror(r.unshare_errno);
  ASSERT_EQ(r.probe_errno, ENETUNREACH) << "the new namespace should have no route to "
                                        << kNoRouteHost << ": " << std::strerror(r.probe_errno);
  ASSERT_TRUE(r.open_ok) << "no route is not an Open error: " << r.open_message;
  EXPECT_EQ(r.frames, static_cast<uint64_t>(kNoRouteFrames));
  EXPECT_EQ(r.frames_failed, 0u) << "network errors never fail the frame";
  EXPECT_GE(r.datagrams, r.frames);
  EXPECT_EQ(r.stats.datagrams_sent, 0u);
  EXPECT_EQ(r.stats.bytes_sent, 0u);
  // One for the connect() at Open, then one per datagram, all of them "network unreachable".
  EXPECT_EQ(r.stats.count(SendErrorKind::kNetUnreachable), r.datagrams + 1);
  EXPECT_EQ(r.stats.total_errors(), r.datagrams + 1);
  EXPECT_EQ(r.stats.last_errno, ENETUNREACH);
}

TEST(SendErrors, ErrnoClassification) {
  EXPECT_EQ(ClassifySendErrno(ECONNREFUSED), SendErrorKind::kRefused);
  EXPECT_EQ(ClassifySendErrno(ENETUNREACH), SendErrorKind::kNetUnreachable);
  EXPECT_EQ(ClassifySendErrno(EHOSTUNREACH), SendErrorKind::kHostUnreachable);
  EXPECT_EQ(ClassifySendErrno(EAGAIN), SendErrorKind::kBufferFull);
  EXPECT_EQ(ClassifySendErrno(ENOBUFS), SendErrorKind::kBufferFull);
  EXPECT_EQ(ClassifySendErrno(EMSGSIZE), SendErrorKind::kTooLong);
  EXPECT_EQ(ClassifySendErrno(EACCES), SendErrorKind::kOther);
}

double g_fake_now = 0;
double FakeClock() { return g_fake_now; }

TEST(SendErrors, LogIsRateLimitedPerKind) {
  std::vector<std::string> lines;
  SendErrorLog log(
      [](void* ctx, const char* l) { static_cast<std::vector<std::string>*>(ctx)->push_back(l); },
      &lines, 5.0, FakeClock);
  g_fake_now = 100.0;
  for (int i = 0; i < 100; ++i) log.Report("h:1", SendErrorKind::kRefused, ECONNREFUSED);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("1 time(s)"), std::string::npos) << lines[0];
  log.Report("h:1", SendErrorKind::kBufferFull, ENOBUFS);  // another kind: its own budget
  ASSERT_EQ(lines.size(), 2u);
  g_fake_now = 104.9;
  log.Report("h:1", SendErrorKind::kRefused, ECONNREFUSED);
  EXPECT_EQ(lines.size(), 2u);
  g_fake_now = 105.1;
  log.Report("h:1", SendErrorKind::kRefused, ECONNREFUSED);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[2].find("101 time(s)"), std::string::npos) << lines[2];  // 99 + 1 + 1
  EXPECT_EQ(log.lines(), 3u);
}

TEST(UdpSender, NeverBlocksWhenTheReceiverDoesNotRead) {
  UdpReceiver rx;  // bound, never read: its queue fills and the kernel drops the rest
  ASSERT_TRUE(rx.Bind("127.0.0.1", 0).ok());
  UdpSender tx;
  ASSERT_TRUE(tx.Open(("127.0.0.1:" + std::to_string(rx.port())).c_str(), nullptr).ok());
  static uint8_t msg[1400] = {};
  for (int i = 0; i < 5000; ++i) tx.Send(msg, sizeof msg);  // a blocking socket would hang here
  EXPECT_EQ(tx.stats().datagrams_sent + tx.stats().total_errors(), 5000u);
}

TEST(UdpSender, SendAllocatesNothing) {
  test::TestRig rig;
  UdpReceiver rx;
  ASSERT_TRUE(rx.Bind("127.0.0.1", 0).ok());
  const std::string dest = "127.0.0.1:" + std::to_string(rx.port());
  const uint16_t closed = test::FreeUdpPort();
  const std::string dead = "127.0.0.1:" + std::to_string(closed);
  SendErrorLog log(nullptr);
  for (Protocol p : {Protocol::kMyoface, Protocol::kVmc, Protocol::kOpenSeeFace}) {
    for (const std::string* d : {&dest, &dead}) {
      UdpSinkConfig cfg;
      cfg.protocol = p;
      cfg.destination = d->c_str();
      cfg.encoder.send_landmarks = true;
      UdpStreamSink sink;
      ASSERT_TRUE(sink.Init(cfg, rig.names(), &log).ok());
      FaceState s = test::MakeState(rig, 1);
      Landmarks lm = test::MakeLandmarks(1);
      ASSERT_TRUE(sink.Send({&s, &lm, nullptr, 0}).ok());  // warm-up (first-frame names)
      uint64_t allocations;
      {
        myoface::test::AllocCounter counter;
        for (int n = 0; n < 20; ++n) (void)sink.Send({&s, &lm, nullptr, 0});
        allocations = counter.count();
      }
      EXPECT_EQ(allocations, 0u) << ProtocolName(p) << " to " << *d;
    }
  }
}

TEST(UdpStreamSink, SeveralDestinationsInOneRun) {
  // One run feeding three receivers, one per protocol, with one shared log; a fourth
  // destination is a closed port and only costs its own counters.
  test::TestRig rig;
  UdpReceiver rx[3];
  UdpStreamSink sinks[4];
  const Protocol protocols[4] = {Protocol::kMyoface, Protocol::kVmc, Protocol::kOpenSeeFace,
                                 Protocol::kVmc};
  std::string dests[4];
  SendErrorLog log(nullptr);
  for (int i = 0; i < 4; ++i) {
    if (i < 3) {
      ASSERT_TRUE(rx[i].Bind("127.0.0.1", 0).ok());
      dests[i] = "127.0.0.1:" + std::to_string(rx[i].port());
    } else {
      dests[i] = "127.0.0.1:" + std::to_string(test::FreeUdpPort());
    }
    UdpSinkConfig cfg;
    cfg.protocol = protocols[i];
    cfg.destination = dests[i].c_str();
    ASSERT_TRUE(sinks[i].Init(cfg, rig.names(), &log).ok());
    EXPECT_STREQ(sinks[i].destination(), dests[i].c_str());
  }
  for (int n = 0; n < 5; ++n) {
    FaceState s = test::MakeState(rig, n);
    for (auto& sink : sinks) ASSERT_TRUE(sink.Send({&s, nullptr, nullptr, 0}).ok());
  }
  const size_t sizes[3] = {0, 808, 1785};  // myoface sizes vary (names on frame 0)
  uint8_t buf[2048];
  for (int i = 0; i < 3; ++i) {
    int got = 0;
    size_t n = 0;
    while (rx[i].Receive(buf, sizeof buf, &n, 200) == ReceiveResult::kDatagram) {
      ++got;
      if (sizes[i] != 0) {
        EXPECT_EQ(n, sizes[i]) << ProtocolName(protocols[i]);
      }
    }
    // myoface: 5 frames + 2 names datagrams; openseeface: frame 3 has no face (not valid,
    // not held) and OpenSeeFace sends nothing for it.
    EXPECT_EQ(got, i == 0 ? 5 + 2 : (i == 2 ? 4 : 5)) << ProtocolName(protocols[i]);
    EXPECT_EQ(sinks[i].stats().total_errors(), 0u);
  }
  EXPECT_GE(sinks[3].stats().count(SendErrorKind::kRefused), 1u);
}

TEST(UdpReceiver, ReportsOversizeDatagramsAsTruncated) {
  UdpReceiver rx;
  ASSERT_TRUE(rx.Bind("127.0.0.1", 0).ok());
  UdpSender tx;
  ASSERT_TRUE(tx.Open(("127.0.0.1:" + std::to_string(rx.port())).c_str(), nullptr).ok());
  uint8_t big[600] = {};
  ASSERT_TRUE(tx.Send(big, sizeof big));
  uint8_t buf[100];
  size_t n = 0;
  EXPECT_EQ(rx.Receive(buf, sizeof buf, &n, 5000), ReceiveResult::kTruncated);
  EXPECT_EQ(n, 600u);
  EXPECT_EQ(rx.Receive(buf, sizeof buf, &n, 10), ReceiveResult::kTimeout);
}

}  // namespace
}  // namespace myoface::sinks

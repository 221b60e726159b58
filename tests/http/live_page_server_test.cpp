// LivePageServer over real sockets on loopback: what it serves, what it refuses, that the
// frame thread's Publish() never allocates, and that a client that stops reading does not
// make the server hold more than one frame for it.
#include "myoface/platform/http/live_page_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"

namespace myoface::http {
namespace {

// A plain TCP client: the test's own, to send exactly the bytes a case needs.
class Client {
 public:
  explicit Client(int port) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    timeval tv{5, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    ok_ = connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0;
  }
  ~Client() {
    if (fd_ >= 0) close(fd_);
  }
  bool ok() const { return ok_; }
  void Send(const std::string& s) {
    ASSERT_EQ(write(fd_, s.data(), s.size()), static_cast<ssize_t>(s.size()));
  }
  // Reads until `until` appears, the peer closes, or 5 s pass.
  std::string Read(const std::string& until = "\r\n\r\n", std::size_t max = 1 << 22) {
    std::string got;
    char buf[65536];
    while (got.size() < max && got.find(until) == std::string::npos) {
      const ssize_t n = read(fd_, buf, sizeof(buf));
      if (n <= 0) break;
      got.append(buf, static_cast<std::size_t>(n));
    }
    return got;
  }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

std::string Get(int port, const std::string& path, const std::string& extra = "") {
  Client c(port);
  EXPECT_TRUE(c.ok());
  c.Send("GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n" + extra +
         "Connection: close\r\n\r\n");
  return c.Read("</html>");
}

std::string Upgrade(Client& c, int port, const std::string& path, const std::string& origin) {
  c.Send("GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
         "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
         "Sec-WebSocket-Protocol: myoface-live\r\n" +
         (origin.empty() ? "" : "Origin: " + origin + "\r\n") + "\r\n");
  return c.Read();
}

bool Switched(const std::string& reply) { return reply.rfind("HTTP/1.1 101", 0) == 0; }

class LivePageServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int i = 0; i < 4; ++i) names_[i] = kNames[i];
    for (int i = 0; i < 4; ++i) hi_[i] = 10.0f;
    rig_.num_vertices = 3;
    rig_.neutral_xyz = xyz_;
    rig_.num_triangles = 1;
    rig_.triangles = tri_;
    rig_.num_muscles = 4;
    rig_.muscle_names = names_;
    rig_.muscle_hi = hi_;
    opts_.port = 0;
    opts_.token = "test-token-1234";
    opts_.max_width = 64;
    opts_.max_height = 48;
    opts_.max_fps = 60;
    opts_.max_clients = 2;
    image_.assign(64 * 48, 128);
    for (int i = 0; i < 64 * 48; ++i) image_[i] = static_cast<uint8_t>(i * 7);
    view_.data = image_.data();
    view_.width = 64;
    view_.height = 48;
    view_.stride_bytes = 64;
  }
  std::string Token() const { return "?token=" + opts_.token; }

  static constexpr const char* kNames[4] = {"zygomaticus", "corrugator", "frontalis", "jaw"};
  const char* names_[4];
  float hi_[4];
  float xyz_[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  uint32_t tri_[3] = {0, 1, 2};
  LivePageRig rig_;
  LivePageOptions opts_;
  std::vector<uint8_t> image_;
  GrayView view_;
};

TEST_F(LivePageServerTest, ServesThePageWithItsTokenAndNothingElse) {
  LivePageServer server;
  ASSERT_TRUE(server.Start(opts_, rig_).ok());
  const int port = server.port();
  ASSERT_GT(port, 0);
  EXPECT_NE(server.url().find("token=test-token-1234"), std::string::npos);

  const std::string page = Get(port, "/" + Token());
  EXPECT_EQ(page.rfind("HTTP/1.1 200", 0), 0u) << page.substr(0, 200);
  EXPECT_NE(page.find("<title>myoface live</title>"), std::string::npos)
      << page.size() << " bytes: " << page.substr(0, 600);
  EXPECT_NE(page.find("content-security-policy"), std::string::npos);

  EXPECT_EQ(Get(port, "/").rfind("HTTP/1.1 403", 0), 0u);
  EXPECT_EQ(Get(port, "/?token=wrong-token-123").rfind("HTTP/1.1 403", 0), 0u);
  EXPECT_EQ(Get(port, "/../etc/passwd" + Token()).rfind("HTTP/1.1 200", 0), std::string::npos);
  EXPECT_EQ(Get(port, "/secret" + Token()).rfind("HTTP/1.1 404", 0), 0u);
  const std::string js = Get(port, "/app.js");
  EXPECT_EQ(js.rfind("HTTP/1.1 200", 0), 0u);
  EXPECT_NE(js.find("javascript"), std::string::npos);
}

TEST_F(LivePageServerTest, WebSocketNeedsPathTokenOwnOriginAndAFreeSlot) {
  LivePageServer server;
  ASSERT_TRUE(server.Start(opts_, rig_).ok());
  const int port = server.port();
  const std::string own = "http://127.0.0.1:" + std::to_string(port);
  {
    Client c(port);
    EXPECT_FALSE(Switched(Upgrade(c, port, "/ws", own)));  // no token
  }
  {
    Client c(port);
    EXPECT_FALSE(Switched(Upgrade(c, port, "/ws?token=nope-nope-nope", own)));
  }
  {
    Client c(port);
    EXPECT_FALSE(Switched(Upgrade(c, port, "/other" + Token(), own)));
  }
  {
    Client c(port);  // a page from elsewhere opening our socket in the user's browser
    EXPECT_FALSE(Switched(Upgrade(c, port, "/ws" + Token(), "http://evil.example")));
  }
  Client a(port), b(port), third(port);
  EXPECT_TRUE(Switched(Upgrade(a, port, "/ws" + Token(), own)));
  EXPECT_TRUE(Switched(Upgrade(b, port, "/ws" + Token(), "")));  // non-browser clients send none
  EXPECT_FALSE(Switched(Upgrade(third, port, "/ws" + Token(), own)));  // max_clients = 2
  EXPECT_GE(server.clients_refused(), 5u);
}

TEST_F(LivePageServerTest, RefusesARemoteAddressUnlessAskedAndChecksItsOptions) {
  LivePageServer server;
  LivePageOptions o = opts_;
  o.host = "0.0.0.0";
  Status st = server.Start(o, rig_);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("--http-allow-remote"), std::string::npos);
  o = opts_;
  o.max_fps = 0;
  EXPECT_FALSE(LivePageServer().Start(o, rig_).ok());
  o = opts_;
  o.token = "short";
  EXPECT_FALSE(LivePageServer().Start(o, rig_).ok());
  o = opts_;
  o.token = "has spaces in it";
  EXPECT_FALSE(LivePageServer().Start(o, rig_).ok());
}

TEST_F(LivePageServerTest, PublishNeverAllocatesAndIsRateCapped) {
  LivePageServer server;
  LivePageOptions o = opts_;
  o.max_fps = 5;
  ASSERT_TRUE(server.Start(o, rig_).ok());
  LiveSnapshot snap;
  snap.num_landmarks = 68;
  float deformed[9] = {0, 0, 1, 1, 0, 1, 0, 1, 1};
  uint64_t taken = 0;
  {
    test::AllocCounter counter;
    for (int i = 0; i < 200; ++i) {
      snap.frame = static_cast<uint64_t>(i);
      taken += server.Publish(snap, &view_, deformed) ? 1 : 0;
    }
    if (test::CountsMalloc()) {
      EXPECT_EQ(counter.count(), 0u);
    }
  }
  // 200 calls in far less than a second at 5 fps: the first is taken, almost all others not.
  EXPECT_GE(taken, 1u);
  EXPECT_LE(taken, 3u);
}

TEST_F(LivePageServerTest, ClientGetsMeshStateJpegAndVertices) {
  LivePageServer server;
  ASSERT_TRUE(server.Start(opts_, rig_).ok());
  const int port = server.port();
  Client c(port);
  ASSERT_TRUE(Switched(Upgrade(c, port, "/ws" + Token(), "")));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  LiveSnapshot snap;
  snap.frame = 42;
  snap.num_landmarks = 1;
  snap.landmarks_px[0] = 10;
  snap.landmarks_px[1] = 20;
  snap.contraction[1] = 5.0f;
  snap.fps = std::numeric_limits<float>::quiet_NaN();  // must not reach the wire as NaN
  float deformed[9] = {0, 0, 1, 1, 0, 1, 0, 1, 1};
  ASSERT_TRUE(server.Publish(snap, &view_, deformed));
  const std::string got = c.Read("\xff\xd9", 1 << 20);  // up to the JPEG's end marker
  EXPECT_NE(got.find("\"type\":\"state\""), std::string::npos);
  EXPECT_NE(got.find("\"frame\":42"), std::string::npos);
  EXPECT_NE(got.find("[\"corrugator\",5.000,10.000]"), std::string::npos);  // strongest first
  EXPECT_EQ(got.find("nan"), std::string::npos);
  EXPECT_NE(got.find("\xff\xd8\xff"), std::string::npos);  // a JPEG's start
}

TEST_F(LivePageServerTest, AClientThatStopsReadingDoesNotGrowMemory) {
#if defined(__SANITIZE_ADDRESS__)
  // ASan's quarantine keeps freed blocks (libjpeg's per-encode memory) resident, so RSS
  // says nothing about what the server holds there.
  GTEST_SKIP() << "RSS is not a measure of live memory under AddressSanitizer";
#endif
  LivePageServer server;
  LivePageOptions o = opts_;
  o.max_width = 1280;
  o.max_height = 720;
  ASSERT_TRUE(server.Start(o, rig_).ok());
  const int port = server.port();
  Client stalled(port);
  const int small = 4096;  // a small receive buffer fills at once
  setsockopt(stalled.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
  ASSERT_TRUE(Switched(Upgrade(stalled, port, "/ws" + Token(), "")));
  std::vector<uint8_t> noise(1280 * 720);
  uint32_t x = 12345;
  for (auto& p : noise)
    p = static_cast<uint8_t>((x = x * 1664525u + 1013904223u) >> 24);  // JPEG-hostile
  GrayView big{noise.data(), 1280, 720, 1280};
  auto rss_kib = [] {
    long pages = 0, resident = 0;
    FILE* f = std::fopen("/proc/self/statm", "r");
    if (f) {
      if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
      std::fclose(f);
    }
    return resident * (sysconf(_SC_PAGESIZE) / 1024);
  };
  LiveSnapshot snap;
  // Warm up: every buffer touched once.
  for (int i = 0; i < 20; ++i) {
    snap.frame = static_cast<uint64_t>(i);
    server.Publish(snap, &big, nullptr);
    std::this_thread::sleep_for(std::chrono::milliseconds(17));
  }
  const long before = rss_kib();
  for (int i = 20; i < 320; ++i) {
    snap.frame = static_cast<uint64_t>(i);
    server.Publish(snap, &big, nullptr);
    std::this_thread::sleep_for(std::chrono::milliseconds(17));
  }
  const long after = rss_kib();
  // 300 frames of ~1 MB noise JPEGs queued for the stalled client would be ~300 MB; the
  // server holds at most the message in flight.
  EXPECT_LT(after - before, 8 * 1024) << "RSS grew from " << before << " to " << after << " KiB";
  EXPECT_GT(server.published(), 100u);
}

}  // namespace
}  // namespace myoface::http

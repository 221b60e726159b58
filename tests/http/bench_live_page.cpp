// What the live page costs the frame path: LivePageServer::Publish() of a 640x480 frame with
// no page client, and with three clients connected and reading (loopback WebSockets that
// discard what they get), side by side in one run. The page's rate cap is set to 60 fps
// so the service thread encodes and sends as often as it would at most.
//   build/tests/http/bench_live_page --benchmark_repetitions=5
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "myoface/platform/http/live_page_server.h"

namespace myoface::http {
namespace {

// A WebSocket client that upgrades and then reads and drops everything until stopped.
class DrainingClient {
 public:
  DrainingClient(int port, const std::string& token) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) return;
    const std::string req =
        "GET /ws?token=" + token + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
        "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
        "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: myoface-live\r\n\r\n";
    if (write(fd_, req.data(), req.size()) != static_cast<ssize_t>(req.size())) return;
    timeval tv{0, 200000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    reader_ = std::thread([this] {
      char buf[65536];
      while (!stop_.load()) {
        const ssize_t n = read(fd_, buf, sizeof(buf));
        if (n == 0) break;
        if (n > 0) bytes_ += static_cast<uint64_t>(n);
      }
    });
  }
  ~DrainingClient() {
    stop_.store(true);
    if (reader_.joinable()) reader_.join();
    if (fd_ >= 0) close(fd_);
  }
  uint64_t bytes() const { return bytes_.load(); }

 private:
  int fd_ = -1;
  std::thread reader_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> bytes_{0};
};

void BM_LivePageConsume(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  // A small rig: the cost under test is the image path, not the mesh.
  std::vector<float> xyz(3000 * 3, 1.0f);
  std::vector<uint32_t> tri(3 * 5000, 0);
  std::vector<const char*> names(29, "muscle");
  std::vector<float> hi(29, 10.0f);
  LivePageRig rig;
  rig.num_vertices = 3000;
  rig.neutral_xyz = xyz.data();
  rig.num_triangles = 5000;
  rig.triangles = tri.data();
  rig.num_muscles = 29;
  rig.muscle_names = names.data();
  rig.muscle_hi = hi.data();
  LivePageOptions opts;
  opts.port = 0;
  opts.token = "bench-token-1234";
  opts.max_fps = 60;
  opts.max_width = 640;
  opts.max_height = 480;
  LivePageServer server;
  if (!server.Start(opts, rig).ok()) {
    state.SkipWithError("the page server did not start");
    return;
  }
  std::vector<std::unique_ptr<DrainingClient>> peers;
  for (int i = 0; i < clients; ++i) {
    peers.push_back(std::make_unique<DrainingClient>(server.port(), opts.token));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::vector<uint8_t> pixels(640 * 480);
  for (std::size_t i = 0; i < pixels.size(); ++i)
    pixels[i] = static_cast<uint8_t>(i * 31 + (i >> 9));
  GrayView view{pixels.data(), 640, 480, 640};
  LiveSnapshot snap;
  snap.num_landmarks = 68;
  for (auto _ : state) {
    ++snap.frame;
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(server.Publish(snap, &view, xyz.data()));
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    // A 200 fps frame loop: the page takes at most every third or fourth frame (60 fps).
    std::this_thread::sleep_for(std::chrono::microseconds(5000));
  }
  uint64_t got = 0;
  for (auto& p : peers) got += p->bytes();
  state.counters["published"] = static_cast<double>(server.published());
  state.counters["client_MB"] = static_cast<double>(got) / 1e6;
  server.Stop();
}
// The time is Publish()'s own (the frame thread's cost), not the loop's sleep.
BENCHMARK(BM_LivePageConsume)
    ->Arg(0)
    ->Arg(3)
    ->Iterations(600)
    ->Unit(benchmark::kMicrosecond)
    ->UseManualTime();

}  // namespace
}  // namespace myoface::http

BENCHMARK_MAIN();

// The run loop with injected doubles: camera failures (stall, unplug, refuse to reopen),
// unwritable outputs, bad landmark frames, and the zero-allocation guarantee of a frame.
#include "run_loop.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <string>

#include <chrono>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "myoface/platform/http/live_page_server.h"
#include "run_test_fixtures.h"

namespace myoface::run {
namespace {

using test::Cue;
using test::ScriptedDetector;
using test::ScriptedSource;

/// A bound loopback UDP socket, so datagrams sent to it are accepted.
class UdpSink {
 public:
  UdpSink() {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    int big = 4 << 20;
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  }
  ~UdpSink() { close(fd_); }
  int port() const { return port_; }

 private:
  int fd_ = -1;
  int port_ = 0;
};

class RunLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(test::LoadDefaultRig(&rig_).ok());
    std::vector<float> c(static_cast<std::size_t>(rig_.rig()->num_muscles()), 0.0f);
    frames_.push_back(test::ProjectRig(*rig_.rig(), c, 1.5f, 320, 240));
    int happy = rig_.rig()->FindExpression("happiness");
    if (happy >= 0) {
      const float* e = rig_.rig()->expression_contractions(happy);
      std::vector<float> ch(e, e + rig_.rig()->num_muscles());
      frames_.push_back(test::ProjectRig(*rig_.rig(), ch, 1.5f, 320, 240));
    }
    opts_.quiet = true;
    opts_.retry_backoff_s = 0.01;
    opts_.smoothing = false;
  }
  std::unique_ptr<ScriptedDetector> Detector() {
    return std::make_unique<ScriptedDetector>(frames_);
  }
  std::vector<Cue> Frames(int n) {
    return std::vector<Cue>(static_cast<std::size_t>(n), Cue::kFrame);
  }

  rigc::LoadedRig rig_;
  std::vector<Landmarks> frames_;
  RunOptions opts_;
};

TEST_F(RunLoopTest, ProcessesEveryFrameAndEndsWithTheInput) {
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(Frames(20)), Detector()).ok());
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  EXPECT_EQ(loop.counters().frames, 20u);
  EXPECT_EQ(loop.counters().faces, 20u);
  EXPECT_EQ(loop.counters().solved, 20u);
  EXPECT_TRUE(loop.last_valid().valid);
}

// --realtime paces a file at its frame times: 16 frames at 30 fps (ScriptedSource's time
// stamps) span 15/30 s, so the run cannot end sooner (a lower bound, not a speed limit:
// a slow machine only makes it take longer; unpaced, these 16 frames take ~1 ms).
TEST_F(RunLoopTest, RealtimePacesFramesAtTheirTimeStamps) {
  RunOptions o = opts_;
  o.realtime = true;
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(o, *rig_.rig(), std::make_unique<ScriptedSource>(Frames(16)), Detector()).ok());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(loop.counters().frames, 16u);
  EXPECT_GE(took, 15.0 / 30.0 - 0.005);
}

TEST_F(RunLoopTest, StallsAndBadFramesAreNotFatal) {
  std::vector<Cue> script = Frames(3);
  for (int i = 0; i < 50; ++i) script.push_back(Cue::kRetry);
  script.push_back(Cue::kSkip);
  for (Cue c : Frames(3)) script.push_back(c);
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(script), Detector()).ok());
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  EXPECT_EQ(loop.counters().frames, 6u);
  EXPECT_EQ(loop.counters().skipped, 1u);
  EXPECT_EQ(loop.counters().source_retries, 0u);
}

TEST_F(RunLoopTest, RetriesWithBackOffWhenTheCameraDisappears) {
  std::vector<Cue> script = Frames(5);
  script.push_back(Cue::kLost);
  for (Cue c : Frames(5)) script.push_back(c);
  auto src = std::make_unique<ScriptedSource>(script);
  ScriptedSource* raw = src.get();
  auto det = Detector();
  ScriptedDetector* det_raw = det.get();
  opts_.on_source_loss = SourceLossPolicy::kRetry;
  opts_.retry_max = 5;
  RunLoop loop;
  ASSERT_TRUE(loop.Init(opts_, *rig_.rig(), std::move(src), std::move(det)).ok());
  raw->fail_opens_ = 2;  // the camera comes back on the third attempt
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  EXPECT_EQ(loop.counters().frames, 10u);
  EXPECT_EQ(loop.counters().source_retries, 3u);
  EXPECT_EQ(raw->opens_, 4);  // initial open + 3 attempts
  EXPECT_GE(det_raw->resets_, 1) << "tracking must restart after a reopen";
}

TEST_F(RunLoopTest, GivesUpAfterRetryMaxAndSaysWhy) {
  std::vector<Cue> script = Frames(2);
  script.push_back(Cue::kLost);
  auto src = std::make_unique<ScriptedSource>(script);
  ScriptedSource* raw = src.get();
  opts_.retry_max = 3;
  RunLoop loop;
  ASSERT_TRUE(loop.Init(opts_, *rig_.rig(), std::move(src), Detector()).ok());
  raw->fail_opens_ = 1000;
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kSourceLost);
  EXPECT_EQ(loop.counters().source_retries, 3u);
  EXPECT_NE(std::string(loop.end_status().message()).find("scripted camera"), std::string::npos)
      << loop.end_status().message();
}

TEST_F(RunLoopTest, StopPolicyStopsAtTheFirstLoss) {
  std::vector<Cue> script = Frames(2);
  script.push_back(Cue::kLost);
  for (Cue c : Frames(5)) script.push_back(c);
  opts_.on_source_loss = SourceLossPolicy::kStop;
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(script), Detector()).ok());
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kSourceLost);
  EXPECT_EQ(loop.counters().frames, 2u);
  EXPECT_EQ(loop.counters().source_retries, 0u);
}

TEST_F(RunLoopTest, SignalStopsTheLoop) {
  volatile std::sig_atomic_t stop = 1;
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(Frames(100)), Detector())
          .ok());
  EXPECT_EQ(loop.Run(&stop), RunEnd::kSignal);
  EXPECT_EQ(loop.counters().frames, 0u);
}

TEST_F(RunLoopTest, UnwritableOutputsAreReportedAndTheStreamGoesOn) {
  UdpSink receiver;
  opts_.udp.push_back({"127.0.0.1", receiver.port(), sinks::Protocol::kMyoface});
  opts_.record_csv = "/nonexistent-dir/record.csv";
  opts_.fap = "/nonexistent-dir/out.fap";
  opts_.preview_dir = "/proc/version";  // not a directory
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(Frames(10)), Detector()).ok());
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  EXPECT_EQ(loop.counters().frames, 10u);
  EXPECT_GE(loop.counters().file_errors, 3u);
  EXPECT_GE(loop.counters().packets, 10u);
  EXPECT_EQ(loop.counters().send_errors, 0u);
}

TEST_F(RunLoopTest, ClosedUdpPortIsCountedNeverFatal) {
  int port;
  {
    UdpSink gone;  // bound, then closed: nothing listens there any more
    port = gone.port();
  }
  opts_.udp.push_back({"127.0.0.1", port, sinks::Protocol::kOpenSeeFace});
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(Frames(30)), Detector()).ok());
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  EXPECT_EQ(loop.counters().frames, 30u);
  EXPECT_GE(loop.counters().send_errors, 1u);  // ICMP port unreachable comes back as ECONNREFUSED
}

TEST_F(RunLoopTest, NonFiniteLandmarksNeverReachTheOutputs) {
  Landmarks bad = frames_[0];
  for (int k = 0; k < 68; k += 3) bad.x_px[k] = std::nanf("");
  Landmarks inf = frames_[0];
  inf.y_px[10] = INFINITY;
  Landmarks none;
  none.count = 68;
  none.success = false;
  std::vector<Landmarks> seq = {frames_[0], bad, inf, none, frames_[0]};
  RunLoop loop;
  ASSERT_TRUE(loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(Frames(5)),
                        std::make_unique<ScriptedDetector>(seq))
                  .ok());
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  const FaceState& s = loop.state();
  EXPECT_TRUE(s.valid);
  for (int m = 0; m < s.num_muscles; ++m) EXPECT_TRUE(std::isfinite(s.contraction[m]));
  for (uint32_t v = 0; v < rig_.rig()->num_vertices() * 3; ++v)
    ASSERT_TRUE(std::isfinite(loop.deformed_xyz()[v])) << v;
  EXPECT_GE(loop.counters().invalid, 1u);
}

TEST_F(RunLoopTest, AFrameAllocatesNothing) {
  if (!test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  UdpSink receiver;
  opts_.udp.push_back({"127.0.0.1", receiver.port(), sinks::Protocol::kMyoface});
  opts_.udp.push_back({"127.0.0.1", receiver.port(), sinks::Protocol::kVmc});
  opts_.udp.push_back({"127.0.0.1", receiver.port(), sinks::Protocol::kOpenSeeFace});
  std::string dir = ::testing::TempDir();
  opts_.record_csv = dir + "/alloc_record.csv";
  opts_.record_landmarks = dir + "/alloc_landmarks.csv";
  opts_.fap = dir + "/alloc.fap";
  opts_.smoothing = true;
  opts_.max_frames = 50;
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(Frames(1000)), Detector())
          .ok());
  // The first frames may touch lazily initialised state (stdio, the kernel's socket
  // buffers); count over a steady stretch after them.
  ASSERT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);
  loop.set_max_frames(550);
  uint64_t allocations;
  {
    test::AllocCounter counter;
    EXPECT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);
    allocations = counter.count();
  }
  EXPECT_EQ(loop.counters().frames, 550u);
  EXPECT_EQ(allocations, 0u) << "heap allocations during 500 frames of the run loop";
}

TEST_F(RunLoopTest, AFrameAllocatesNothingWithTheLivePageServing) {
  if (!test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  if (!http::LivePageSupportBuiltIn()) GTEST_SKIP() << "built without the live page";
  opts_.http_listen = "127.0.0.1:0";
  opts_.http_fps = 60;  // the page takes a frame as often as it ever would
  opts_.max_frames = 50;
  RunLoop loop;
  ASSERT_TRUE(
      loop.Init(opts_, *rig_.rig(), std::make_unique<ScriptedSource>(Frames(1000)), Detector())
          .ok());
  ASSERT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);
  loop.set_max_frames(550);
  uint64_t allocations;
  {
    test::AllocCounter counter;  // this thread: the frame path; the page's thread is apart
    EXPECT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);
    allocations = counter.count();
  }
  EXPECT_EQ(loop.counters().frames, 550u);
  EXPECT_EQ(allocations, 0u) << "heap allocations during 500 frames with the page open";
}

}  // namespace
}  // namespace myoface::run

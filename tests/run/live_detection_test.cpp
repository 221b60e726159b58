// Live sources and the dlib detector's background detections (issue 17, section 1):
//   - Detect() with background_detection never runs a detection on the calling thread (it
//     allocates nothing there, where a HOG detection allocates ~163 blocks), yet the track
//     is refreshed by agreeing detections, restarted by a disagreeing one after a cut, and
//     a face that comes back where it was is found by the neighbourhood search;
//   - a test camera that ticks at 30 fps and drops what is not read in time, through the
//     pipelined run loop: detections off the tracking thread, nothing allocated per frame
//     on the tracking and emit threads;
//   - a Y4M through standard input at its own pace (a pipe that cannot be read twice).
// Timings are not asserted here (tests/bench/live_latency.cpp measures them).
// Skips without dlib, its model or the astronaut photo (python3-skimage).
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "run_loop.h"
#include "run_test_fixtures.h"
#include "test_camera.h"

namespace myoface::run {
namespace {

using platform::DlibDetectorOptions;
using platform::DlibLandmarkDetector;
using test::ClipFrame;
using test::PhotoAt;

class LiveDetection : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!platform::DlibSupportBuiltIn()) GTEST_SKIP() << "built without dlib";
    std::FILE* f = std::fopen(MYOFACE_DLIB_MODEL, "rb");
    if (!f) GTEST_SKIP() << "no dlib model at " << MYOFACE_DLIB_MODEL;
    std::fclose(f);
    if (test::AstronautGray().pixels.empty())
      GTEST_SKIP() << "astronaut.png (python3-skimage) absent";
  }

  static DlibDetectorOptions Options(bool background, int redetect_every) {
    DlibDetectorOptions o;
    o.model_path = MYOFACE_DLIB_MODEL;
    o.background_detection = background;
    o.redetect_every = redetect_every;
    return o;
  }

  // The photo panning slowly to the right: frame k at (40 + k, -16).
  static std::vector<ClipFrame> Pan(int n, float x0 = 40) {
    std::vector<ClipFrame> clip;
    for (int k = 0; k < n; ++k) clip.push_back(PhotoAt(x0 + static_cast<float>(k), -16));
    return clip;
  }

  // Runs `clip` through `d` frame by frame; with `wait`, each background search finishes
  // before the next frame (a search that takes under a frame: deterministic). Counts the
  // allocations of the calling thread after frame 0.
  static std::vector<Landmarks> Detect(DlibLandmarkDetector* d, const std::vector<ClipFrame>& clip,
                                       bool wait, uint64_t* allocations = nullptr) {
    std::vector<Landmarks> out(clip.size());
    uint64_t counted = 0;
    for (size_t k = 0; k < clip.size(); ++k) {
      const GrayView v = test::ViewOf(clip[k], k, static_cast<double>(k) / 30.0);
      const uint64_t before = test::AllocationsSoFar();
      if (k > 0) test::SetCountingThisThread(true);
      const Status st = d->Detect(v, &out[k]);
      if (k > 0) test::SetCountingThisThread(false);
      counted += test::AllocationsSoFar() - before;
      EXPECT_TRUE(st.ok()) << st.message();
      if (wait) d->WaitForSearch();
    }
    if (allocations) *allocations = counted;
    return out;
  }

  // From a --record CSV (column 3 = success): the frames without a face after the first
  // frame with one (-1 when no frame had a face). How many frames pass before the first
  // search comes back depends on the machine (seconds under emulation), what follows not.
  static int GapsAfterFirstFace(const std::string& csv) {
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);  // header
    int gaps = -1;
    while (std::getline(in, line)) {
      size_t c1 = line.find(',');
      size_t c2 = c1 == std::string::npos ? c1 : line.find(',', c1 + 1);
      if (c2 == std::string::npos) continue;
      const bool success = line.compare(c2 + 1, 1, "1") == 0;
      if (gaps < 0) {
        if (success) gaps = 0;
      } else if (!success) {
        ++gaps;
      }
    }
    return gaps;
  }

  // Mean distance of the 68 points of two results, px (inf when either has no face).
  static double MeanDistance(const Landmarks& a, const Landmarks& b) {
    if (!a.success || !b.success) return INFINITY;
    double sum = 0;
    for (int i = 0; i < 68; ++i) sum += std::hypot(a.x_px[i] - b.x_px[i], a.y_px[i] - b.y_px[i]);
    return sum / 68;
  }
};

TEST_F(LiveDetection, DetectNeverRunsADetectionOnTheCallingThreadYetAgreeingOnesRefreshTheTrack) {
  if (!test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  const std::vector<ClipFrame> clip = Pan(40);
  DlibLandmarkDetector live(Options(true, 10)), sync(Options(false, 10));
  ASSERT_TRUE(live.Init(640, 480).ok());
  ASSERT_TRUE(sync.Init(640, 480).ok());
  uint64_t live_allocs = 0, sync_allocs = 0;
  const std::vector<Landmarks> a = Detect(&live, clip, true, &live_allocs);
  const std::vector<Landmarks> b = Detect(&sync, clip, true, &sync_allocs);
  // The synchronous detector re-detects (frames 11, 22, 33) on this thread, and dlib's
  // HOG detector allocates: the counter sees it. The live one ran its searches elsewhere.
  EXPECT_GE(sync.stats().detections, 4u);
  EXPECT_GT(sync_allocs, 100u);
  EXPECT_EQ(live_allocs, 0u) << "a detection (or anything else) allocated on the tracking thread";
  const platform::DlibDetectorStats& s = live.stats();
  EXPECT_GE(s.searches, 4u) << "the first frame's, then at the ceiling of 10 frames";
  EXPECT_EQ(s.restarts, 1u) << "only the first detection starts a track";
  EXPECT_GE(s.refreshed, 3u) << "the later ones agree with the track";
  EXPECT_FALSE(a[0].success) << "frame 0 waits for its search: no face yet, not a guess";
  EXPECT_TRUE(std::isnan(a[0].x_px[0]));
  for (size_t k = 1; k < clip.size(); ++k) {
    ASSERT_TRUE(a[k].success) << "frame " << k;
    // Both track the same face; their boxes come from detections of different frames,
    // so the points differ a little, not by a face feature.
    EXPECT_LT(MeanDistance(a[k], b[k]), 3.0) << "frame " << k;
  }
}

TEST_F(LiveDetection, ACutRestartsTrackingFromTheNewBox) {
  // Frames 0-19 at x = 40.., then the face jumps 150 px to the right: the track cannot
  // follow and the neighbourhood search (two face widths around it) misses it.
  std::vector<ClipFrame> clip = Pan(20);
  const std::vector<ClipFrame> after = Pan(20, 210);
  clip.insert(clip.end(), after.begin(), after.end());
  DlibLandmarkDetector live(Options(true, 30)), sync(Options(false, 30));
  ASSERT_TRUE(live.Init(640, 480).ok());
  ASSERT_TRUE(sync.Init(640, 480).ok());
  const std::vector<Landmarks> a = Detect(&live, clip, true);
  const std::vector<Landmarks> b = Detect(&sync, clip, true);
  EXPECT_GE(live.stats().restarts, 2u) << "the first detection and the one after the cut";
  EXPECT_GE(live.stats().lost + live.stats().left_frame, 1u);
  // The frame of the cut has no face (the track is lost, the search just asked); the
  // next one restarts from the search's box.
  EXPECT_FALSE(a[20].success);
  for (size_t k = 22; k < clip.size(); ++k) {
    ASSERT_TRUE(a[k].success) << "frame " << k;
    EXPECT_LT(MeanDistance(a[k], b[k]), 3.0) << "frame " << k;
  }
}

TEST_F(LiveDetection, AFaceBackWhereItWasIsFoundNearTheLastOne) {
  // 10 frames of the face, 5 of background only, then the face again where it was.
  std::vector<ClipFrame> clip;
  for (int k = 0; k < 30; ++k) clip.push_back(PhotoAt(60, -16, k < 10 || k >= 15));
  DlibLandmarkDetector live(Options(true, 30));
  ASSERT_TRUE(live.Init(640, 480).ok());
  const std::vector<Landmarks> a = Detect(&live, clip, true);
  for (size_t k = 11; k < 15; ++k) {
    EXPECT_FALSE(a[k].success) << "frame " << k << ": no face, so none reported";
    EXPECT_TRUE(std::isnan(a[k].x_px[30])) << "frame " << k;
  }
  EXPECT_GE(live.stats().found_near, 1u)
      << "the face back at its place is found in the neighbourhood";
  for (size_t k = 17; k < clip.size(); ++k) EXPECT_TRUE(a[k].success) << "frame " << k;
}

// The pipelined run on a camera-like source: frames on a 30 fps clock, dropped when not
// read in time. The tracking and emit threads allocate nothing over 90 frames that include
// background detections and their reconciliation.
TEST_F(LiveDetection, TestCameraThroughThePipelinedRunAllocatesNothingPerFrame) {
  if (!test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  rigc::LoadedRig rig;
  ASSERT_TRUE(test::LoadDefaultRig(&rig).ok());
  const std::vector<ClipFrame> clip = Pan(120);
  auto camera = std::make_unique<test::TestCamera>(&clip, 30.0, 120);
  test::TestCamera* cam = camera.get();
  auto detector = std::make_unique<DlibLandmarkDetector>(Options(true, 10));
  DlibLandmarkDetector* det = detector.get();
  RunOptions o;
  o.quiet = true;
  o.threads = 2;
  o.max_width = 640;
  o.max_height = 480;
  o.record_csv = ::testing::TempDir() + "/live_camera_" + std::to_string(getpid()) + ".csv";
  o.max_frames = 10;  // warm-up: the first search, lazy stdio state
  RunLoop loop;
  ASSERT_TRUE(loop.Init(o, *rig.rig(), std::move(camera), std::move(detector)).ok());
  loop.set_drop_when_slow(true);
  ASSERT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);
  loop.set_max_frames(0);
  loop.set_thread_hook([](bool on) { test::SetCountingThisThread(on); });
  const uint64_t before = test::AllocationsSoFar();
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  const uint64_t allocations = test::AllocationsSoFar() - before;
  EXPECT_EQ(allocations, 0u);
  const RunCounters& c = loop.counters();
  // Frames the camera dropped (a slow machine, emulation) are not read: not asserted.
  EXPECT_EQ(c.frames + cam->dropped_frames(), 120u);
  // Her face is in every frame: once the first search came back, every emitted frame has
  // it (the first frames, waiting for that search, have none).
  std::FILE* devnull = std::fopen("/dev/null", "w");
  loop.PrintSummary(devnull);  // closes (flushes) the record
  std::fclose(devnull);
#if defined(MYOFACE_TEST_EMULATED)
  // Emulated, tracking is ~10x slower than the camera's clock: the camera drops most
  // frames, the panning face moves further between the frames read than the tracker
  // follows, and how many frames go without it until a search comes back depends on the
  // machine's load (0 to 4 measured under qemu-aarch64). Natively it is 0, asserted below.
  RecordProperty("gaps_after_first_face", GapsAfterFirstFace(test::ReadAll(o.record_csv)));
  // Emulated, an HOG search takes seconds, so whether even the first comes back within
  // the 4 s clip depends on the machine's load (under qemu-arm on a loaded machine none
  // did): only that searches were handed to the detector's thread is certain. What came
  // back is recorded; the native run below asserts it.
  EXPECT_GE(det->stats().searches, 1u);
  RecordProperty("searches_back", static_cast<int>(det->stats().detections));
  RecordProperty("reconciled", static_cast<int>(det->stats().refreshed + det->stats().restarts));
#else
  EXPECT_EQ(GapsAfterFirstFace(test::ReadAll(o.record_csv)), 0);
  EXPECT_GE(det->stats().detections, 2u) << "the first, then at the ceiling of 10 frames";
  EXPECT_GE(det->stats().refreshed + det->stats().restarts, 2u);
#endif
  RecordProperty("camera_dropped", static_cast<int>(cam->dropped_frames()));
  RecordProperty("latency_p99_us", static_cast<int>(loop.times().Quantile(kTotal, 0.99) * 1e6));
}

// `myoface run --input -` reads a pipe: a Y4M written at 30 fps by another thread, the
// real source and detector the run loop builds for it. Every frame is read once, and the
// detections run on the detector's thread (the summary says so).
TEST_F(LiveDetection, Y4mThroughStandardInputAtItsOwnPace) {
#if defined(MYOFACE_TEST_EMULATED)
  // A 30 fps writer against an emulated HOG search (seconds each): the clip ends before
  // the first background search does, so there is nothing to assert about detections.
  GTEST_SKIP() << "under an emulator the first background search outlasts the clip";
#endif
#if defined(__SANITIZE_ADDRESS__)
  // The same under ASan to a lesser degree: the tracker and the searches run several
  // times slower against a writer that keeps 30 fps, and whether a frame or two go by
  // without a face depends on that timing (seen: 0, 1 or 2 gaps run to run). Natively
  // the test asserts no gap at all.
  GTEST_SKIP()
      << "under AddressSanitizer the run's timing against a 30 fps writer is not the product's";
#endif
  rigc::LoadedRig rig;
  ASSERT_TRUE(test::LoadDefaultRig(&rig).ok());
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const int saved_stdin = dup(STDIN_FILENO);
  ASSERT_GE(saved_stdin, 0);
  ASSERT_EQ(dup2(fds[0], STDIN_FILENO), STDIN_FILENO);
  close(fds[0]);
  const int kFrames = 60;
  // The writer is a live producer: the header at once (the run's Init() reads it), the
  // frames at 30 fps from the moment the run starts (not a backlog piled up while the
  // model loads).
  std::atomic<bool> go{false};
  std::thread writer([fd = fds[1], &go] {
    const std::vector<ClipFrame> clip = Pan(kFrames);
    const char header[] = "YUV4MPEG2 W640 H480 F30:1 Ip A1:1 Cmono\n";
    bool ok = write(fd, header, sizeof header - 1) == static_cast<ssize_t>(sizeof header - 1);
    while (!go.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < kFrames && ok; ++k) {
      std::this_thread::sleep_until(start + std::chrono::microseconds(33333 * k));
      ok = write(fd, "FRAME\n", 6) == 6;
      for (size_t off = 0; ok && off < clip[static_cast<size_t>(k)].pixels.size();) {
        const ssize_t n = write(fd, clip[static_cast<size_t>(k)].pixels.data() + off,
                                clip[static_cast<size_t>(k)].pixels.size() - off);
        ok = n > 0;
        if (ok) off += static_cast<size_t>(n);
      }
    }
    close(fd);
  });
  RunOptions o;
  o.quiet = true;
  o.input = "-";
  o.record_csv = ::testing::TempDir() + "/live_stdin_" + std::to_string(getpid()) + ".csv";
  o.dlib_model = MYOFACE_DLIB_MODEL;
  o.threads = 2;
  o.max_width = 640;
  o.max_height = 480;
  RunLoop loop;
  const Status st = loop.Init(o, *rig.rig());
  EXPECT_TRUE(st.ok()) << st.message();
  go.store(true);
  if (st.ok()) {
    EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  }
  writer.join();
  dup2(saved_stdin, STDIN_FILENO);
  close(saved_stdin);
  ASSERT_TRUE(st.ok());
  const RunCounters& c = loop.counters();
  EXPECT_EQ(c.frames, static_cast<uint64_t>(kFrames)) << "a pipe is read once, every frame";
  EXPECT_GE(c.detections, 2u) << "the first and the one at the ceiling of 30 frames";
  char path[] = "/tmp/live_summary_XXXXXX";
  const int sfd = mkstemp(path);
  ASSERT_GE(sfd, 0);
  std::FILE* f = fdopen(sfd, "w+");
  loop.PrintSummary(f);
  std::fflush(f);
  std::fclose(f);
  const std::string summary = test::ReadAll(path);
  std::remove(path);
  EXPECT_NE(summary.find("all on the detector's thread"), std::string::npos) << summary;
  EXPECT_EQ(GapsAfterFirstFace(test::ReadAll(o.record_csv)), 0);
}

}  // namespace
}  // namespace myoface::run

// The detect-ahead stage of the pipelined run (--threads 2 on a file): the run's records
// are byte-identical to --threads 1 on a real clip with the real dlib detector while the
// scheduled detections come from the other thread; and the stage on its own never makes
// the tracker wait for a frame it will not deliver (passed, past the end, stopped).
// Skips without dlib, its model, ffmpeg or the astronaut photo (python3-skimage).
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "detect_ahead_stage.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "run_loop.h"
#include "run_test_fixtures.h"
#include "test_files.h"

namespace myoface::run {
namespace {

using test::ReadAll;

class DetectAhead : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!platform::DlibSupportBuiltIn() || !test::HaveFfmpeg() ||
        !test::FileExists(MYOFACE_DLIB_MODEL) || !test::FileExists(test::AstronautPath()))
      return;
    clip_ = new std::string(::testing::TempDir() + "/myoface_detect_ahead_" +
                            std::to_string(getpid()) + ".y4m");
    // 90 frames of 640x480 panning over the photo (as tools/bench.sh's clip, shorter).
    if (!test::Ffmpeg(std::string("-loop 1 -i ") + test::AstronautPath() +
                      " -frames:v 90 -vf \"scale=800:800,crop=640:480:'n*160/300':'40+n*0.2'\""
                      " -pix_fmt gray " +
                      *clip_)) {
      delete clip_;
      clip_ = nullptr;
    }
  }
  static void TearDownTestSuite() {
    if (clip_) std::remove(clip_->c_str());
    delete clip_;
    clip_ = nullptr;
  }
  void SetUp() override {
    if (!platform::DlibSupportBuiltIn()) GTEST_SKIP() << "built without dlib";
    if (!test::FileExists(MYOFACE_DLIB_MODEL))
      GTEST_SKIP() << "no dlib model at " << MYOFACE_DLIB_MODEL;
    if (!test::FileExists(test::AstronautPath()))
      GTEST_SKIP() << "astronaut.png (python3-skimage) absent";
    if (!test::HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not found at configure time";
    ASSERT_NE(clip_, nullptr) << "ffmpeg could not make the clip";
  }

  // A quiet run of `input` (the clip when empty) through the real dlib detector, frames
  // sized for the clip.
  static RunOptions ClipOptions(int threads, const std::string& input = "") {
    RunOptions o;
    o.quiet = true;
    o.input = input.empty() ? *clip_ : input;
    o.dlib_model = MYOFACE_DLIB_MODEL;
    o.threads = threads;
    o.max_width = 640;
    o.max_height = 480;
    return o;
  }

  // Runs the clip and returns the --record and --record-landmarks CSV texts.
  std::string RunClip(int threads, bool detect_ahead, int redetect_every, RunCounters* counters,
                      const std::string& input = "", long max_frames = 0) {
    rigc::LoadedRig rig;
    EXPECT_TRUE(test::LoadDefaultRig(&rig).ok());
    RunOptions o = ClipOptions(threads, input);
    o.detect_ahead = detect_ahead;
    o.redetect_every = redetect_every;
    o.max_frames = max_frames;
    const std::string base = ::testing::TempDir() + "/detect_ahead_" + std::to_string(getpid()) +
                             "_" + std::to_string(threads) + (detect_ahead ? "a" : "n");
    o.record_csv = base + ".csv";
    o.record_landmarks = base + "_lmk.csv";
    RunLoop loop;
    Status st = loop.Init(o, *rig.rig());
    EXPECT_TRUE(st.ok()) << st.message();
    if (!st.ok()) return "";
    EXPECT_EQ(loop.Run(nullptr), max_frames > 0 ? RunEnd::kMaxFrames : RunEnd::kInputEnded);
    *counters = loop.counters();
    std::FILE* devnull = std::fopen("/dev/null", "w");
    loop.PrintSummary(devnull);  // closes (flushes) the record files
    std::fclose(devnull);
    return ReadAll(o.record_csv) + ReadAll(o.record_landmarks);
  }

  static std::string* clip_;
};
std::string* DetectAhead::clip_ = nullptr;

TEST_F(DetectAhead, TwoThreadsWithDetectAheadGiveTheSameRecordsAsOne) {
  RunCounters c1, c2;
  const std::string one = RunClip(1, true, 30, &c1);
  const std::string two = RunClip(2, true, 30, &c2);
  EXPECT_EQ(c1.frames, 90u);
  EXPECT_EQ(c2.frames, 90u);
  EXPECT_EQ(c1.faces, 90u) << "her face is in every frame";
  // Frame 0, then every 31st (30 tracked since the last): 0, 31, 62.
  EXPECT_GE(c1.detections, 3u);
  EXPECT_EQ(c1.detections_ahead, 0u);
  EXPECT_EQ(c2.detections, c1.detections);
  // The tracker waits for a scheduled detection rather than repeating it, so every
  // scheduled one comes from the stage (only a lost track would detect in place).
  EXPECT_GE(c2.detections_ahead, 3u);
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one, two) << "records and landmarks must be byte-identical";
}

TEST_F(DetectAhead, OffAndFrequentRedetectionStillMatch) {
  RunCounters c1, c2, c3;
  // 40 frames (a detection every 5th: 0, 5, ..., 35) keep it short under emulation.
  const std::string one = RunClip(1, true, 4, &c1, "", 40);
  const std::string off = RunClip(2, false, 4, &c2, "", 40);
  const std::string ahead = RunClip(2, true, 4, &c3, "", 40);
  EXPECT_EQ(c1.frames, 40u);
  EXPECT_EQ(c2.detections_ahead, 0u) << "--detect-ahead off";
  EXPECT_GE(c3.detections_ahead, 40u / 5);
  EXPECT_EQ(one, off);
  EXPECT_EQ(one, ahead);
}

// With the detections on the stage's thread, the tracking and emit threads allocate
// nothing at all, detection frames included: dlib's HOG detector, the one per-frame
// allocator of a run (163 blocks per detection), now runs on the stage's thread only.
// (With --detect-ahead off the same window counts 325 allocations: two detections.)
TEST_F(DetectAhead, TrackingAndEmitThreadsAllocateNothingEvenOnDetectionFrames) {
  if (!test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  rigc::LoadedRig rig;
  ASSERT_TRUE(test::LoadDefaultRig(&rig).ok());
  RunOptions o = ClipOptions(2);
  const std::string base = ::testing::TempDir() + "/detect_ahead_alloc_" + std::to_string(getpid());
  o.record_csv = base + ".csv";
  o.max_frames = 5;  // warm-up: frame 0's detection, lazy stdio state
  RunLoop loop;
  ASSERT_TRUE(loop.Init(o, *rig.rig()).ok());
  ASSERT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);
  const uint64_t detections = loop.counters().detections;
  const uint64_t ahead = loop.counters().detections_ahead;
  loop.set_max_frames(90);
  loop.set_thread_hook([](bool on) { test::SetCountingThisThread(on); });
  const uint64_t before = test::AllocationsSoFar();
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);  // the limit is the clip's length
  const uint64_t allocations = test::AllocationsSoFar() - before;
  EXPECT_EQ(loop.counters().frames, 90u);
  // Frames 31 and 62 are scheduled detections; both came from the stage.
  EXPECT_GE(loop.counters().detections - detections, 2u);
  EXPECT_EQ(loop.counters().detections_ahead - ahead, loop.counters().detections - detections);
  EXPECT_EQ(allocations, 0u) << "heap allocations on the tracking and emit threads, frames 5-89";
}

// Still images with a corrupt file among them: the skipped file uses up a frame number, so
// the schedule (announced as "frame + remaining") moves by one after it; both readers skip
// the same file and the outputs still match.
TEST_F(DetectAhead, AnImageSequenceWithABadFileGivesTheSameRecords) {
  const std::string dir = test::ScratchDir("frames");
  ASSERT_TRUE(test::Ffmpeg("-i " + *clip_ + " -frames:v 24 " + dir + "/f%03d.png"));
  test::WriteText(dir + "/f010.png", "this is not a PNG file");
  RunCounters c1, c2;
  const std::string one = RunClip(1, true, 5, &c1, dir);
  const std::string two = RunClip(2, true, 5, &c2, dir);
  EXPECT_EQ(c1.frames, 23u);
  EXPECT_EQ(c1.skipped, 1u);
  EXPECT_EQ(c2.skipped, 1u);
  EXPECT_GE(c1.detections, 23u / 6);
  EXPECT_EQ(c2.detections, c1.detections);
  EXPECT_GE(c2.detections_ahead, 3u);
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one, two);
  std::printf("[ info ] %llu detections, %llu computed ahead\n",
              static_cast<unsigned long long>(c2.detections),
              static_cast<unsigned long long>(c2.detections_ahead));
}

// The stage alone: a detection asked for a frame it will never deliver returns at once.
TEST_F(DetectAhead, StageNeverMakesTheTrackerWaitForAFrameItWillNotDeliver) {
  platform::FrameSourceOptions fo;
  fo.max_width = 640;
  fo.max_height = 480;
  DetectAheadStage stage;
  ASSERT_TRUE(stage.Init(platform::MakeFrameSource(*clip_, fo), 640, 480, 640, 0.0).ok());
  // The tracker's own reader, for the frames it asks about.
  std::unique_ptr<FrameSource> mine = platform::MakeFrameSource(*clip_, fo);
  ASSERT_TRUE(mine->Open().ok());
  stage.Start(0);
  GrayView v;
  Status why;
  ASSERT_EQ(mine->Next(&v, &why), FrameResult::kFrame);
  platform::FaceDetection det;
  ASSERT_TRUE(stage.Take(v, &det)) << "frame 0 is the first target";
  EXPECT_EQ(det.frame, 0u);
  EXPECT_TRUE(det.found);
  EXPECT_EQ(det.digest, platform::FrameDigest(v));
  stage.Schedule(5);
  for (int i = 1; i <= 5; ++i) ASSERT_EQ(mine->Next(&v, &why), FrameResult::kFrame);
  ASSERT_TRUE(stage.Take(v, &det));
  EXPECT_EQ(det.frame, 5u);
  EXPECT_EQ(det.digest, platform::FrameDigest(v));
  // Frame 3 was passed: not coming.
  GrayView three = v;
  three.frame = 3;
  EXPECT_FALSE(stage.Take(three, &det));
  // Past the end of the 90-frame clip: the reader ends, the stage says no.
  stage.Schedule(500);
  GrayView beyond = v;
  beyond.frame = 500;
  EXPECT_FALSE(stage.Take(beyond, &det));
  EXPECT_TRUE(stage.end_status().ok()) << stage.end_status().message();
  EXPECT_EQ(stage.stats().frames_read, 90u);
  EXPECT_EQ(stage.stats().taken, 2u);
  stage.Stop();
  stage.Stop();  // twice is fine
  v.frame = 6;
  EXPECT_FALSE(stage.Take(v, &det)) << "stopped";
}

TEST_F(DetectAhead, StoppedStageSaysNoAndASourceThatCannotOpenIsAnError) {
  platform::FrameSourceOptions fo;
  DetectAheadStage missing;
  const Status st =
      missing.Init(platform::MakeFrameSource("/nonexistent/clip.y4m", fo), 640, 480, 640, 0.0);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("/nonexistent/clip.y4m"), std::string::npos)
      << st.message();
  DetectAheadStage stage;
  ASSERT_TRUE(stage.Init(platform::MakeFrameSource(*clip_, fo), 640, 480, 640, 0.0).ok());
  GrayView v;
  v.frame = 0;
  platform::FaceDetection det;
  EXPECT_FALSE(stage.Take(v, &det)) << "not started";
  stage.Start(0);
  stage.Stop();
  v.frame = 40;
  EXPECT_FALSE(stage.Take(v, &det)) << "stopped";
}

}  // namespace
}  // namespace myoface::run

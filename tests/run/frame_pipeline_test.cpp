// The installed frame pipeline on its own (myoface::pipeline, no tools/run code): built
// from a rig, a source, a detector and sinks of the test's own, as an embedding program
// builds it. Phases and their misuse, the frame contract (every frame reaches every sink
// in order, zero allocation per frame), the pipelined mode's equality with the
// single-threaded one, and a sink's requests (calibration, reset tracking).
#include "myoface/pipeline/frame_pipeline.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "run_test_fixtures.h"

namespace myoface::pipeline {
namespace {

using test::Cue;
using test::ScriptedDetector;
using test::ScriptedSource;

/// Keeps, for every frame it is given, the frame number and the first contraction; can
/// ask for a calibration or a tracking reset on a chosen frame.
class RecordingSink final : public FrameSink {
 public:
  const char* name() const override { return "recording"; }
  SinkKind kind() const override { return SinkKind::kView; }
  Status Consume(const StreamFrame& f) override {
    if (count_ < kCap) {
      frame_[count_] = f.landmarks ? f.landmarks->frame : ~0ull;
      c0_[count_] = f.state->contraction[0];
      saw_receiver_[count_] = f.receiver != nullptr;
      calib_left_[count_] = f.calibration_frames_left;
    }
    ++count_;
    return Status::Ok();
  }
  uint32_t TakeRequests() override {
    uint32_t r = 0;
    if (count_ == calibrate_on_) r |= kSinkRequestCalibrate;
    if (count_ == reset_on_) r |= kSinkRequestResetTracking;
    return r;
  }
  SinkCounters counters() const override {
    SinkCounters c;
    c.frames = c.units = static_cast<uint64_t>(count_);
    return c;
  }
  void PrintSummary(std::FILE*) const override {}

  static constexpr int kCap = 1024;
  int count_ = 0;
  int calibrate_on_ = -1, reset_on_ = -1;
  uint64_t frame_[kCap] = {};
  float c0_[kCap] = {};
  bool saw_receiver_[kCap] = {};
  int calib_left_[kCap] = {};
};

/// A stage that marks the frame as seen by it (receiver points at a dummy value).
class MarkStage final : public FrameStage {
 public:
  void Process(StreamFrame* f) override {
    ++calls_;
    f->receiver = reinterpret_cast<const sinks::ReceiverValues*>(&dummy_);
  }
  int calls_ = 0;

 private:
  double dummy_ = 0;
};

class FramePipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(test::LoadDefaultRig(&rig_).ok());
    const Rig& rig = *rig_.rig();
    std::vector<float> c(static_cast<std::size_t>(rig.num_muscles()), 0.0f);
    frames_.push_back(test::ProjectRig(rig, c, 1.5f, 320, 240));
    const int happy = rig.FindExpression("happiness");
    ASSERT_GE(happy, 0);
    const float* e = rig.expression_contractions(happy);
    frames_.push_back(
        test::ProjectRig(rig, std::vector<float>(e, e + rig.num_muscles()), 1.5f, 320, 240));
    config_.solver.smoothing.enabled = false;
  }
  static std::vector<Cue> Frames(int n) {
    return std::vector<Cue>(static_cast<std::size_t>(n), Cue::kFrame);
  }

  rigc::LoadedRig rig_;
  std::vector<Landmarks> frames_;
  PipelineConfig config_;
};

TEST_F(FramePipelineTest, EveryFrameReachesEverySinkInOrderThroughTheStages) {
  ScriptedSource source(Frames(40));
  ScriptedDetector detector(frames_);
  RecordingSink a, b;
  MarkStage stage;
  FramePipeline p;
  ASSERT_TRUE(p.Init(*rig_.rig(), config_, &source, &detector).ok());
  EXPECT_EQ(p.names().num_muscles, rig_.rig()->num_muscles());
  EXPECT_STREQ(p.names().muscle_names[0], rig_.rig()->muscle(0).name);
  ASSERT_TRUE(p.AddStage(&stage).ok());
  ASSERT_TRUE(p.AddSink(&a).ok());
  ASSERT_TRUE(p.AddSink(&b).ok());
  ASSERT_TRUE(p.Prepare().ok());
  ASSERT_EQ(p.sinks().size(), 2u);
  EXPECT_EQ(p.sinks()[0], &a);
  EXPECT_EQ(p.sinks()[1], &b);
  EXPECT_EQ(p.Run(nullptr), RunEnd::kInputEnded);
  EXPECT_EQ(p.counters().frames, 40u);
  EXPECT_EQ(p.counters().solved, 40u);
  EXPECT_EQ(stage.calls_, 40);
  ASSERT_EQ(a.count_, 40);
  ASSERT_EQ(b.count_, 40);
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(a.frame_[i], static_cast<uint64_t>(i));
    EXPECT_TRUE(a.saw_receiver_[i]) << "the stage ran before the sinks";
    EXPECT_EQ(std::memcmp(&a.c0_[i], &b.c0_[i], sizeof(float)), 0);
  }
  // Neutral and happiness alternate: the solved contractions must differ between them,
  // or the sinks saw something else than the solver's state.
  float spread = 0;
  for (int m = 0; m < p.state().num_muscles; ++m)
    spread = std::fmax(spread, std::fabs(p.state().contraction[m]));
  EXPECT_GT(spread, 0.1f) << "the last frame (happiness) solved to no contraction";
}

TEST_F(FramePipelineTest, PhasesRefuseMisuseWithAMessage) {
  ScriptedSource source(Frames(3));
  ScriptedDetector detector(frames_);
  RecordingSink sink;
  {
    FramePipeline p;
    EXPECT_FALSE(p.AddSink(&sink).ok()) << "AddSink before Init";
    EXPECT_FALSE(p.Prepare().ok()) << "Prepare before Init";
    Status st = p.Init(*rig_.rig(), config_, nullptr, nullptr, nullptr);
    EXPECT_FALSE(st.ok());
    EXPECT_NE(std::string(st.message()).find("landmark feed"), std::string::npos) << st.message();
  }
  {
    PipelineConfig c = config_;
    c.threads = 3;
    FramePipeline p;
    Status st = p.Init(*rig_.rig(), c, &source, &detector);
    EXPECT_FALSE(st.ok());
    EXPECT_NE(std::string(st.message()).find("threads is 3"), std::string::npos) << st.message();
  }
  {
    FramePipeline p;
    ASSERT_TRUE(p.Init(*rig_.rig(), config_, &source, &detector).ok());
    EXPECT_EQ(p.Run(nullptr), RunEnd::kError) << "Run before Prepare";
    EXPECT_NE(std::string(p.end_status().message()).find("Prepare"), std::string::npos);
    RecordingSink many[kMaxSinks + 1];
    for (int i = 0; i < kMaxSinks; ++i) ASSERT_TRUE(p.AddSink(&many[i]).ok()) << i;
    Status st = p.AddSink(&many[kMaxSinks]);
    EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
    EXPECT_NE(std::string(st.message()).find("kMaxSinks"), std::string::npos) << st.message();
    ASSERT_TRUE(p.Prepare().ok());
    EXPECT_FALSE(p.AddSink(&sink).ok()) << "AddSink after Prepare";
  }
}

TEST_F(FramePipelineTest, AStepAllocatesNothing) {
  if (!test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  ScriptedSource source(Frames(600));
  ScriptedDetector detector(frames_);
  RecordingSink sink;
  MarkStage stage;
  PipelineConfig c = config_;
  c.solver.smoothing.enabled = true;
  FramePipeline p;
  ASSERT_TRUE(p.Init(*rig_.rig(), c, &source, &detector).ok());
  ASSERT_TRUE(p.AddStage(&stage).ok());
  ASSERT_TRUE(p.AddSink(&sink).ok());
  ASSERT_TRUE(p.Prepare().ok());
  for (int i = 0; i < 50; ++i) ASSERT_EQ(p.Step(), FramePipeline::StepResult::kFrame);
  uint64_t allocations;
  {
    test::AllocCounter counter;
    for (int i = 0; i < 500; ++i)
      if (p.Step() != FramePipeline::StepResult::kFrame) break;
    allocations = counter.count();
  }
  EXPECT_EQ(sink.count_, 550);
  EXPECT_EQ(allocations, 0u) << "heap allocations during 500 frames of the pipeline";
}

TEST_F(FramePipelineTest, PipelinedEqualsSingleThreaded) {
  RecordingSink single, piped;
  for (int threads : {1, 2}) {
    ScriptedSource source(Frames(200));
    ScriptedDetector detector(frames_);
    PipelineConfig c = config_;
    c.threads = threads;
    c.solver.smoothing.enabled = true;  // state carried between frames: order matters
    FramePipeline p;
    ASSERT_TRUE(p.Init(*rig_.rig(), c, &source, &detector).ok());
    ASSERT_TRUE(p.AddSink(threads == 1 ? &single : &piped).ok());
    ASSERT_TRUE(p.Prepare().ok());
    ASSERT_EQ(p.Run(nullptr), RunEnd::kInputEnded);
  }
  ASSERT_EQ(single.count_, 200);
  ASSERT_EQ(piped.count_, 200);
  for (int i = 0; i < 200; ++i) {
    EXPECT_EQ(single.frame_[i], piped.frame_[i]);
    EXPECT_EQ(std::memcmp(&single.c0_[i], &piped.c0_[i], sizeof(float)), 0) << i;
  }
}

TEST_F(FramePipelineTest, ASinksRequestsCalibrateAndResetTracking) {
  ScriptedSource source(Frames(30));
  ScriptedDetector detector({frames_[0]});
  RecordingSink sink;
  sink.calibrate_on_ = 5;  // asked after the 5th frame
  sink.reset_on_ = 10;
  PipelineConfig c = config_;
  c.requested_calibration_frames = 8;
  FramePipeline p;
  ASSERT_TRUE(p.Init(*rig_.rig(), c, &source, &detector).ok());
  ASSERT_TRUE(p.AddSink(&sink).ok());
  ASSERT_TRUE(p.Prepare().ok());
  ASSERT_EQ(p.Run(nullptr), RunEnd::kInputEnded);
  EXPECT_EQ(sink.calib_left_[4], 0) << "no calibration before the request";
  EXPECT_EQ(sink.calib_left_[5], 7) << "the 8-frame window counts down from the next frame";
  EXPECT_EQ(sink.calib_left_[12], 0) << "the window closed after 8 frames";
  EXPECT_TRUE(p.state().calibrated);
  EXPECT_EQ(detector.resets_, 1) << "the reset request reached the detector once";
}

/// Gives `frames` frames, then waits as a read of a pipe whose writer stalls does: until
/// its RequestStop() or the watched flag says stop (then kEnd, as a stopped read).
class StallingSource final : public FrameSource {
 public:
  explicit StallingSource(int frames) : frames_(frames) { pixels_.assign(64 * 48, 128); }
  Status Open() override { return Status::Ok(); }
  FrameResult Next(GrayView* view, Status*) override {
    if (given_ < frames_) {
      view->data = pixels_.data();
      view->width = 64;
      view->height = 48;
      view->stride_bytes = 64;
      view->frame = static_cast<uint64_t>(given_);
      view->time_s = given_ / 30.0;
      ++given_;
      return FrameResult::kFrame;
    }
    waiting_.store(true);
    for (;;) {  // one "poll period" per turn
      if (requested_.load()) {
        ended_by_request_.store(true);
        return FrameResult::kEnd;
      }
      const volatile std::sig_atomic_t* flag = watched_.load();
      if (flag != nullptr && *flag != 0) {
        ended_by_flag_.store(true);
        return FrameResult::kEnd;
      }
      if (guard_.load()) return FrameResult::kEnd;  // the test gave up: no hang
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  void Close() override {}
  const char* Describe() const override { return "stalling pipe"; }
  bool live() const override { return true; }
  void RequestStop() override { requested_.store(true); }
  void WatchStopFlag(const volatile std::sig_atomic_t* flag) override { watched_.store(flag); }

  void WaitUntilWaiting() const {
    while (!waiting_.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::atomic<bool> ended_by_request_{false}, ended_by_flag_{false}, guard_{false};

 private:
  int frames_;
  int given_ = 0;
  std::vector<uint8_t> pixels_;
  std::atomic<bool> waiting_{false}, requested_{false};
  std::atomic<const volatile std::sig_atomic_t*> watched_{nullptr};
};

volatile std::sig_atomic_t g_signal_stop = 0;
extern "C" void OnStopSignal(int sig) { g_signal_stop = sig; }

// A real SIGTERM while the source waits for input: both modes return kSignal with the
// frames before the stall emitted. Single-threaded the source looks at the run's flag
// itself between its waits (WatchStopFlag: no EINTR needed, wherever the handler ran);
// pipelined the capture thread never reads that flag, and the calling thread forwards it
// with RequestStop(). The handler runs on the calling thread here (the sender blocks the
// signal), so the volatile flag is touched by one thread only, as TSan wants.
TEST_F(FramePipelineTest, ASignalWhileTheReadWaitsEndsTheRunInBothModes) {
  struct sigaction sa {
  }, old{};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  ASSERT_EQ(sigaction(SIGTERM, &sa, &old), 0);
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    StallingSource source(2);
    ScriptedDetector detector(frames_);
    RecordingSink sink;
    PipelineConfig config = config_;
    config.threads = threads;
    FramePipeline p;
    ASSERT_TRUE(p.Init(*rig_.rig(), config, &source, &detector).ok());
    ASSERT_TRUE(p.AddSink(&sink).ok());
    ASSERT_TRUE(p.Prepare().ok());
    g_signal_stop = 0;
    std::atomic<bool> done{false}, gave_up{false};
    std::thread sender([&] {
      sigset_t block;  // not this thread: the signal must find the calling thread
      sigemptyset(&block);
      sigaddset(&block, SIGTERM);
      pthread_sigmask(SIG_BLOCK, &block, nullptr);
      source.WaitUntilWaiting();
      kill(getpid(), SIGTERM);
      // A guard, not the assertion: a Run that never saw the stop is ended after 30 s.
      for (int i = 0; i < 3000 && !done.load(); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (!done.load()) {
        gave_up.store(true);
        source.guard_.store(true);
      }
    });
    const RunEnd end = p.Run(&g_signal_stop);
    done.store(true);
    sender.join();
    EXPECT_FALSE(gave_up.load()) << "the stop ended the wait";
    EXPECT_EQ(end, RunEnd::kSignal);
    EXPECT_EQ(sink.count_, 2) << "the frames before the stall were emitted";
    if (threads == 1) {
      EXPECT_TRUE(source.ended_by_flag_.load()) << "single-threaded: the watched flag";
    } else {
      EXPECT_TRUE(source.ended_by_request_.load()) << "pipelined: RequestStop()";
      EXPECT_FALSE(source.ended_by_flag_.load()) << "the capture thread reads no handler's flag";
    }
  }
  sigaction(SIGTERM, &old, nullptr);
}

// An embedding program's loop over Step(): RequestStop() from another thread ends a Step()
// held by a stalled input, and a later Run() stops at once.
TEST_F(FramePipelineTest, RequestStopEndsAStepThatWaitsAndTheRunsAfterIt) {
  StallingSource source(1);
  ScriptedDetector detector(frames_);
  FramePipeline p;
  ASSERT_TRUE(p.Init(*rig_.rig(), config_, &source, &detector).ok());
  ASSERT_TRUE(p.Prepare().ok());
  ASSERT_EQ(p.Step(), FramePipeline::StepResult::kFrame);
  auto step = std::async(std::launch::async, [&] { return p.Step(); });
  source.WaitUntilWaiting();
  p.RequestStop();
  const bool returned = step.wait_for(std::chrono::seconds(30)) == std::future_status::ready;
  source.guard_.store(true);
  EXPECT_TRUE(returned);
  EXPECT_EQ(step.get(), FramePipeline::StepResult::kEnd);
  EXPECT_TRUE(source.ended_by_request_.load());
  EXPECT_EQ(p.Run(nullptr), RunEnd::kSignal);
}

}  // namespace
}  // namespace myoface::pipeline

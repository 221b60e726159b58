// The pipelined run loop (--threads 2): same outputs as the single-threaded loop on the
// same input (back-pressure policy), the drop policy of live sources, a clean stop on a
// signal, and no heap allocation per frame on either thread.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <sstream>
#include <string>
#include <thread>

#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "run_loop.h"
#include "run_test_fixtures.h"

namespace myoface::run {
namespace {

using test::Cue;
using test::ReadAll;
using test::ScriptedDetector;
using test::ScriptedSource;

/// Prints the summary to /dev/null, which also closes (flushes) the record files.
void Finish(RunLoop* loop) {
  std::FILE* f = std::fopen("/dev/null", "w");
  loop->PrintSummary(f);
  std::fclose(f);
}

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(test::LoadDefaultRig(&rig_).ok());
    const Rig& rig = *rig_.rig();
    // A varied sequence: neutral, each expression at two strengths, and a face lost.
    std::vector<float> c(static_cast<std::size_t>(rig.num_muscles()), 0.0f);
    frames_.push_back(test::ProjectRig(rig, c, 1.5f, 320, 240));
    for (int e = 0; e < rig.num_expressions(); ++e) {
      const float* x = rig.expression_contractions(e);
      for (float k : {0.5f, 1.0f}) {
        std::vector<float> ce(static_cast<std::size_t>(rig.num_muscles()));
        for (int m = 0; m < rig.num_muscles(); ++m) ce[static_cast<std::size_t>(m)] = k * x[m];
        frames_.push_back(test::ProjectRig(rig, ce, 1.4f + 0.05f * e, 300 + 4 * e, 240));
      }
    }
    Landmarks lost;
    frames_.push_back(lost);
    opts_.quiet = true;
    opts_.smoothing = true;  // state carried across frames: order matters
  }
  std::vector<Cue> Script(int n) {
    std::vector<Cue> s;
    for (int i = 0; i < n; ++i) {
      s.push_back(Cue::kFrame);
      if (i % 7 == 3) s.push_back(Cue::kSkip);
      if (i % 11 == 5) s.push_back(Cue::kRetry);
    }
    return s;
  }
  // Runs `n` frames with `threads` and returns the --record CSV text.
  std::string RunWith(int threads, int n, RunCounters* counters) {
    RunOptions o = opts_;
    o.threads = threads;
    // The pid too: tests of this file run in parallel processes and two of them record
    // a --threads 1 run.
    o.record_csv = ::testing::TempDir() + "/pipeline_" + std::to_string(getpid()) + "_" +
                   std::to_string(threads) + ".csv";
    RunLoop loop;
    EXPECT_TRUE(loop.Init(o, *rig_.rig(), std::make_unique<ScriptedSource>(Script(n)),
                          std::make_unique<ScriptedDetector>(frames_))
                    .ok());
    EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
    *counters = loop.counters();
    Finish(&loop);  // closes (flushes) the record file
    return ReadAll(o.record_csv);
  }

  rigc::LoadedRig rig_;
  std::vector<Landmarks> frames_;
  RunOptions opts_;
};

TEST_F(PipelineTest, TwoThreadsGiveTheSameRecordsAsOne) {
  const int n = 300;
  RunCounters c1, c2;
  std::string one = RunWith(1, n, &c1);
  std::string two = RunWith(2, n, &c2);
  EXPECT_EQ(c1.frames, static_cast<uint64_t>(n));
  EXPECT_EQ(c2.frames, static_cast<uint64_t>(n));
  EXPECT_EQ(c2.dropped, 0u) << "file-like sources are lossless";
  EXPECT_EQ(c1.skipped, c2.skipped);
  EXPECT_EQ(c1.solved, c2.solved);
  EXPECT_EQ(c1.faces, c2.faces);
  // One header line plus one row per frame, byte for byte identical.
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), n + 1);
  EXPECT_EQ(one, two);
}

// The run implements one or two threads of its own: more is refused at Init (it used to
// be accepted and did exactly what 2 does), with the key's name.
TEST_F(PipelineTest, MoreThreadsThanTheRunImplementsAreRefused) {
  RunOptions o = opts_;
  o.threads = 3;
  RunLoop loop;
  const Status st = loop.Init(o, *rig_.rig(), std::make_unique<ScriptedSource>(Script(10)),
                              std::make_unique<ScriptedDetector>(frames_));
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("run.threads"), std::string::npos) << st.message();
}

TEST_F(PipelineTest, LivePolicyCountsEveryDropAndKeepsOrder) {
  RunOptions o = opts_;
  o.threads = 2;
  o.record_csv = ::testing::TempDir() + "/pipeline_live.csv";
  RunLoop loop;
  ASSERT_TRUE(loop.Init(o, *rig_.rig(), std::make_unique<ScriptedSource>(Script(400)),
                        std::make_unique<ScriptedDetector>(frames_))
                  .ok());
  loop.set_drop_when_slow(true);
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kInputEnded);
  RunCounters c = loop.counters();
  Finish(&loop);
  EXPECT_EQ(c.frames, 400u);
  // How many are dropped depends on timing; that emitted + dropped = read does not.
  std::string csv = ReadAll(o.record_csv);
  uint64_t rows = static_cast<uint64_t>(std::count(csv.begin(), csv.end(), '\n')) - 1;
  EXPECT_EQ(rows + c.dropped, 400u);
  // What is emitted stays in capture order (frame numbers strictly increase).
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);  // header
  long prev = -1;
  while (std::getline(lines, line)) {
    long f = std::stol(line.substr(0, line.find(',')));
    EXPECT_GT(f, prev);
    prev = f;
  }
}

volatile std::sig_atomic_t g_stop = 0;
extern "C" void OnTestSignal(int) { g_stop = 1; }

// A real SIGTERM, sent to the process from another thread, as `kill` or systemd would:
// the stage threads block it, so the handler runs on the main thread, which forwards the
// stop to them (the volatile flag is only touched by the thread whose handler set it).
TEST_F(PipelineTest, SignalStopsBothThreads) {
  g_stop = 0;
  struct sigaction sa {
  }, old{};
  sa.sa_handler = OnTestSignal;
  sigemptyset(&sa.sa_mask);
  ASSERT_EQ(sigaction(SIGTERM, &sa, &old), 0);
  RunOptions o = opts_;
  o.threads = 2;
  RunLoop loop;
  ASSERT_TRUE(loop.Init(o, *rig_.rig(),
                        std::make_unique<ScriptedSource>(std::vector<Cue>(2000000, Cue::kFrame)),
                        std::make_unique<ScriptedDetector>(frames_))
                  .ok());
  std::thread raiser([] {
    sigset_t block;  // not this thread: the signal must find the main thread
    sigemptyset(&block);
    sigaddset(&block, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &block, nullptr);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    kill(getpid(), SIGTERM);
  });
  EXPECT_EQ(loop.Run(&g_stop), RunEnd::kSignal);  // returns: both threads joined
  raiser.join();
  sigaction(SIGTERM, &old, nullptr);
  EXPECT_GT(loop.counters().frames, 0u);
  EXPECT_LT(loop.counters().frames, 2000000u);
}

TEST_F(PipelineTest, AFrameAllocatesNothingOnEitherThread) {
  if (!test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  std::string dir = ::testing::TempDir();
  RunOptions o = opts_;
  o.threads = 2;
  o.record_csv = dir + "/pipe_alloc_record.csv";
  o.record_landmarks = dir + "/pipe_alloc_landmarks.csv";
  o.fap = dir + "/pipe_alloc.fap";
  o.max_frames = 50;
  RunLoop loop;
  ASSERT_TRUE(loop.Init(o, *rig_.rig(), std::make_unique<ScriptedSource>(Script(1000)),
                        std::make_unique<ScriptedDetector>(frames_))
                  .ok());
  ASSERT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);  // warm-up (lazy stdio state)
  loop.set_max_frames(550);
  // The hook turns the per-thread counter on in the capture thread and in this thread
  // between their first and last frame (creating the thread itself allocates, once per
  // Run(), and is outside).
  loop.set_thread_hook([](bool on) { test::SetCountingThisThread(on); });
  uint64_t before = test::AllocationsSoFar();
  EXPECT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);
  uint64_t allocations = test::AllocationsSoFar() - before;
  EXPECT_EQ(loop.counters().frames, 550u);
  EXPECT_EQ(allocations, 0u) << "heap allocations during 500 pipelined frames (both threads)";
}

// Whether this process may put a thread under SCHED_FIFO (root, CAP_SYS_NICE or
// RLIMIT_RTPRIO): tried on a thread of its own, which ends with the answer.
bool MayUseSchedFifo() {
  int error = -1;
  std::thread t([&error] {
    sched_param p{};
    p.sched_priority = 1;
    error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  });
  t.join();
  return error == 0;
}

TEST_F(PipelineTest, RtPriorityPutsBothStageThreadsUnderSchedFifoAndRestoresTheCaller) {
  int policy_before = -1;
  sched_param param_before{};
  ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy_before, &param_before), 0);
  const bool may = MayUseSchedFifo();
  for (int prio : {0, 3}) {
    SCOPED_TRACE(prio);
    RunOptions o = opts_;
    o.threads = 2;
    o.rt_priority = prio;
    o.max_frames = 20;
    RunLoop loop;
    ASSERT_TRUE(loop.Init(o, *rig_.rig(), std::make_unique<ScriptedSource>(Script(100)),
                          std::make_unique<ScriptedDetector>(frames_))
                    .ok());
    EXPECT_EQ(loop.Run(nullptr), RunEnd::kMaxFrames);
    EXPECT_EQ(loop.counters().frames, 20u);
    // Read back by each thread itself during the run.
    const pipeline::FrameThreadScheduling& s = loop.thread_scheduling();
    ASSERT_TRUE(s.known);
    if (prio > 0 && may) {
      EXPECT_EQ(s.error, 0);
      EXPECT_EQ(s.capture_policy, SCHED_FIFO);
      EXPECT_EQ(s.capture_priority, prio);
      EXPECT_EQ(s.emit_policy, SCHED_FIFO);
      EXPECT_EQ(s.emit_priority, prio);
    } else {
      // Not asked for, or refused (then said, and the run goes on as normal).
      EXPECT_EQ(s.error, prio > 0 ? EPERM : 0);
      EXPECT_EQ(s.capture_policy, policy_before);
      EXPECT_EQ(s.emit_policy, policy_before);
    }
    // The emitting thread was this one: its scheduling is back as it was.
    int policy_after = -1;
    sched_param param_after{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy_after, &param_after), 0);
    EXPECT_EQ(policy_after, policy_before);
    EXPECT_EQ(param_after.sched_priority, param_before.sched_priority);
  }
}

}  // namespace
}  // namespace myoface::run

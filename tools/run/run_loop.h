#pragma once
// RunLoop: `myoface run` over the installed frame pipeline (pipeline/frame_pipeline.h).
// What is here is what the command line adds: building the source, the detector and
// every output from RunOptions (UDP per protocol, files, preview, live page), the status
// line, the end-of-run summary and the exit-status counts. The frame loop itself (read,
// landmarks, solve, deform, sinks; single-threaded or pipelined, no allocation per frame)
// is FramePipeline's.
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <vector>

#include "myoface/pipeline/frame_pipeline.h"
#include "myoface/pipeline/stage_times.h"
#include "myoface/platform/sinks/retarget.h"
#include "myoface/runtime/frame_sink.h"
#include "myoface/runtime/frame_source.h"
#include "myoface/runtime/landmark_detector.h"
#include "myoface/runtime/rig.h"
#include "run_options.h"

namespace myoface::sinks {
class SendErrorLog;
}  // namespace myoface::sinks

namespace myoface::run {

// The pipeline's vocabulary (RunEnd, RunCounters, StageTimes, NowSeconds, the stage
// names) is the run loop's: run::RunEnd and pipeline::RunEnd are one type.
using namespace myoface::pipeline;

class DetectAheadStage;

/// The main loop of `myoface run`.
class RunLoop {
 public:
  RunLoop();
  ~RunLoop();
  RunLoop(const RunLoop&) = delete;
  RunLoop& operator=(const RunLoop&) = delete;

  /// Builds source, detector, the pipeline and the sinks. `rig` must outlive the loop.
  /// `source` / `detector` may be given (tests inject doubles); null = built from options.
  Status Init(const RunOptions& options, const Rig& rig,
              std::unique_ptr<FrameSource> source = nullptr,
              std::unique_ptr<LandmarkDetector> detector = nullptr);

  /// The stop flag a signal handler sets, watched from Init() on (before it): an Init()
  /// whose input waits for its first bytes (a FIFO whose writer has not written yet)
  /// gives up when it is set. Null = none.
  void set_stop_flag(volatile std::sig_atomic_t* stop) { stop_ = stop; }

  /// Runs until the input ends, max_frames, *stop becomes non-zero, or the source is lost
  /// for good. Prints the status line (unless quiet) to stderr.
  RunEnd Run(volatile std::sig_atomic_t* stop) { return pipeline_.Run(stop); }

  /// Pipelined mode (threads >= 2): true = drop frames when the consumer is slow (the
  /// default for cameras), false = back-pressure, lossless (the default for files and
  /// injected sources). Call after Init().
  void set_drop_when_slow(bool drop) { pipeline_.set_drop_when_slow(drop); }
  /// See pipeline::ThreadHook.
  void set_thread_hook(ThreadHook hook) { pipeline_.set_thread_hook(hook); }
  /// Changes the frame limit (0 = none), e.g. to run on after a first Run() returned.
  void set_max_frames(long n) { pipeline_.set_max_frames(n); }

  /// Prints the end-of-run summary (counters, latencies, the last face found).
  void PrintSummary(std::FILE* out);

  const FaceState& state() const { return pipeline_.state(); }
  const FaceState& last_valid() const { return pipeline_.last_valid(); }
  const RunCounters& counters() const { return pipeline_.counters(); }
  const pipeline::FrameThreadScheduling& thread_scheduling() const {
    return pipeline_.thread_scheduling();
  }
  StageTimes& times() { return pipeline_.times(); }
  const Status& end_status() const { return pipeline_.end_status(); }
  /// Outputs that never opened plus write failures (files, previews): non-zero means a
  /// requested output lost data, and `myoface run` exits 1. Final after PrintSummary().
  uint64_t OutputErrors() const { return pipeline_.OutputErrors(); }
  /// Flushes and closes the outputs (PrintSummary does it too): before OutputErrors() is
  /// read, so a failure of the last flush counts.
  void CloseOutputs() { pipeline_.CloseSinks(); }
  /// Deformed vertices of the last frame [V*3].
  const float* deformed_xyz() const { return pipeline_.deformed_xyz(); }

 private:
  class LandmarkFeed;  // --landmarks: frames from a file, no image
  void StatusLine(bool final_line);
  /// One line, never rate-limited: each output's first failure.
  void LogAlways(const char* line);
  static void LogThunk(void* self, const char* line);
  static void StatusThunk(void* self, bool final_line);

  RunOptions opts_;
  const Rig* rig_ = nullptr;
  volatile std::sig_atomic_t* stop_ = nullptr;  // see set_stop_flag
  std::unique_ptr<FrameSource> source_;
  std::unique_ptr<LandmarkDetector> detector_;
  std::unique_ptr<LandmarkFeed> feed_;
  std::unique_ptr<DetectAheadStage> ahead_;  // file inputs with the dlib detector, else null
  // Every output (UDP per destination, files, preview, live page); the pipeline feeds
  // them the same StreamFrame once per emitted frame, in this order.
  std::vector<std::unique_ptr<FrameSink>> sinks_;
  std::unique_ptr<sinks::SendErrorLog> send_log_;  // shared by the UDP sinks
  // What the receivers get, computed once per frame for every sink (retarget.h).
  sinks::RetargetStage retarget_;
  FramePipeline pipeline_;
  double start_s_ = 0;
  double last_status_s_ = 0;
  bool tty_ = false;
  std::mutex log_mutex_;
};

}  // namespace myoface::run

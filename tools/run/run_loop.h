#pragma once
// RunLoop: the main job of `myoface run`, one process:
//   frame source -> landmarks -> solver -> deformation -> sinks
// Init() builds every component and sizes every buffer from the options and the rig;
// RunFrame() then does one frame without allocating (the sinks, solver and deformer
// are allocation-free; dlib's own allocations are measured separately, see
// docs/performance.md). Errors on a frame are counted and logged at a limited rate;
// the loop keeps the last good state and goes on.
// With options.threads >= 2, Run() pipelines: capture + landmarks on a second thread,
// solve + deform + sinks on the calling thread, over a ring of preallocated slots
// (pipelined_run.cpp, pipelined_frame.h; policies in docs/performance.md "End to end"),
// and on a file input scheduled face detections run ahead on a third
// (detect_ahead_stage.h).
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <vector>

#include "myoface/runtime/deformer.h"
#include "myoface/runtime/frame_sink.h"
#include "myoface/runtime/frame_source.h"
#include "myoface/runtime/landmark_detector.h"
#include "myoface/runtime/pupil_locator.h"
#include "myoface/runtime/rig.h"
#include "myoface/platform/sinks/retarget.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/contraction_solver.h"
#include "run_options.h"
#include "stage_timer.h"

namespace myoface::platform {
class DlibLandmarkDetector;
}  // namespace myoface::platform

namespace myoface::sinks {
class SendErrorLog;
}  // namespace myoface::sinks

namespace myoface::run {

class DetectAheadStage;

/// Counters reported in the status line and the summary.
struct RunCounters {
  uint64_t frames = 0;          ///< Frames read from the source.
  uint64_t faces = 0;           ///< Frames with a face found.
  uint64_t tracked = 0;         ///< ... of which by tracking.
  uint64_t solved = 0;          ///< Frames the solver marked valid.
  uint64_t skipped = 0;         ///< Bad frames the source skipped.
  uint64_t invalid = 0;         ///< Frames the solver rejected (NaN, too few points, ...).
  uint64_t source_retries = 0;  ///< Re-opens of a lost source.
  uint64_t packets = 0;         ///< Datagrams handed to the network.
  uint64_t send_errors = 0;     ///< Datagrams the network refused.
  uint64_t file_errors = 0;     ///< Failed writes of --record/--fap/--preview.
  uint64_t dropped = 0;         ///< Frames read but not emitted (pipelined, live source, slow consumer).
  uint64_t detections = 0;      ///< Full face detections (dlib detector; updated when Run() returns).
  uint64_t detections_ahead = 0;  ///< ... of which computed ahead (pipelined, file input).
};

/// Why Run() returned.
enum class RunEnd { kInputEnded, kMaxFrames, kSignal, kSourceLost, kError };

/// The main loop of `myoface run`.
class RunLoop {
 public:
  RunLoop();
  ~RunLoop();
  RunLoop(const RunLoop&) = delete;
  RunLoop& operator=(const RunLoop&) = delete;

  /// Builds source, detector, solver, deformer and sinks. `rig` must outlive the loop.
  /// `source` / `detector` may be given (tests inject doubles); null = built from options.
  Status Init(const RunOptions& options, const Rig& rig,
              std::unique_ptr<FrameSource> source = nullptr,
              std::unique_ptr<LandmarkDetector> detector = nullptr);

  /// Runs until the input ends, max_frames, *stop becomes non-zero, or the source is lost
  /// for good. Prints the status line (unless quiet) to `log`.
  RunEnd Run(volatile std::sig_atomic_t* stop);

  /// Pipelined mode (threads >= 2): true = drop frames when the consumer is slow (the
  /// default for cameras), false = back-pressure, lossless (the default for files and
  /// injected sources). Call after Init().
  void set_drop_when_slow(bool drop) { drop_when_slow_ = drop; }

  /// Called by each thread of the pipelined mode with true before its first frame and
  /// false after its last (tests turn the per-thread allocation counter on with it).
  using ThreadHook = void (*)(bool running);
  /// Sets the thread hook (null = none).
  void set_thread_hook(ThreadHook hook) { thread_hook_ = hook; }

  /// Changes the frame limit (0 = none), e.g. to run on after a first Run() returned.
  void set_max_frames(long n) { opts_.max_frames = n; }

  /// Prints the end-of-run summary (counters, latencies, the last face found).
  void PrintSummary(std::FILE* out);

  /// The latest state (valid or held).
  const FaceState& state() const { return state_; }
  /// The last valid state seen (valid == false if none yet).
  const FaceState& last_valid() const { return last_valid_; }
  /// Counters so far.
  const RunCounters& counters() const { return counters_; }
  /// Latency statistics.
  StageTimes& times() { return *times_; }
  /// The error that ended the run (RunEnd::kError / kSourceLost).
  const Status& end_status() const { return end_status_; }
  /// Outputs that never opened plus write failures (files, previews): non-zero means a
  /// requested output lost data, and `myoface run` exits 1. Final after PrintSummary().
  uint64_t OutputErrors() const;
  /// Flushes and closes the file outputs (PrintSummary does it too): before OutputErrors()
  /// is read, so a failure of the last flush counts.
  void CloseOutputs();
  /// Deformed vertices of the last frame [V*3].
  const float* deformed_xyz() const { return deformed_.data(); }

 private:
  enum class Step { kFrame, kNoFrame, kEnd, kLost, kError };
  // Has a stop been asked for? The single-threaded loop reads the signal handler's flag;
  // the pipelined stages read the atomic the main thread forwards it to (signals are
  // blocked on the stage threads, so the handler always runs on the main thread and the
  // volatile sig_atomic_t is only ever touched there, as the standard allows).
  struct StopFlag {
    volatile std::sig_atomic_t* signal = nullptr;
    const std::atomic<bool>* forwarded = nullptr;
    bool operator()() const {
      return (signal && *signal) || (forwarded && forwarded->load(std::memory_order_acquire));
    }
  };
  // *t_capture: when the frame was captured (see the comment in ReadAndDetect()).
  Step ReadAndDetect(GrayView* view, Landmarks* lm, RunCounters* c, double* t_capture,
                     double* t_read, double* t_lmk);
  // t_queue: how long the frame waited between the stages (pipelined; 0 single-threaded).
  void SolveAndEmit(double t0, double t_read, double t_lmk, double t_queue);
  bool ReopenSource(const StopFlag& stopped, RunCounters* c);
  RunEnd RunSingle(volatile std::sig_atomic_t* stop);
  RunEnd RunPipelined(volatile std::sig_atomic_t* stop);
  void UpdateDetectorCounters();
  void CaptureStage();
  void StatusLine(bool final_line);
  /// One line, never rate-limited: each output's first failure.
  void LogAlways(const char* line);
  void Log(const char* fmt, ...)
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;
  void MaybeCalibrate();
  bool Pace(double frame_time_s);  // true = --realtime paced this frame

  RunOptions opts_;
  const Rig* rig_ = nullptr;
  std::unique_ptr<FrameSource> source_;
  std::unique_ptr<LandmarkDetector> detector_;
  // Pupils from the frame the landmarks came from, right after Detect (the image is only
  // valid until the next read; the pupils travel in Landmarks from there).
  PupilLocator pupils_;
  platform::DlibLandmarkDetector* dlib_ = nullptr;  // detector_, when it is the dlib one
  class LandmarkFeed;  // --landmarks: frames from a file, no image
  std::unique_ptr<LandmarkFeed> feed_;

  RigSolverBinding binding_;
  ContractionSolver solver_;
  std::vector<uint8_t> arena_bytes_;
  std::unique_ptr<Arena> arena_;
  Deformer deformer_;
  std::vector<float> deformed_;
  std::vector<float> points3d_;  // [68*3] deformed iBUG points, model frame
  std::vector<int> ibug_vertex_; // [68] vertex of each iBUG point or -1

  // Every output (UDP per destination, files, preview, live page), each a FrameSink fed
  // the same StreamFrame once per emitted frame, in this order.
  std::vector<std::unique_ptr<FrameSink>> sinks_;
  bool sinks_want_image_ = false;  // a sink reads the pixels: the ring keeps a copy
  uint64_t open_failures_ = 0;     // requested outputs that never opened (exit status 1)
  bool outputs_closed_ = false;
  std::unique_ptr<sinks::SendErrorLog> send_log_;  // shared by the UDP sinks
  // A sink's "reset tracking" (the live page's button), for the stage running the detector.
  std::atomic<bool> reset_requested_{false};
  void HandleSinkRequests(uint32_t requests);
  static void LogAlwaysThunk(void* self, const char* line);
  std::vector<const char*> muscle_names_;
  std::vector<const char*> expression_names_;
  std::vector<float> muscle_lo_, muscle_hi_;  // [num_muscles] contraction ranges
  // What the receivers get, computed once per frame for every sink (retarget.h).
  sinks::Retargeter retarget_;
  sinks::ReceiverValues receiver_;

  // calibration (--calibrate-neutral N): neutral frames collected at start; or, asked for
  // by the live page, the next http_calibrate_frames (the buffer holds the larger)
  std::vector<Landmarks> calib_frames_;
  int calib_target_ = 0;
  int calib_collected_ = 0;
  bool calib_done_ = false;

  GrayView view_;
  Landmarks landmarks_;
  FaceState state_;
  FaceState last_valid_;
  RunCounters counters_;
  std::unique_ptr<StageTimes> times_;
  Status end_status_;
  double start_s_ = 0;
  double pace_base_s_ = -1;  // --realtime: NowSeconds() - time_s of the first frame
  double last_status_s_ = 0;
  double last_log_s_ = 0;
  uint64_t suppressed_logs_ = 0;
  bool running_ = false;
  bool tty_ = false;

  // pipelined mode (pipelined_run.cpp)
  struct Pipeline;
  std::unique_ptr<Pipeline> pipe_;
  std::unique_ptr<DetectAheadStage> ahead_;  // file inputs with the dlib detector, else null
  bool drop_when_slow_ = false;
  bool source_is_file_ = false;  // --input names a file (not a camera): a fatal error ends the run
  ThreadHook thread_hook_ = nullptr;
  std::mutex log_mutex_;
};

}  // namespace myoface::run

#pragma once
// FramePipeline: the frame loop of myoface, for `myoface run` and for any program that
// embeds it (docs/embedding.md):
//   frame source -> landmarks (+ pupils) -> solver -> deformation -> stages -> sinks
// Phases, as everywhere in the runtime:
//   Init()     binds the rig, the solver, the input (opens the source, sizes the
//              detector) and the names the sinks are built from;
//   AddSink()/AddStage()  registers the outputs (non-owning; the caller builds them, e.g.
//              from its own options, after Init() so a bad input creates no files);
//   Prepare()  sizes what depends on the outputs (the pipelined ring's pixel copies);
//   Step() / Run()  one frame / frames until the input ends, a limit, a stop or a loss:
//              no allocation (the sinks, stages, solver and deformer are allocation-free;
//              a dlib detector allocates inside dlib, measured in docs/performance.md).
// With config.threads == 2, Run() pipelines: capture + landmarks on a second thread,
// solve + deform + sinks on the calling thread, over a ring of preallocated slots
// (src/pipelined_run.cpp). Errors on a frame are counted and logged at a limited rate;
// the loop keeps the last good state and goes on.
// Everything the command line adds (options, the status line, the summary, signal
// handlers) lives in tools/run; this library knows only the interfaces of runtime/.
#include <atomic>
#include <csignal>
#include <cstdint>
#include <memory>

#include "myoface/core/face_state.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/span.h"
#include "myoface/core/status.h"
#include "myoface/pipeline/stage_times.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/frame_sink.h"
#include "myoface/runtime/frame_source.h"
#include "myoface/runtime/frame_stage.h"
#include "myoface/runtime/landmark_detector.h"
#include "myoface/runtime/pupil_locator.h"
#include "myoface/runtime/rig.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/contraction_solver.h"
#include "myoface/solver/person_calibration.h"

namespace myoface::pipeline {

/// Landmarks that come from somewhere else than a detector on an image (a landmark file):
/// the pipeline's other kind of input. Frames carry their own frame number and time.
class LandmarkFeed {
 public:
  virtual ~LandmarkFeed() = default;
  /// The next frame's landmarks, as FrameSource::Next (kFatal ends the run).
  virtual FrameResult Next(Landmarks* out, Status* why) = 0;
  /// What it reads, for messages.
  virtual const char* Describe() const = 0;
  /// As FrameSource::RequestStop and WatchStopFlag, for a feed read from a pipe.
  virtual void RequestStop() {}
  virtual void WatchStopFlag(const volatile std::sig_atomic_t* flag) { (void)flag; }
};

/// Counters reported in the status line and the summary.
struct RunCounters {
  uint64_t frames = 0;          ///< Frames read from the source.
  uint64_t faces = 0;           ///< Frames with a face found.
  uint64_t tracked = 0;         ///< ... of which by tracking.
  uint64_t solved = 0;          ///< Frames the solver marked valid.
  uint64_t skipped = 0;         ///< Bad frames the source skipped.
  uint64_t invalid = 0;         ///< Frames the solver rejected (NaN, too few points, ...).
  uint64_t source_retries = 0;  ///< Re-opens of a lost source.
  uint64_t packets = 0;         ///< Datagrams handed to the network (network sinks).
  uint64_t send_errors = 0;     ///< Datagrams the network refused.
  uint64_t file_errors = 0;     ///< Lost file data (file sinks) plus outputs that never opened.
  uint64_t dropped = 0;  ///< Frames read but not emitted (pipelined, live source, slow consumer).
  uint64_t detections = 0;  ///< Full face detections (the detector's; updated when Run() returns).
  uint64_t detections_ahead = 0;  ///< ... of which computed ahead on another thread.
};

/// Why Run() returned.
enum class RunEnd { kInputEnded, kMaxFrames, kSignal, kSourceLost, kError };

/// The scheduling the pipelined run's threads had, as each read it back itself.
struct FrameThreadScheduling {
  bool known = false;  ///< A pipelined run ran (the fields below are its last one's).
  int capture_policy = 0, capture_priority = 0;  ///< SCHED_OTHER, SCHED_FIFO, ...
  int emit_policy = 0, emit_priority = 0;
  int error = 0;  ///< errno of a refused rt_priority (0: applied or not asked for).
};

/// How the loop runs. The solver's defaults are SolverConfig's own.
struct PipelineConfig {
  SolverConfig solver;
  /// 1: one thread. 2: capture + landmarks on a second thread (see the file comment).
  int threads = 1;
  /// threads == 2: drop frames when the emitting thread is slower (a live camera: the
  /// newest frame wins), else back-pressure (files: every frame, in order, lossless).
  bool drop_when_slow = false;
  /// threads == 2: SCHED_FIFO priority (1..99) of the capture + landmarks thread and of the
  /// emitting thread (the caller's, restored when Run() returns), so that other processes'
  /// work cannot keep a frame waiting for a core; 0 = normal scheduling. Needs
  /// CAP_SYS_NICE or RLIMIT_RTPRIO (systemd: LimitRTPRIO=); refused, it is logged once and
  /// the run goes on with normal scheduling. The detector's own threads keep theirs.
  int rt_priority = 0;
  /// Stop after this many frames read (0 = no limit).
  long max_frames = 0;
  /// Hand a file's frames on no sooner than their time stamps say (as a camera would).
  bool realtime = false;
  /// The largest frame the source delivers (the ring's pixel copies are this big).
  int max_width = 640;
  int max_height = 480;
  /// Collect this many frames with a face at the start and calibrate the person's neutral
  /// from them (0 = no). Ignored when `calibration` is given.
  int calibrate_neutral_frames = 0;
  /// A sink's kSinkRequestCalibrate (the live page's button) calibrates from this many
  /// frames (0 = such requests are ignored).
  int requested_calibration_frames = 0;
  /// A saved calibration to start with (copied at Init; null = the model neutral).
  const PersonCalibration* calibration = nullptr;
  /// Where it came from, for the message when it does not fit the rig.
  const char* calibration_name = "calibration";
  /// A source that reports kFatal is a file (not a camera): the run ends with an error
  /// instead of reopening it (a Y4M that lost sync would replay for ever).
  bool fatal_ends_run = false;
  /// A lost camera: stop at once (false: reopen up to retry_max times, backing off from
  /// retry_backoff_s, doubling, at most 8 s).
  bool stop_on_source_loss = false;
  int retry_max = 5;
  double retry_backoff_s = 0.5;
};

/// Where log lines go (one line, no newline, no "myoface: " prefix). The pipeline limits
/// the rate of per-frame messages itself (at most 5 per second, the number suppressed
/// said with the next one), so a broken input cannot flood a board's journal.
using LogFn = void (*)(void* user, const char* line);
/// Called on the emitting thread after each emitted frame (final = false) and once when
/// Run() returns (final = true): e.g. a status line.
using FrameHook = void (*)(void* user, bool final);
/// Called by each thread of the pipelined mode with true before its first frame and false
/// after its last (tests turn the per-thread allocation counter on with it).
using ThreadHook = void (*)(bool running);

/// Capacities: outputs and stages one pipeline feeds.
constexpr int kMaxSinks = 16;
constexpr int kMaxStages = 4;

/// See the file comment.
class FramePipeline {
 public:
  FramePipeline();
  ~FramePipeline();
  FramePipeline(const FramePipeline&) = delete;
  FramePipeline& operator=(const FramePipeline&) = delete;

  /// Binds `rig` (must outlive the pipeline) and the input: either `source` + `detector`
  /// (opened / initialised here for config.max_width x max_height) or `feed` (source and
  /// detector null). The pipeline does not own them; they must outlive it.
  Status Init(const Rig& rig, const PipelineConfig& config, FrameSource* source,
              LandmarkDetector* detector, LandmarkFeed* feed = nullptr);
  /// The rig's names for building sinks (valid after Init, for the pipeline's lifetime).
  const StreamNames& names() const { return names_; }
  /// Registers an output, fed every emitted frame in registration order. Before Prepare.
  Status AddSink(FrameSink* sink);
  /// Registers a stage that adds to each frame before the sinks see it (e.g. the
  /// receivers' retargeting). Before Prepare.
  Status AddStage(FrameStage* stage);
  /// `n` outputs were requested but could not be opened: counted as lost file data.
  void CountOpenFailures(uint64_t n) { open_failures_ += n; }
  /// Sizes what depends on the registered outputs. After Init, before Step/Run.
  Status Prepare();

  /// One frame, single-threaded: read, detect, solve, deform, emit. kFrame when a frame was
  /// emitted; else why not (the input ended, a bad frame, ...). For threads == 1 loops
  /// of the caller's own; Run() is the whole loop.
  enum class StepResult { kFrame, kNoFrame, kEnd, kLost, kError };
  StepResult Step();
  /// Runs until the input ends, max_frames, *stop becomes non-zero (or RequestStop()), or
  /// the source is lost for good (see PipelineConfig). `stop` may be null. A read that
  /// waits for input (a pipe whose writer stalls) sees the stop within one poll period:
  /// the single-threaded loop has the source (or feed) watch `stop` itself
  /// (FrameSource::WatchStopFlag), whichever thread the signal handler runs on; the
  /// pipelined one forwards it from the calling thread with FrameSource::RequestStop.
  RunEnd Run(volatile std::sig_atomic_t* stop);
  /// Asks Run() to stop, as `*stop` does, and ends a wait for input of the source or feed
  /// (FrameSource::RequestStop): a Step() or Run() held by a stalled pipe returns within
  /// one poll period. From any thread, or a signal handler (async-signal-safe). For good:
  /// a later Run() stops at once, and the source stays stopped.
  void RequestStop();

  void set_log(LogFn fn, void* user) {
    log_fn_ = fn;
    log_user_ = user;
  }
  void set_frame_hook(FrameHook fn, void* user) {
    frame_hook_ = fn;
    frame_hook_user_ = user;
  }
  void set_thread_hook(ThreadHook hook) { thread_hook_ = hook; }
  /// Changes the frame limit (0 = none), e.g. to run on after a first Run() returned.
  void set_max_frames(long n) { config_.max_frames = n; }
  /// threads == 2: see PipelineConfig::drop_when_slow. Before Run().
  void set_drop_when_slow(bool drop) { config_.drop_when_slow = drop; }
  bool drop_when_slow() const { return config_.drop_when_slow; }

  /// Flushes and closes every sink once (idempotent); a failure is in its counters.
  void CloseSinks();
  /// Lost file data: outputs that never opened plus file sinks' write errors.
  uint64_t OutputErrors() const;

  const PipelineConfig& config() const { return config_; }
  /// The latest state (valid or held).
  const FaceState& state() const { return state_; }
  /// The last valid state seen (valid == false if none yet).
  const FaceState& last_valid() const { return last_valid_; }
  /// The landmarks of the last emitted frame.
  const Landmarks& landmarks() const { return landmarks_; }
  const RunCounters& counters() const { return counters_; }
  /// threads == 2: the stage threads' scheduling during the last Run() (rt_priority).
  const FrameThreadScheduling& thread_scheduling() const { return thread_sched_; }
  StageTimes& times() { return *times_; }
  /// The error that ended the run (RunEnd::kError / kSourceLost).
  const Status& end_status() const { return end_status_; }
  /// Deformed vertices of the last frame [V*3].
  const float* deformed_xyz() const { return deformed_; }
  /// The registered outputs, in the order they are fed.
  Span<FrameSink* const> sinks() const {
    return Span<FrameSink* const>(sinks_, static_cast<std::size_t>(num_sinks_));
  }
  const Rig& rig() const { return *rig_; }

 private:
  struct StopFlag;
  struct Pipelined;
  // *t_capture: when the frame was captured (see the comment in ReadAndDetect()).
  StepResult ReadAndDetect(GrayView* view, Landmarks* lm, RunCounters* c, double* t_capture,
                           double* t_read, double* t_lmk);
  // t_queue: how long the frame waited between the stages (pipelined; 0 single-threaded).
  void SolveAndEmit(double t0, double t_read, double t_lmk, double t_queue);
  bool ReopenSource(const StopFlag& stopped, RunCounters* c);
  RunEnd RunSingle(volatile std::sig_atomic_t* stop);
  RunEnd RunPipelined(volatile std::sig_atomic_t* stop);
  Status PreparePipelined();
  void CaptureStage();
  void MaybeCalibrate();
  void HandleSinkRequests(uint32_t requests);
  bool Pace(double frame_time_s);  // true = realtime paced this frame
  void FrameDone(bool final);
  void Log(const char* fmt, ...)
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;

  PipelineConfig config_;
  PersonCalibration calibration_;
  const Rig* rig_ = nullptr;
  FrameSource* source_ = nullptr;
  LandmarkDetector* detector_ = nullptr;
  LandmarkFeed* feed_ = nullptr;
  // Pupils from the frame the landmarks came from, right after Detect (the image is only
  // valid until the next read; the pupils travel in Landmarks from there).
  PupilLocator pupils_;

  RigSolverBinding binding_;
  ContractionSolver solver_;
  std::unique_ptr<uint8_t[]> arena_bytes_;
  std::unique_ptr<Arena> arena_;
  Deformer deformer_;
  std::unique_ptr<float[]> deformed_storage_;  // [V*3]
  float* deformed_ = nullptr;
  float points3d_[kNum3dLandmarks * 3] = {};  // deformed iBUG points, model frame
  int ibug_vertex_[kNum3dLandmarks] = {};     // vertex of each iBUG point or -1

  // The rig's names for the sinks (arrays of pointers into the rig).
  StreamNames names_;
  std::unique_ptr<const char*[]> muscle_names_, expression_names_;
  std::unique_ptr<float[]> muscle_lo_, muscle_hi_;

  FrameSink* sinks_[kMaxSinks] = {};
  int num_sinks_ = 0;
  FrameStage* stages_[kMaxStages] = {};
  int num_stages_ = 0;
  bool sinks_want_image_ = false;
  uint64_t open_failures_ = 0;
  bool sinks_closed_ = false;
  bool prepared_ = false;
  // A sink's "reset tracking", for the stage running the detector.
  std::atomic<bool> reset_requested_{false};
  // RequestStop() was called.
  std::atomic<bool> stop_requested_{false};

  // Neutral calibration: frames collected at start, or asked for by a sink.
  std::unique_ptr<Landmarks[]> calib_frames_;
  int calib_capacity_ = 0;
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
  FrameThreadScheduling thread_sched_;
  double pace_base_s_ = -1;  // realtime: NowSeconds() - time_s of the first frame

  LogFn log_fn_ = nullptr;
  void* log_user_ = nullptr;
  FrameHook frame_hook_ = nullptr;
  void* frame_hook_user_ = nullptr;
  ThreadHook thread_hook_ = nullptr;
  // The log's lock and rate limiter (in the .cpp: <mutex> would bring <string> into
  // every board translation unit).
  struct LogLimiter;
  std::unique_ptr<LogLimiter> log_limiter_;

  std::unique_ptr<Pipelined> pipe_;  // threads == 2
};

}  // namespace myoface::pipeline

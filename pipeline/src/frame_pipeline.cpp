// FramePipeline: see frame_pipeline.h. The pipelined mode is in pipelined_run.cpp.
#include "myoface/pipeline/frame_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <thread>

#include "pipelined_frame.h"

namespace myoface::pipeline {

namespace {

double UnixNow() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

}  // namespace

struct FramePipeline::LogLimiter {
  std::mutex mutex;
  double last_s = 0;
  uint64_t suppressed = 0;
};

FramePipeline::FramePipeline()
    : times_(std::make_unique<StageTimes>()), log_limiter_(std::make_unique<LogLimiter>()) {}
FramePipeline::~FramePipeline() = default;

void FramePipeline::Log(const char* fmt, ...) {
  if (!log_fn_) return;
  // Rate limit: at most 5 lines per second once running; the number suppressed is said
  // with the next line that gets through. Both pipeline stages log; the lock keeps the
  // limiter's state consistent (a std::mutex lock does not allocate).
  LogLimiter& lim = *log_limiter_;
  std::lock_guard<std::mutex> lock(lim.mutex);
  const double now = NowSeconds();
  if (prepared_ && now - lim.last_s < 0.2) {
    ++lim.suppressed;
    return;
  }
  lim.last_s = now;
  char line[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(line, sizeof(line), fmt, ap);
  va_end(ap);
  if (lim.suppressed) {
    char with[600];
    std::snprintf(with, sizeof with, "%s (%llu similar messages suppressed)", line,
                  static_cast<unsigned long long>(lim.suppressed));
    lim.suppressed = 0;
    log_fn_(log_user_, with);
  } else {
    log_fn_(log_user_, line);
  }
}

Status FramePipeline::Init(const Rig& rig, const PipelineConfig& config, FrameSource* source,
                           LandmarkDetector* detector, LandmarkFeed* feed) {
  if (rig_) return Status::Error(StatusCode::kInternal, "pipeline: Init called twice");
  if ((feed == nullptr) == (source == nullptr || detector == nullptr))
    return Status::Error(StatusCode::kInvalidArgument,
                         "pipeline: give a frame source and a landmark detector, or a landmark "
                         "feed");
  if (config.threads != 1 && config.threads != 2)
    return Status::Error(StatusCode::kInvalidArgument, "pipeline: threads is %d (1 or 2)",
                         config.threads);
  if (config.max_width <= 0 || config.max_height <= 0)
    return Status::Error(StatusCode::kInvalidArgument, "pipeline: max frame size %dx%d",
                         config.max_width, config.max_height);
  if (config.calibrate_neutral_frames < 0 || config.requested_calibration_frames < 0)
    return Status::Error(StatusCode::kInvalidArgument, "pipeline: negative calibration frames");
  config_ = config;
  rig_ = &rig;
  source_ = source;
  detector_ = detector;
  feed_ = feed;

  // --- runtime: arena for the solver binding and the deformer -----------------------
  // Each ArenaBytes is measured from its own Init at the worst start address, so the sum
  // is exact for the two sharing one arena: no slack to keep equal by hand.
  const std::size_t arena_size = RigSolverBinding::ArenaBytes(rig) + Deformer::ArenaBytes(rig);
  arena_bytes_ = std::make_unique<uint8_t[]>(arena_size);
  arena_ = std::make_unique<Arena>(arena_bytes_.get(), arena_size);
  MYOFACE_RETURN_IF_ERROR(binding_.Init(rig, arena_.get()));
  MYOFACE_RETURN_IF_ERROR(deformer_.Init(rig, arena_.get()));
  const std::size_t nv3 = static_cast<std::size_t>(rig.num_vertices()) * 3;
  deformed_storage_ = std::make_unique<float[]>(nv3);
  deformed_ = deformed_storage_.get();
  std::copy(rig.neutral_xyz(), rig.neutral_xyz() + nv3, deformed_);
  std::fill(ibug_vertex_, ibug_vertex_ + kNum3dLandmarks, -1);
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    const int ib = rig.feature_point(k).ibug;
    if (ib >= 0 && ib < kNum3dLandmarks)
      ibug_vertex_[ib] = static_cast<int>(rig.feature_point(k).vertex);
  }

  // --- solver --------------------------------------------------------------------
  MYOFACE_RETURN_IF_ERROR(solver_.Init(binding_.model(), config_.solver));
  if (config_.calibration) {
    calibration_ = *config_.calibration;
    config_.calibration = nullptr;  // the copy is ours; the caller's may go
    const Status st = solver_.SetCalibration(calibration_);
    if (!st.ok()) return Status::Error(st.code(), "%s: %s", config_.calibration_name, st.message());
    calib_done_ = true;
  }
  calib_capacity_ =
      std::max(config_.calibrate_neutral_frames, config_.requested_calibration_frames);
  if (calib_capacity_ > 0)
    calib_frames_ = std::make_unique<Landmarks[]>(static_cast<std::size_t>(calib_capacity_));
  calib_target_ = config_.calibrate_neutral_frames;
  if (calib_target_ <= 0) calib_done_ = true;

  // --- the names the sinks are built from ---------------------------------------------
  const int nm = rig.num_muscles(), ne = rig.num_expressions();
  muscle_names_ = std::make_unique<const char*[]>(static_cast<std::size_t>(std::max(1, nm)));
  muscle_lo_ = std::make_unique<float[]>(static_cast<std::size_t>(std::max(1, nm)));
  muscle_hi_ = std::make_unique<float[]>(static_cast<std::size_t>(std::max(1, nm)));
  expression_names_ = std::make_unique<const char*[]>(static_cast<std::size_t>(std::max(1, ne)));
  for (int m = 0; m < nm; ++m) {
    muscle_names_[m] = rig.muscle(m).name;
    muscle_lo_[m] = rig.muscle(m).range_lo;
    muscle_hi_[m] = rig.muscle(m).range_hi;
  }
  for (int e = 0; e < ne; ++e) expression_names_[e] = rig.expression(e).name;
  names_ = StreamNames();
  names_.rig_name = rig.name();
  names_.num_muscles = nm;
  names_.muscle_names = muscle_names_.get();
  names_.num_expressions = ne;
  names_.expression_names = expression_names_.get();
  names_.muscle_range_lo = muscle_lo_.get();
  names_.muscle_range_hi = muscle_hi_.get();

  // --- input ----------------------------------------------------------------------
  if (source_) {
    MYOFACE_RETURN_IF_ERROR(source_->Open());
    MYOFACE_RETURN_IF_ERROR(detector_->Init(config_.max_width, config_.max_height));
  }
  return Status::Ok();
}

Status FramePipeline::AddSink(FrameSink* sink) {
  if (!rig_ || prepared_)
    return Status::Error(StatusCode::kInternal, "pipeline: AddSink after Init, before Prepare");
  if (sink == nullptr) return Status::Error(StatusCode::kInvalidArgument, "pipeline: null sink");
  if (num_sinks_ >= kMaxSinks)
    return Status::Error(StatusCode::kOutOfMemory,
                         "pipeline: more than %d outputs (kMaxSinks); %s not added", kMaxSinks,
                         sink->name());
  sinks_[num_sinks_++] = sink;
  return Status::Ok();
}

Status FramePipeline::AddStage(FrameStage* stage) {
  if (!rig_ || prepared_)
    return Status::Error(StatusCode::kInternal, "pipeline: AddStage after Init, before Prepare");
  if (stage == nullptr) return Status::Error(StatusCode::kInvalidArgument, "pipeline: null stage");
  if (num_stages_ >= kMaxStages)
    return Status::Error(StatusCode::kOutOfMemory, "pipeline: more than %d stages (kMaxStages)",
                         kMaxStages);
  stages_[num_stages_++] = stage;
  return Status::Ok();
}

Status FramePipeline::Prepare() {
  if (!rig_) return Status::Error(StatusCode::kInternal, "pipeline: Prepare before Init");
  if (prepared_) return Status::Ok();
  for (int i = 0; i < num_sinks_; ++i)
    sinks_want_image_ = sinks_want_image_ || sinks_[i]->wants_image();
  counters_.file_errors = OutputErrors();
  if (config_.threads == 2) MYOFACE_RETURN_IF_ERROR(PreparePipelined());
  prepared_ = true;  // from here on, log lines are rate-limited
  return Status::Ok();
}

void FramePipeline::CloseSinks() {
  if (sinks_closed_) return;
  sinks_closed_ = true;
  // A failure here was already logged by the sink when it happened and is in its
  // counters (OutputErrors), so the statuses add nothing.
  for (int i = 0; i < num_sinks_; ++i) (void)sinks_[i]->Close();
}

uint64_t FramePipeline::OutputErrors() const {
  // What a file output lost counts; a network send that failed does not.
  uint64_t e = open_failures_;
  for (int i = 0; i < num_sinks_; ++i)
    if (sinks_[i]->kind() == SinkKind::kFile) e += sinks_[i]->counters().errors;
  return e;
}

FramePipeline::StepResult FramePipeline::ReadAndDetect(GrayView* view, Landmarks* lm,
                                                       RunCounters* c, double* t_capture,
                                                       double* t_read, double* t_lmk) {
  double t0 = NowSeconds();
  *t_capture = t0;
  Status why;
  if (feed_) {
    const FrameResult r = feed_->Next(lm, &why);
    *t_read = NowSeconds() - t0;
    *t_lmk = 0;
    switch (r) {
      case FrameResult::kFrame:
        break;
      case FrameResult::kEnd:
        return StepResult::kEnd;
      case FrameResult::kSkipped:
        ++c->skipped;
        Log("%s: %s", feed_->Describe(), why.message());
        return StepResult::kNoFrame;
      case FrameResult::kRetry:
        return StepResult::kNoFrame;
      case FrameResult::kFatal:
        end_status_ = why;
        return StepResult::kError;
    }
    ++c->frames;
    if (Pace(lm->time_s)) *t_capture = NowSeconds();
    return StepResult::kFrame;
  }
  const FrameResult r = source_->Next(view, &why);
  double t1 = NowSeconds();
  *t_read = t1 - t0;
  switch (r) {
    case FrameResult::kFrame:
      break;
    case FrameResult::kEnd:
      return StepResult::kEnd;
    case FrameResult::kSkipped:
      ++c->skipped;
      Log("%s: %s", source_->Describe(), why.message());
      return StepResult::kNoFrame;
    case FrameResult::kRetry:
      return StepResult::kNoFrame;
    case FrameResult::kFatal:
      end_status_ = why;
      // A file is not a camera: reopening a Y4M that lost sync replayed it for ever (the
      // reopen succeeds, so retry_max never counted). Only a camera is reopened.
      return config_.fatal_ends_run ? StepResult::kError : StepResult::kLost;
  }
  ++c->frames;
  // When the frame was captured, as far as this process can tell: a live source's Next()
  // waits for the frame to happen, so it exists from Next()'s return on; a paced file's
  // frame "happens" when the pacing releases it; an unpaced file's frame existed all along
  // and its read is part of its latency. (Measured from the start of a waiting Next(),
  // --realtime or a camera reported about a frame period of latency that was the wait for
  // the frame, not a queue.)
  if (source_->live()) *t_capture = t1;
  if (Pace(view->time_s)) *t_capture = NowSeconds();
  // A sink's "reset tracking" (set on the emitting thread, acted on here, where the
  // detector runs).
  if (reset_requested_.exchange(false, std::memory_order_acq_rel)) detector_->Reset();
  t1 = NowSeconds();  // the pacing wait is not landmark time
  const Status st = detector_->Detect(*view, lm);
  *t_lmk = NowSeconds() - t1;
  if (!st.ok()) {
    Log("frame %llu: landmarks: %s", static_cast<unsigned long long>(view->frame), st.message());
    lm->success = false;
  }
  // Eyes: the pupil centres in this image, in the eye regions the landmarks give.
  pupils_.Locate(*view, lm);
  lm->frame = view->frame;
  lm->time_s = view->time_s;
  return StepResult::kFrame;
}

bool FramePipeline::Pace(double frame_time_s) {
  // Realtime: hand a file's frames on no sooner than their time stamps say (relative to
  // the first one), as a camera would, e.g. to rehearse a live set-up from a recording.
  if (!config_.realtime || !std::isfinite(frame_time_s)) return false;
  const double now = NowSeconds();
  if (pace_base_s_ < 0) pace_base_s_ = now - frame_time_s;
  const double wait = pace_base_s_ + frame_time_s - now;
  // A time stamp far ahead (a corrupt or looping clip) must not stall the run: at most 1 s.
  if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 1.0)));
  return true;
}

void FramePipeline::HandleSinkRequests(uint32_t req) {
  if ((req & kSinkRequestCalibrate) && config_.requested_calibration_frames > 0) {
    calib_target_ = config_.requested_calibration_frames;  // (re)start: a fresh window
    calib_collected_ = 0;
    calib_done_ = false;
    Log("calibrating the neutral face from the next %d frames with a face", calib_target_);
  }
  if (req & kSinkRequestResetTracking) reset_requested_.store(true, std::memory_order_release);
}

void FramePipeline::MaybeCalibrate() {
  if (calib_done_ || calib_capacity_ == 0 || !landmarks_.success) return;
  calib_frames_[static_cast<std::size_t>(calib_collected_++)] = landmarks_;
  if (calib_collected_ < calib_target_) return;
  // One-off set-up work at the end of the calibration window (not a per-frame cost).
  Status st = solver_.CalibrateNeutral(calib_frames_.get(), calib_collected_, &calibration_);
  if (st.ok()) st = solver_.SetCalibration(calibration_);
  if (st.ok()) {
    Log("calibrated the neutral face from %d frames", calib_collected_);
  } else {
    Log("neutral calibration failed (%s); continuing with the model neutral", st.message());
  }
  calib_done_ = true;
}

void FramePipeline::SolveAndEmit(double t0, double t_read, double t_lmk, double t_queue) {
  if (landmarks_.success) {
    ++counters_.faces;
    if (landmarks_.tracked) ++counters_.tracked;
  }
  MaybeCalibrate();
  const double t2 = NowSeconds();
  const Status st = solver_.Solve(landmarks_, &state_);
  if (!st.ok()) {
    Log("solver: %s", st.message());
    state_.valid = false;
  }
  if (state_.valid) {
    ++counters_.solved;
    last_valid_ = state_;
  } else if (landmarks_.success) {
    ++counters_.invalid;
  }
  const double t3 = NowSeconds();
  // The solver holds the last valid state and decays it to neutral; the mesh follows
  // what is streamed, so a lost face relaxes smoothly instead of freezing.
  const Status ds = deformer_.Deform(state_.contraction, deformed_);
  if (!ds.ok()) Log("deform: %s", ds.message());
  for (int k = 0; k < kNum3dLandmarks; ++k) {
    const int v = ibug_vertex_[k];
    for (int a = 0; a < 3; ++a)
      points3d_[k * 3 + a] = v >= 0 ? deformed_[static_cast<std::size_t>(v) * 3 + a] : 0.0f;
  }
  const double t4 = NowSeconds();

  StreamFrame frame;
  frame.state = &state_;
  frame.landmarks = &landmarks_;
  frame.points3d_model = points3d_;
  frame.unix_time_s = UnixNow();
  frame.image = feed_ ? nullptr : &view_;
  frame.deformed_xyz = deformed_;
  frame.num_vertices = rig_->num_vertices();
  frame.capture_time_s = t0;
  frame.calibration_frames_left = calib_done_ ? 0 : calib_target_ - calib_collected_;
  for (int i = 0; i < num_stages_; ++i) stages_[i]->Process(&frame);
  uint64_t packets = 0, send_errors = 0, file_errors = open_failures_;
  uint32_t requests = 0;
  for (int i = 0; i < num_sinks_; ++i) {
    FrameSink* sink = sinks_[i];
    const Status ss = sink->Consume(frame);
    if (!ss.ok()) Log("%s: %s", sink->name(), ss.message());
    requests |= sink->TakeRequests();
    const SinkCounters sc = sink->counters();
    if (sink->kind() == SinkKind::kNetwork) {
      packets += sc.units;
      send_errors += sc.errors;
    } else if (sink->kind() == SinkKind::kFile) {
      file_errors += sc.errors;
    }
  }
  counters_.packets = packets;
  counters_.send_errors = send_errors;
  counters_.file_errors = file_errors;
  if (requests != 0) HandleSinkRequests(requests);
  const double t5 = NowSeconds();
  times_->Add(kRead, t_read);
  times_->Add(kLandmarks, t_lmk);
  times_->Add(kSolve, t3 - t2);
  times_->Add(kDeform, t4 - t3);
  times_->Add(kSinks, t5 - t4);
  times_->Add(kQueue, t_queue);
  times_->Add(kTotal, t5 - t0);
}

bool FramePipeline::ReopenSource(const StopFlag& stopped, RunCounters* c) {
  if (config_.stop_on_source_loss) {
    Log("%s lost: %s; stopping (run.on_source_loss = stop)", source_->Describe(),
        end_status_.message());
    return false;
  }
  double backoff = config_.retry_backoff_s;
  for (int attempt = 1; attempt <= config_.retry_max; ++attempt) {
    source_->Close();
    Log("%s lost: %s; retry %d/%d in %.1f s", source_->Describe(), end_status_.message(), attempt,
        config_.retry_max, backoff);
    const double until = NowSeconds() + backoff;
    while (NowSeconds() < until) {
      if (stopped()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ++c->source_retries;
    const Status st = source_->Open();
    if (st.ok()) {
      detector_->Reset();
      Log("%s reopened", source_->Describe());
      return true;
    }
    end_status_ = st;
    backoff = std::min(backoff * 2, 8.0);
  }
  Log("%s: giving up after %d retries", source_->Describe(), config_.retry_max);
  return false;
}

void FramePipeline::FrameDone(bool final) {
  if (frame_hook_) frame_hook_(frame_hook_user_, final);
}

FramePipeline::StepResult FramePipeline::Step() {
  double t0 = 0, t_read = 0, t_lmk = 0;
  const StepResult s = ReadAndDetect(&view_, &landmarks_, &counters_, &t0, &t_read, &t_lmk);
  if (s == StepResult::kFrame) SolveAndEmit(t0, t_read, t_lmk, 0.0);
  return s;
}

RunEnd FramePipeline::Run(volatile std::sig_atomic_t* stop) {
  if (!prepared_) {
    end_status_ = Status::Error(StatusCode::kInternal, "pipeline: Run before Prepare");
    return RunEnd::kError;
  }
  const RunEnd end = config_.threads == 2 ? RunPipelined(stop) : RunSingle(stop);
  if (detector_) {
    counters_.detections = detector_->detections();
    counters_.detections_ahead = detector_->detections_ahead();
  }
  return end;
}

void FramePipeline::RequestStop() {
  stop_requested_.store(true, std::memory_order_release);
  if (source_) source_->RequestStop();
  if (feed_) feed_->RequestStop();
}

RunEnd FramePipeline::RunSingle(volatile std::sig_atomic_t* stop) {
  // The read is on this thread, but the signal handler may run on any other that does not
  // block the signal (a library's), so no EINTR need reach the read: the source looks at
  // the flag itself between its waits.
  if (source_) source_->WatchStopFlag(stop);
  if (feed_) feed_->WatchStopFlag(stop);
  const StopFlag stopped{stop, &stop_requested_};
  for (;;) {
    if (stopped()) {
      FrameDone(true);
      return RunEnd::kSignal;
    }
    if (config_.max_frames > 0 && counters_.frames >= static_cast<uint64_t>(config_.max_frames)) {
      FrameDone(true);
      return RunEnd::kMaxFrames;
    }
    const StepResult s = Step();
    if (s == StepResult::kEnd) {
      FrameDone(true);
      // A read that waited for input ends as the input does when a stop comes.
      return stopped() ? RunEnd::kSignal : RunEnd::kInputEnded;
    }
    if (s == StepResult::kError) {
      FrameDone(true);
      return RunEnd::kError;
    }
    if (s == StepResult::kLost) {
      if (!ReopenSource(stopped, &counters_)) {
        FrameDone(true);
        return stopped() ? RunEnd::kSignal : RunEnd::kSourceLost;
      }
      continue;
    }
    if (s == StepResult::kNoFrame) continue;
    FrameDone(false);
  }
}

}  // namespace myoface::pipeline

#include "run_loop.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <ctime>
#include <string>
#include <thread>

#include "detect_ahead_stage.h"
#include "file_sinks.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/input/landmark_csv.h"
#include "myoface/platform/input/landmark_pts.h"
#include "myoface/platform/sinks/udp_stream_sink.h"
#include "myoface/runtime/whole_file.h"
#include "pipelined_frame.h"
#include "myoface/platform/http/live_page_sink.h"
#include "preview_writer.h"

namespace myoface::run {

using namespace myoface::platform;

namespace {

bool EndsWith(const std::string& s, const char* suffix) {
  std::size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i]) return false;
  return true;
}

double UnixNow() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// The source and detector settings of a run: the main reader and the detect-ahead
// stage's second reader are made from the same ones, so they deliver the same frames and
// detect them the same way.
FrameSourceOptions SourceOptions(const RunOptions& o) {
  FrameSourceOptions fo;
  fo.max_width = o.max_width;
  fo.max_height = o.max_height;
  fo.width = o.camera_width;
  fo.height = o.camera_height;
  fo.fps = o.camera_fps;
  return fo;
}

DlibDetectorOptions DetectorOptions(const RunOptions& o) {
  DlibDetectorOptions d;
  if (!o.dlib_model.empty()) d.model_path = o.dlib_model;  // else the default model
  d.redetect_every = o.redetect_every;
  return d;
}

}  // namespace

/// Landmarks from a file instead of a detector: a CSV sequence or one .pts frame.
class RunLoop::LandmarkFeed {
 public:
  explicit LandmarkFeed(std::string path) : path_(std::move(path)), csv_(path_) {}
  Status Open() {
    if (EndsWith(path_, ".pts")) {
      pts_ = true;
      MYOFACE_RETURN_IF_ERROR(ReadPts(path_.c_str(), &pts_frame_));
      pts_frame_.success = true;
      return Status::Ok();
    }
    return csv_.Open();
  }
  FrameResult Next(Landmarks* out, Status* why) {
    if (pts_) {
      if (pts_served_) return FrameResult::kEnd;
      pts_served_ = true;
      *out = pts_frame_;
      return FrameResult::kFrame;
    }
    return csv_.Next(out, why);
  }
  const char* path() const { return path_.c_str(); }

 private:
  std::string path_;
  LandmarkCsvSource csv_;
  bool pts_ = false;
  bool pts_served_ = false;
  Landmarks pts_frame_;
};

RunLoop::RunLoop() : times_(std::make_unique<StageTimes>()) {}
RunLoop::~RunLoop() {
  if (source_) source_->Close();
}

void RunLoop::LogAlways(const char* line) {
  std::lock_guard<std::mutex> lock(log_mutex_);
  if (tty_ && !opts_.quiet) std::fputs("\r\033[K", stderr);
  std::fprintf(stderr, "myoface: %s\n", line);
}

void RunLoop::LogAlwaysThunk(void* self, const char* line) {
  static_cast<RunLoop*>(self)->LogAlways(line);
}

void RunLoop::CloseOutputs() {
  if (outputs_closed_) return;
  outputs_closed_ = true;
  // A failure here was already logged by the sink when it happened and is in its
  // counters (OutputErrors), so the statuses add nothing.
  for (auto& sink : sinks_) (void)sink->Close();
}

uint64_t RunLoop::OutputErrors() const {
  // What a file output lost counts (exit status 1); a network send that failed does not.
  uint64_t e = open_failures_;
  for (const auto& sink : sinks_)
    if (sink->kind() == SinkKind::kFile) e += sink->counters().errors;
  return e;
}

void RunLoop::Log(const char* fmt, ...) {
  // Rate limit: a broken input must not flood a board's journal. At most 5 lines per
  // second; the number suppressed is reported with the next line that gets through.
  // Both pipeline stages log; the lock keeps the rate limiter's state consistent (a
  // std::mutex lock does not allocate).
  std::lock_guard<std::mutex> lock(log_mutex_);
  double now = NowSeconds();
  if (running_ && now - last_log_s_ < 0.2) {
    ++suppressed_logs_;
    return;
  }
  last_log_s_ = now;
  char line[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(line, sizeof(line), fmt, ap);
  va_end(ap);
  if (tty_ && !opts_.quiet) std::fputs("\r\033[K", stderr);
  if (suppressed_logs_) {
    std::fprintf(stderr, "myoface: %s (%llu similar messages suppressed)\n", line,
                 static_cast<unsigned long long>(suppressed_logs_));
    suppressed_logs_ = 0;
  } else {
    std::fprintf(stderr, "myoface: %s\n", line);
  }
}

Status RunLoop::Init(const RunOptions& options, const Rig& rig,
                     std::unique_ptr<FrameSource> source,
                     std::unique_ptr<LandmarkDetector> detector) {
  opts_ = options;
  rig_ = &rig;
  const bool injected_source = source != nullptr;
  tty_ = isatty(STDERR_FILENO) != 0;
  MYOFACE_RETURN_IF_ERROR(ValidateRunOptions(opts_));

  // --- runtime: arena for the solver binding and the deformer -----------------------
  std::size_t arena_size = RigSolverBinding::ArenaBytes(rig) + Deformer::ArenaBytes(rig) + 256;
  arena_bytes_.assign(arena_size, 0);
  arena_ = std::make_unique<Arena>(arena_bytes_.data(), arena_bytes_.size());
  MYOFACE_RETURN_IF_ERROR(binding_.Init(rig, arena_.get()));
  MYOFACE_RETURN_IF_ERROR(deformer_.Init(rig, arena_.get()));
  deformed_.assign(static_cast<std::size_t>(rig.num_vertices()) * 3, 0.0f);
  std::copy(rig.neutral_xyz(), rig.neutral_xyz() + deformed_.size(), deformed_.begin());
  ibug_vertex_.assign(68, -1);
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    int ib = rig.feature_point(k).ibug;
    if (ib >= 0 && ib < 68) ibug_vertex_[ib] = static_cast<int>(rig.feature_point(k).vertex);
  }
  points3d_.assign(68 * 3, 0.0f);

  // --- solver --------------------------------------------------------------------
  SolverConfig sc;
  sc.method = opts_.method;
  sc.smoothing.enabled = opts_.smoothing;
  sc.smoothing.min_cutoff_hz = opts_.min_cutoff;
  sc.smoothing.beta = opts_.beta;
  sc.hold_time_s = opts_.hold_seconds;
  MYOFACE_RETURN_IF_ERROR(solver_.Init(binding_.model(), sc));
  if (!opts_.calibration.empty()) {
    std::string text;
    Status read = ReadWholeFile(opts_.calibration, kMaxCalibrationTextBytes, &text);
    if (!read.ok()) return Status::Error(read.code(), "calibration file %s", read.message());
    PersonCalibration cal;
    Status st = ParseCalibration(text.data(), text.size(), &cal);
    if (!st.ok())
      return Status::Error(st.code(), "calibration file %s: %s", opts_.calibration.c_str(),
                           st.message());
    st = solver_.SetCalibration(cal);
    if (!st.ok())
      return Status::Error(st.code(), "calibration file %s: %s", opts_.calibration.c_str(),
                           st.message());
    calib_done_ = true;
  }
  const int calib_capacity = std::max(opts_.calibrate_neutral,
                                      opts_.http_listen.empty() ? 0 : opts_.http_calibrate_frames);
  if (calib_capacity > 0) calib_frames_.resize(static_cast<std::size_t>(calib_capacity));
  calib_target_ = opts_.calibrate_neutral;
  if (calib_target_ <= 0) calib_done_ = true;

  // --- names for the sinks --------------------------------------------------------
  for (int m = 0; m < rig.num_muscles(); ++m) {
    muscle_names_.push_back(rig.muscle(m).name);
    muscle_lo_.push_back(rig.muscle(m).range_lo);
    muscle_hi_.push_back(rig.muscle(m).range_hi);
  }
  for (int e = 0; e < rig.num_expressions(); ++e)
    expression_names_.push_back(rig.expression(e).name);
  StreamNames names;
  names.rig_name = rig.name();
  names.num_muscles = rig.num_muscles();
  names.muscle_names = muscle_names_.data();
  names.num_expressions = rig.num_expressions();
  names.expression_names = expression_names_.data();
  names.muscle_range_lo = muscle_lo_.data();
  names.muscle_range_hi = muscle_hi_.data();
  MYOFACE_RETURN_IF_ERROR(retarget_.Init(names));

  // --- input ----------------------------------------------------------------------
  if (!opts_.landmarks.empty()) {
    feed_ = std::make_unique<LandmarkFeed>(opts_.landmarks);
    MYOFACE_RETURN_IF_ERROR(feed_->Open());
  } else {
    if (source) {
      source_ = std::move(source);
    } else {
      // --input and --camera share the platform's source syntax (frame_source_factory.h).
      std::string spec = !opts_.input.empty() ? opts_.input : "camera:" + opts_.camera;
      source_ = MakeFrameSource(spec, SourceOptions(opts_));
      if (!source_)
        return Status::Error(StatusCode::kUnavailable,
                             "%s: this build has no camera support (libcamera); give --input "
                             "FILE or --landmarks FILE",
                             spec.c_str());
    }
    source_is_file_ = !opts_.input.empty() && !IsCameraSpec(opts_.input);
    MYOFACE_RETURN_IF_ERROR(source_->Open());
    if (detector) {
      detector_ = std::move(detector);
    } else {
      if (!DlibSupportBuiltIn())
        return Status::Error(StatusCode::kUnavailable,
                             "this build has no landmark detector (dlib); give --landmarks FILE");
      DlibDetectorOptions dopt = DetectorOptions(opts_);
      // A live source (camera, pipe) must never wait for a detection: the detector then
      // runs them on a thread of its own and reconciles them with its track.
      dopt.background_detection = opts_.detect_ahead && source_->live();
      auto dlib = std::make_unique<DlibLandmarkDetector>(dopt);
      dlib_ = dlib.get();
      detector_ = std::move(dlib);
    }
    MYOFACE_RETURN_IF_ERROR(detector_->Init(opts_.max_width, opts_.max_height));
  }

  // --- sinks ----------------------------------------------------------------------
  send_log_ = std::make_unique<sinks::SendErrorLog>();
  for (const UdpTarget& t : opts_.udp) {
    auto sink = std::make_unique<sinks::UdpStreamSink>();
    sinks::UdpSinkConfig cfg;
    cfg.protocol = t.protocol;
    std::string dest = t.host.find(':') != std::string::npos
                           ? "[" + t.host + "]:" + std::to_string(t.port)
                           : t.host + ":" + std::to_string(t.port);
    cfg.destination = dest.c_str();
    cfg.encoder.send_landmarks = opts_.send_landmarks;
    cfg.encoder.normalised_contractions = opts_.normalised_contractions;
    cfg.encoder.vmc_names = opts_.vmc_names;
    cfg.encoder.vmc_root_position = opts_.vmc_root_position;
    Status st = sink->Init(cfg, names, send_log_.get());
    if (!st.ok())
      return Status::Error(st.code(), "--udp %s (%s): %s", dest.c_str(), sinks::ProtocolName(t.protocol),
                           st.message());
    sinks_.push_back(std::move(sink));
  }
  // Each output's first failure is always printed (through the rate limiter, the second
  // output to fail on a full disk was never reported).
  open_failures_ += AddFileSinks(opts_, rig, names, &RunLoop::LogAlwaysThunk, this, &sinks_);
  if (!opts_.preview_dir.empty()) {
    auto preview = std::make_unique<PreviewWriter>();
    Status st = preview->Init(opts_.preview_dir, rig, opts_.max_width, opts_.max_height,
                              opts_.preview_every);
    if (st.ok()) {
      sinks_.push_back(std::move(preview));
    } else {
      // A preview that cannot be written must not stop the stream (robustness table).
      char line[600];
      std::snprintf(line, sizeof line, "--preview disabled: %s", st.message());
      LogAlways(line);
      ++open_failures_;
    }
  }

  // --- the live page -------------------------------------------------------------
  if (!opts_.http_listen.empty()) {
    http::LivePageOptions po;
    std::string host;
    int port = 0;
    MYOFACE_RETURN_IF_ERROR(ParseHostPort(opts_.http_listen, &host, &port, true));
    po.host = host;
    po.port = port;
    po.allow_remote = opts_.http_allow_remote;
    po.token = opts_.http_token;
    po.max_fps = opts_.http_fps;
    po.max_clients = opts_.http_max_clients;
    po.max_width = opts_.max_width;
    po.max_height = opts_.max_height;
    http::LivePageRig pr;
    pr.num_vertices = rig.num_vertices();
    pr.neutral_xyz = rig.neutral_xyz();
    pr.num_triangles = rig.num_triangles();
    pr.triangles = rig.triangles();
    pr.num_muscles = rig.num_muscles();
    pr.muscle_names = muscle_names_.data();
    pr.muscle_hi = muscle_hi_.data();  // the sinks' ranges, built above
    pr.num_expressions = rig.num_expressions();
    pr.expression_names = expression_names_.data();
    auto page = std::make_unique<http::LivePageSink>();
    // Not optional: a page that was asked for and cannot listen is an error at start.
    MYOFACE_RETURN_IF_ERROR(page->Start(po, pr));
    // The address with its token: what the user opens (also with --quiet, which would
    // otherwise leave a random token unknowable).
    std::fprintf(stderr, "myoface: live page: %s\n", page->url().c_str());
    sinks_.push_back(std::move(page));
  }
  for (const auto& sink : sinks_) sinks_want_image_ = sinks_want_image_ || sink->wants_image();
  counters_.file_errors = OutputErrors();

  // --- pipelined mode -------------------------------------------------------------
  if (opts_.threads >= 2) {
    pipe_ = std::make_unique<Pipeline>();
    if (sinks_want_image_) {
      for (std::size_t i = 0; i < kPipelineDepth; ++i)
        pipe_->ring.slot(i).pixels.assign(
            static_cast<std::size_t>(opts_.max_width) * static_cast<std::size_t>(opts_.max_height), 0);
    }
    // A camera keeps producing whether or not we keep up: drop. A file waits: lossless.
    drop_when_slow_ = !injected_source && opts_.input.empty() && opts_.landmarks.empty();
    // Detect ahead from a second reader of the same file (not stdin, not a camera: those
    // cannot be read twice). Without it the run still pipelines; say why once.
    if (opts_.detect_ahead && dlib_ && !injected_source && !opts_.input.empty() &&
        opts_.input != "-" && !IsCameraSpec(opts_.input)) {
      const DlibDetectorOptions dopt = DetectorOptions(opts_);  // the tracker's own
      ahead_ = std::make_unique<DetectAheadStage>();
      Status st = ahead_->Init(MakeFrameSource(opts_.input, SourceOptions(opts_)), opts_.max_width,
                               opts_.max_height, dopt.detect_max_width, dopt.detect_threshold);
      if (!st.ok()) {
        Log("detect-ahead off: %s", st.message());
        ahead_.reset();
      }
    }
  }
  start_s_ = last_status_s_ = NowSeconds();
  running_ = true;  // from here on, log lines are rate-limited
  return Status::Ok();
}

RunLoop::Step RunLoop::ReadAndDetect(GrayView* view, Landmarks* lm, RunCounters* c, double* t_capture,
                                     double* t_read, double* t_lmk) {
  double t0 = NowSeconds();
  *t_capture = t0;
  Status why;
  if (feed_) {
    FrameResult r = feed_->Next(lm, &why);
    *t_read = NowSeconds() - t0;
    *t_lmk = 0;
    switch (r) {
      case FrameResult::kFrame: break;
      case FrameResult::kEnd: return Step::kEnd;
      case FrameResult::kSkipped:
        ++c->skipped;
        Log("%s: %s", feed_->path(), why.message());
        return Step::kNoFrame;
      case FrameResult::kRetry: return Step::kNoFrame;
      case FrameResult::kFatal:
        end_status_ = why;
        return Step::kError;
    }
    // Landmark files keep their timing: the file's own frame numbers at --fps are the
    // solver's clock (they were renumbered 0..N-1, so a 33 000 s gap became 33 ms and
    // hold/decay never happened); a gap in the numbering is time that passed without a
    // face. A .pts file is frame 0.
    lm->time_s = static_cast<double>(lm->frame) / std::max(1.0, opts_.camera_fps);
    ++c->frames;
    if (Pace(lm->time_s)) *t_capture = NowSeconds();
    return Step::kFrame;
  }
  FrameResult r = source_->Next(view, &why);
  double t1 = NowSeconds();
  *t_read = t1 - t0;
  switch (r) {
    case FrameResult::kFrame: break;
    case FrameResult::kEnd: return Step::kEnd;
    case FrameResult::kSkipped:
      ++c->skipped;
      Log("%s: %s", source_->Describe(), why.message());
      return Step::kNoFrame;
    case FrameResult::kRetry: return Step::kNoFrame;
    case FrameResult::kFatal:
      end_status_ = why;
      // A file is not a camera: reopening a Y4M that lost sync replayed it for ever (the
      // reopen succeeds, so retry_max never counted). Only a camera is reopened.
      return source_is_file_ ? Step::kError : Step::kLost;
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
  // The live page's "reset tracking" (set on the emitting thread, acted on here, where
  // the detector runs).
  if (reset_requested_.exchange(false, std::memory_order_acq_rel)) detector_->Reset();
  t1 = NowSeconds();  // the pacing wait is not landmark time
  Status st = detector_->Detect(*view, lm);
  *t_lmk = NowSeconds() - t1;
  if (!st.ok()) {
    Log("frame %llu: landmarks: %s", static_cast<unsigned long long>(view->frame), st.message());
    lm->success = false;
  }
  // Eyes: the pupil centres in this image, in the eye regions the landmarks give.
  pupils_.Locate(*view, lm);
  lm->frame = view->frame;
  lm->time_s = view->time_s;
  return Step::kFrame;
}

bool RunLoop::Pace(double frame_time_s) {
  // --realtime: hand a file's frames on no sooner than their time stamps say (relative to
  // the first one), as a camera would, e.g. to rehearse a live set-up from a recording.
  if (!opts_.realtime || !std::isfinite(frame_time_s)) return false;
  const double now = NowSeconds();
  if (pace_base_s_ < 0) pace_base_s_ = now - frame_time_s;
  const double wait = pace_base_s_ + frame_time_s - now;
  // A time stamp far ahead (a corrupt or looping clip) must not stall the run: at most 1 s.
  if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 1.0)));
  return true;
}

void RunLoop::HandleSinkRequests(uint32_t req) {
  if (req & kSinkRequestCalibrate) {
    calib_target_ = opts_.http_calibrate_frames;  // (re)start: a fresh window of frames
    calib_collected_ = 0;
    calib_done_ = false;
    Log("calibrating the neutral face from the next %d frames with a face", calib_target_);
  }
  if (req & kSinkRequestResetTracking) reset_requested_.store(true, std::memory_order_release);
}

void RunLoop::MaybeCalibrate() {
  if (calib_done_ || calib_frames_.empty() || !landmarks_.success) return;
  calib_frames_[static_cast<std::size_t>(calib_collected_++)] = landmarks_;
  if (calib_collected_ < calib_target_) return;
  // One-off set-up work at the end of the calibration window (not a per-frame cost).
  PersonCalibration cal;
  Status st = solver_.CalibrateNeutral(calib_frames_.data(), calib_collected_, &cal);
  if (st.ok()) st = solver_.SetCalibration(cal);
  if (st.ok()) {
    Log("calibrated the neutral face from %d frames", calib_collected_);
  } else {
    Log("neutral calibration failed (%s); continuing with the model neutral", st.message());
  }
  calib_done_ = true;
}

void RunLoop::SolveAndEmit(double t0, double t_read, double t_lmk, double t_queue) {
  if (landmarks_.success) {
    ++counters_.faces;
    if (landmarks_.tracked) ++counters_.tracked;
  }
  MaybeCalibrate();
  double t2 = NowSeconds();
  Status st = solver_.Solve(landmarks_, &state_);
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
  double t3 = NowSeconds();
  // The solver holds the last valid state and decays it to neutral; the mesh follows
  // what is streamed, so a lost face relaxes smoothly instead of freezing.
  Status ds = deformer_.Deform(state_.contraction, deformed_.data());
  if (!ds.ok()) Log("deform: %s", ds.message());
  for (int k = 0; k < 68; ++k) {
    int v = ibug_vertex_[k];
    for (int a = 0; a < 3; ++a)
      points3d_[k * 3 + a] = v >= 0 ? deformed_[static_cast<std::size_t>(v) * 3 + a] : 0.0f;
  }
  double t4 = NowSeconds();

  StreamFrame frame;
  frame.state = &state_;
  frame.landmarks = &landmarks_;
  frame.points3d_model = points3d_.data();
  frame.unix_time_s = UnixNow();
  retarget_.Compute(state_, &receiver_);
  frame.receiver = &receiver_;
  frame.image = feed_ ? nullptr : &view_;
  frame.deformed_xyz = deformed_.data();
  frame.num_vertices = rig_->num_vertices();
  frame.capture_time_s = t0;
  frame.calibration_frames_left = calib_done_ ? 0 : calib_target_ - calib_collected_;
  uint64_t packets = 0, send_errors = 0, file_errors = open_failures_;
  uint32_t requests = 0;
  for (auto& sink : sinks_) {
    Status ss = sink->Consume(frame);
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
  double t5 = NowSeconds();
  times_->Add(kRead, t_read);
  times_->Add(kLandmarks, t_lmk);
  times_->Add(kSolve, t3 - t2);
  times_->Add(kDeform, t4 - t3);
  times_->Add(kSinks, t5 - t4);
  times_->Add(kQueue, t_queue);
  times_->Add(kTotal, t5 - t0);
}

bool RunLoop::ReopenSource(const StopFlag& stopped, RunCounters* c) {
  if (opts_.on_source_loss == SourceLossPolicy::kStop) {
    Log("%s lost: %s; stopping (run.on_source_loss = stop)", source_->Describe(),
        end_status_.message());
    return false;
  }
  double backoff = opts_.retry_backoff_s;
  for (int attempt = 1; attempt <= opts_.retry_max; ++attempt) {
    source_->Close();
    Log("%s lost: %s; retry %d/%d in %.1f s", source_->Describe(), end_status_.message(),
        attempt, opts_.retry_max, backoff);
    double until = NowSeconds() + backoff;
    while (NowSeconds() < until) {
      if (stopped()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ++c->source_retries;
    Status st = source_->Open();
    if (st.ok()) {
      detector_->Reset();
      Log("%s reopened", source_->Describe());
      return true;
    }
    end_status_ = st;
    backoff = std::min(backoff * 2, 8.0);
  }
  Log("%s: giving up after %d retries", source_->Describe(), opts_.retry_max);
  return false;
}

void RunLoop::UpdateDetectorCounters() {
  if (!dlib_) return;
  counters_.detections = dlib_->stats().detections;
  counters_.detections_ahead = dlib_->stats().detections_ahead;
}

RunEnd RunLoop::Run(volatile std::sig_atomic_t* stop) {
  const RunEnd end = opts_.threads >= 2 ? RunPipelined(stop) : RunSingle(stop);
  UpdateDetectorCounters();
  return end;
}

RunEnd RunLoop::RunSingle(volatile std::sig_atomic_t* stop) {
  for (;;) {
    if (stop && *stop) {
      StatusLine(true);
      return RunEnd::kSignal;
    }
    if (opts_.max_frames > 0 && counters_.frames >= static_cast<uint64_t>(opts_.max_frames)) {
      StatusLine(true);
      return RunEnd::kMaxFrames;
    }
    double t0 = 0, t_read = 0, t_lmk = 0;
    Step s = ReadAndDetect(&view_, &landmarks_, &counters_, &t0, &t_read, &t_lmk);
    if (s == Step::kEnd) {
      StatusLine(true);
      return RunEnd::kInputEnded;
    }
    if (s == Step::kError) {
      StatusLine(true);
      return RunEnd::kError;
    }
    if (s == Step::kLost) {
      if (!ReopenSource(StopFlag{stop, nullptr}, &counters_)) {
        StatusLine(true);
        return (stop && *stop) ? RunEnd::kSignal : RunEnd::kSourceLost;
      }
      continue;
    }
    if (s == Step::kNoFrame) continue;
    SolveAndEmit(t0, t_read, t_lmk, 0.0);
    StatusLine(false);
  }
}

void RunLoop::StatusLine(bool final_line) {
  if (opts_.quiet) return;
  double now = NowSeconds();
  double interval = tty_ ? 0.25 : opts_.status_every_s;
  if (!final_line && now - last_status_s_ < interval) return;
  last_status_s_ = now;
  double elapsed = std::max(1e-9, now - start_s_);
  char line[400];
  std::snprintf(line, sizeof(line),
                "frame %llu  %.1f fps  read %.2f  lmk %.2f  solve %.3f  deform %.3f  send %.3f ms"
                "  face %s  packets %llu  send errors %llu",
                static_cast<unsigned long long>(counters_.frames), counters_.frames / elapsed,
                times_->ema(kRead) * 1e3, times_->ema(kLandmarks) * 1e3, times_->ema(kSolve) * 1e3,
                times_->ema(kDeform) * 1e3, times_->ema(kSinks) * 1e3,
                !landmarks_.success ? "none" : (landmarks_.tracked ? "tracked" : "detected"),
                static_cast<unsigned long long>(counters_.packets),
                static_cast<unsigned long long>(counters_.send_errors));
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s", line);
    if (final_line) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "myoface: %s\n", line);
  }
  std::fflush(stderr);
}

void RunLoop::PrintSummary(std::FILE* out) {
  CloseOutputs();  // flush, so the byte counts below are final
  std::fflush(stderr);
  double elapsed = std::max(1e-9, NowSeconds() - start_s_);
  std::fprintf(out, "summary: %llu frames in %.2f s (%.1f fps), face found on %llu (%llu tracked), "
               "solved %llu, rejected %llu, skipped %llu\n",
               static_cast<unsigned long long>(counters_.frames), elapsed,
               counters_.frames / elapsed, static_cast<unsigned long long>(counters_.faces),
               static_cast<unsigned long long>(counters_.tracked),
               static_cast<unsigned long long>(counters_.solved),
               static_cast<unsigned long long>(counters_.invalid),
               static_cast<unsigned long long>(counters_.skipped));
  std::fprintf(out, "latency per frame (ms):");
  for (int s = 0; s < kNumStages; ++s)
    std::fprintf(out, "  %s %.3f (p99 %.3f)", StageName(s), times_->Quantile(s, 0.5) * 1e3,
                 times_->Quantile(s, 0.99) * 1e3);
  std::fprintf(out, "\n");
  // "total" runs from the start of the frame read to the last datagram handed to the
  // kernel; in the pipelined mode it includes the wait in the ring.
  std::fprintf(out, "latency capture -> packet sent (ms): median %.3f, p99 %.3f, max %.3f; threads %d",
               times_->Quantile(kTotal, 0.5) * 1e3, times_->Quantile(kTotal, 0.99) * 1e3,
               times_->max(kTotal) * 1e3, opts_.threads >= 2 ? 2 : 1);
  if (opts_.threads >= 2)
    std::fprintf(out, " (%s when slow), dropped %llu", drop_when_slow_ ? "drop" : "back-pressure",
                 static_cast<unsigned long long>(counters_.dropped));
  std::fprintf(out, "\n");
  if (dlib_ && dlib_->background_detection()) {
    // Live source: every detection ran on the detector's own thread.
    const DlibDetectorStats& d = dlib_->stats();
    std::fprintf(out, "face detections: %llu, all on the detector's thread (asked %llu: "
                 "%llu found near the last face, %llu found nothing; %llu agreed with the track "
                 "and refreshed it, %llu restarted it; %llu doubtful tracked frames)\n",
                 static_cast<unsigned long long>(d.detections),
                 static_cast<unsigned long long>(d.searches),
                 static_cast<unsigned long long>(d.found_near),
                 static_cast<unsigned long long>(d.search_misses),
                 static_cast<unsigned long long>(d.refreshed),
                 static_cast<unsigned long long>(d.restarts),
                 static_cast<unsigned long long>(d.doubtful));
  } else if (dlib_) {
    std::fprintf(out, "face detections: %llu", static_cast<unsigned long long>(counters_.detections));
    if (ahead_) {
      const DetectAheadStats a = ahead_->stats();
      std::fprintf(out, ", %llu computed ahead (the stage detected %llu, passed %llu frames, "
                   "decoded %llu; the tracker waited for it %llu times)",
                   static_cast<unsigned long long>(counters_.detections_ahead),
                   static_cast<unsigned long long>(a.detections),
                   static_cast<unsigned long long>(a.frames_read),
                   static_cast<unsigned long long>(a.frames_decoded),
                   static_cast<unsigned long long>(a.waits));
      const Status why = ahead_->end_status();
      if (!why.ok()) std::fprintf(out, "; detect-ahead stopped: %s", why.message());
    }
    std::fprintf(out, "\n");
  }
  for (const auto& sink : sinks_) sink->PrintSummary(out);
  const FaceState& s = last_valid_;
  if (!s.valid) {
    std::fprintf(out, "no face was solved\n");
    return;
  }
  std::fprintf(out, "last face (frame %llu): yaw %.1f pitch %.1f roll %.1f deg, scale %.2f px/unit, "
               "fit residual %.2f px%s\n",
               static_cast<unsigned long long>(s.frame), s.pose.yaw_deg, s.pose.pitch_deg,
               s.pose.roll_deg, s.pose.scale, s.residual_px,
               s.calibrated ? ", calibrated neutral" : ", model neutral (uncalibrated)");
  const char* top = s.top_expression >= 0 && s.top_expression < rig_->num_expressions()
                        ? rig_->expression(s.top_expression).name
                        : "neutral";
  std::fprintf(out, "top expression: %s (confidence %.2f)\n", top, s.top_confidence);
  // Strongest muscles by contraction relative to range.
  int order[kMaxMuscles];
  int m = s.num_muscles;
  for (int i = 0; i < m; ++i) order[i] = i;
  auto rel = [&](int i) {
    const RigMuscle& mu = rig_->muscle(i);
    return s.contraction[i] / std::max(1e-6f, mu.range_hi - mu.range_lo);
  };
  std::sort(order, order + m, [&](int a, int b) { return rel(a) > rel(b); });
  std::fprintf(out, "strongest muscles:");
  for (int i = 0; i < std::min(m, 5); ++i)
    std::fprintf(out, "  %s %.2f", rig_->muscle(order[i]).name, s.contraction[order[i]]);
  std::fprintf(out, "\n");
}

}  // namespace myoface::run

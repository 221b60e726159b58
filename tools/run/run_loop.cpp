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
#include "myoface/platform/http/live_page_sink.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "myoface/platform/input/frame_source_factory.h"
#include "myoface/platform/input/landmark_csv.h"
#include "myoface/platform/input/landmark_pts.h"
#include "myoface/platform/sinks/udp_stream_sink.h"
#include "myoface/runtime/whole_file.h"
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
class RunLoop::LandmarkFeed final : public pipeline::LandmarkFeed {
 public:
  LandmarkFeed(std::string path, double fps) : path_(std::move(path)), fps_(fps), csv_(path_) {}
  Status Open() {
    if (EndsWith(path_, ".pts")) {
      pts_ = true;
      MYOFACE_RETURN_IF_ERROR(ReadPts(path_.c_str(), &pts_frame_));
      pts_frame_.success = true;
      return Status::Ok();
    }
    return csv_.Open();
  }
  FrameResult Next(Landmarks* out, Status* why) override {
    FrameResult r;
    if (pts_) {
      if (pts_served_) return FrameResult::kEnd;
      pts_served_ = true;
      *out = pts_frame_;
      r = FrameResult::kFrame;
    } else {
      r = csv_.Next(out, why);
    }
    // Landmark files keep their timing: the file's own frame numbers at --fps are the
    // solver's clock (they were renumbered 0..N-1, so a 33 000 s gap became 33 ms and
    // hold/decay never happened); a gap in the numbering is time that passed without a
    // face. A .pts file is frame 0.
    if (r == FrameResult::kFrame)
      out->time_s = static_cast<double>(out->frame) / std::max(1.0, fps_);
    return r;
  }
  const char* Describe() const override { return path_.c_str(); }
  void RequestStop() override { csv_.RequestStop(); }
  void WatchStopFlag(const volatile std::sig_atomic_t* flag) override { csv_.WatchStopFlag(flag); }

 private:
  std::string path_;
  double fps_;
  LandmarkCsvSource csv_;
  bool pts_ = false;
  bool pts_served_ = false;
  Landmarks pts_frame_;
};

RunLoop::RunLoop() = default;
RunLoop::~RunLoop() {
  if (source_) source_->Close();
}

void RunLoop::LogAlways(const char* line) {
  std::lock_guard<std::mutex> lock(log_mutex_);
  if (tty_ && !opts_.quiet) std::fputs("\r\033[K", stderr);
  std::fprintf(stderr, "myoface: %s\n", line);
}

void RunLoop::LogThunk(void* self, const char* line) {
  static_cast<RunLoop*>(self)->LogAlways(line);
}

void RunLoop::StatusThunk(void* self, bool final_line) {
  static_cast<RunLoop*>(self)->StatusLine(final_line);
}

Status RunLoop::Init(const RunOptions& options, const Rig& rig, std::unique_ptr<FrameSource> source,
                     std::unique_ptr<LandmarkDetector> detector) {
  opts_ = options;
  rig_ = &rig;
  const bool injected_source = source != nullptr;
  tty_ = isatty(STDERR_FILENO) != 0;
  MYOFACE_RETURN_IF_ERROR(ValidateRunOptions(opts_));
  // The pipeline's per-frame messages go through its rate limiter, then here.
  pipeline_.set_log(&RunLoop::LogThunk, this);

  PipelineConfig pc;
  pc.solver.method = opts_.method;
  pc.solver.smoothing.enabled = opts_.smoothing;
  pc.solver.smoothing.min_cutoff_hz = opts_.min_cutoff;
  pc.solver.smoothing.beta = opts_.beta;
  pc.solver.hold_time_s = opts_.hold_seconds;
  pc.threads = opts_.threads >= 2 ? 2 : 1;
  pc.max_frames = opts_.max_frames;
  pc.realtime = opts_.realtime;
  pc.rt_priority = opts_.rt_priority;
  pc.max_width = opts_.max_width;
  pc.max_height = opts_.max_height;
  pc.calibrate_neutral_frames = opts_.calibrate_neutral;
  pc.requested_calibration_frames = opts_.http_listen.empty() ? 0 : opts_.http_calibrate_frames;
  pc.stop_on_source_loss = opts_.on_source_loss == SourceLossPolicy::kStop;
  pc.retry_max = opts_.retry_max;
  pc.retry_backoff_s = opts_.retry_backoff_s;
  // A camera keeps producing whether or not we keep up: drop. A file waits: lossless.
  pc.drop_when_slow = !injected_source && opts_.input.empty() && opts_.landmarks.empty();
  PersonCalibration cal;
  std::string cal_name;
  if (!opts_.calibration.empty()) {
    std::string text;
    Status read = ReadWholeFile(opts_.calibration, kMaxCalibrationTextBytes, &text);
    if (!read.ok()) return Status::Error(read.code(), "calibration file %s", read.message());
    Status st = ParseCalibration(text.data(), text.size(), &cal);
    if (!st.ok())
      return Status::Error(st.code(), "calibration file %s: %s", opts_.calibration.c_str(),
                           st.message());
    cal_name = "calibration file " + opts_.calibration;
    pc.calibration = &cal;
    pc.calibration_name = cal_name.c_str();
  }

  // --- input ----------------------------------------------------------------------
  platform::DlibLandmarkDetector* dlib = nullptr;
  if (!opts_.landmarks.empty()) {
    feed_ = std::make_unique<LandmarkFeed>(opts_.landmarks, opts_.camera_fps);
    feed_->WatchStopFlag(stop_);  // an open waiting for a FIFO's header gives up on a stop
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
    // The pipeline opens the source: an open waiting for a FIFO's header gives up on a stop.
    source_->WatchStopFlag(stop_);
    pc.fatal_ends_run = !opts_.input.empty() && !IsCameraSpec(opts_.input);
    if (detector) {
      detector_ = std::move(detector);
    } else {
      if (!DlibSupportBuiltIn())
        return Status::Error(StatusCode::kUnavailable,
                             "this build has no landmark detector (dlib); give --landmarks FILE");
      DlibDetectorOptions dopt = DetectorOptions(opts_);
      // A live source (camera, pipe) must never wait for a detection: the detector then
      // runs them on a thread of its own and reconciles them with its track. (live() is
      // known before Open(): it is what the source is, not what it found.)
      dopt.background_detection = opts_.detect_ahead && source_->live();
      auto d = std::make_unique<DlibLandmarkDetector>(dopt);
      dlib = d.get();
      detector_ = std::move(d);
    }
  }
  // Opens the source and sizes the detector (before any output exists: a bad input
  // leaves no files behind).
  MYOFACE_RETURN_IF_ERROR(pipeline_.Init(rig, pc, source_.get(), detector_.get(), feed_.get()));
  const StreamNames& names = pipeline_.names();
  MYOFACE_RETURN_IF_ERROR(retarget_.Init(names));
  MYOFACE_RETURN_IF_ERROR(pipeline_.AddStage(&retarget_));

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
      return Status::Error(st.code(), "--udp %s (%s): %s", dest.c_str(),
                           sinks::ProtocolName(t.protocol), st.message());
    sinks_.push_back(std::move(sink));
  }
  // Each output's first failure is always printed (through the rate limiter, the second
  // output to fail on a full disk was never reported).
  uint64_t open_failures = AddFileSinks(opts_, rig, names, &RunLoop::LogThunk, this, &sinks_);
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
      ++open_failures;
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
    pr.muscle_names = names.muscle_names;
    pr.muscle_hi = names.muscle_range_hi;
    pr.num_expressions = rig.num_expressions();
    pr.expression_names = names.expression_names;
    auto page = std::make_unique<http::LivePageSink>();
    // Not optional: a page that was asked for and cannot listen is an error at start.
    MYOFACE_RETURN_IF_ERROR(page->Start(po, pr));
    // The address with its token: what the user opens (also with --quiet, which would
    // otherwise leave a random token unknowable).
    std::fprintf(stderr, "myoface: live page: %s\n", page->url().c_str());
    sinks_.push_back(std::move(page));
  }
  for (auto& sink : sinks_) MYOFACE_RETURN_IF_ERROR(pipeline_.AddSink(sink.get()));
  pipeline_.CountOpenFailures(open_failures);

  // --- pipelined mode: detections ahead -------------------------------------------
  // Detect ahead from a second reader of the same file (not stdin, a FIFO or a camera:
  // those are live and cannot be read twice). Without it the run still pipelines; say why
  // once.
  if (pc.threads == 2 && opts_.detect_ahead && dlib && !injected_source && !opts_.input.empty() &&
      !source_->live() && !IsCameraSpec(opts_.input)) {
    const DlibDetectorOptions dopt = DetectorOptions(opts_);  // the tracker's own
    ahead_ = std::make_unique<DetectAheadStage>();
    Status st = ahead_->Init(MakeFrameSource(opts_.input, SourceOptions(opts_)), opts_.max_width,
                             opts_.max_height, dopt.detect_max_width, dopt.detect_threshold);
    if (st.ok()) {
      dlib->attach_detection_ahead(ahead_.get());
    } else {
      char line[600];
      std::snprintf(line, sizeof line, "detect-ahead off: %s", st.message());
      LogAlways(line);
      ahead_.reset();
    }
  }
  MYOFACE_RETURN_IF_ERROR(pipeline_.Prepare());
  pipeline_.set_frame_hook(&RunLoop::StatusThunk, this);
  start_s_ = last_status_s_ = NowSeconds();
  return Status::Ok();
}

void RunLoop::StatusLine(bool final_line) {
  if (opts_.quiet) return;
  double now = NowSeconds();
  double interval = tty_ ? 0.25 : opts_.status_every_s;
  if (!final_line && now - last_status_s_ < interval) return;
  last_status_s_ = now;
  double elapsed = std::max(1e-9, now - start_s_);
  const RunCounters& c = pipeline_.counters();
  StageTimes& times = pipeline_.times();
  const Landmarks& lm = pipeline_.landmarks();
  char line[400];
  std::snprintf(
      line, sizeof(line),
      "frame %llu  %.1f fps  read %.2f  lmk %.2f  solve %.3f  deform %.3f  send %.3f ms"
      "  face %s  packets %llu  send errors %llu",
      static_cast<unsigned long long>(c.frames), c.frames / elapsed, times.ema(kRead) * 1e3,
      times.ema(kLandmarks) * 1e3, times.ema(kSolve) * 1e3, times.ema(kDeform) * 1e3,
      times.ema(kSinks) * 1e3, !lm.success ? "none" : (lm.tracked ? "tracked" : "detected"),
      static_cast<unsigned long long>(c.packets), static_cast<unsigned long long>(c.send_errors));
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
  const RunCounters& c = pipeline_.counters();
  StageTimes& times = pipeline_.times();
  double elapsed = std::max(1e-9, NowSeconds() - start_s_);
  std::fprintf(out,
               "summary: %llu frames in %.2f s (%.1f fps), face found on %llu (%llu tracked), "
               "solved %llu, rejected %llu, skipped %llu\n",
               static_cast<unsigned long long>(c.frames), elapsed, c.frames / elapsed,
               static_cast<unsigned long long>(c.faces), static_cast<unsigned long long>(c.tracked),
               static_cast<unsigned long long>(c.solved),
               static_cast<unsigned long long>(c.invalid),
               static_cast<unsigned long long>(c.skipped));
  std::fprintf(out, "latency per frame (ms):");
  for (int s = 0; s < kNumStages; ++s)
    std::fprintf(out, "  %s %.3f (p99 %.3f)", StageName(s), times.Quantile(s, 0.5) * 1e3,
                 times.Quantile(s, 0.99) * 1e3);
  std::fprintf(out, "\n");
  // "total" runs from the start of the frame read to the last datagram handed to the
  // kernel; in the pipelined mode it includes the wait in the ring.
  std::fprintf(out,
               "latency capture -> packet sent (ms): median %.3f, p99 %.3f, max %.3f; threads %d",
               times.Quantile(kTotal, 0.5) * 1e3, times.Quantile(kTotal, 0.99) * 1e3,
               times.max(kTotal) * 1e3, opts_.threads >= 2 ? 2 : 1);
  if (opts_.threads >= 2)
    std::fprintf(out, " (%s when slow), dropped %llu",
                 pipeline_.drop_when_slow() ? "drop" : "back-pressure",
                 static_cast<unsigned long long>(c.dropped));
  std::fprintf(out, "\n");
  if (detector_) detector_->PrintSummary(out);
  for (const auto& sink : sinks_) sink->PrintSummary(out);
  const FaceState& s = pipeline_.last_valid();
  if (!s.valid) {
    std::fprintf(out, "no face was solved\n");
    return;
  }
  std::fprintf(out,
               "last face (frame %llu): yaw %.1f pitch %.1f roll %.1f deg, scale %.2f px/unit, "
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

#include "myoface/platform/http/live_page_sink.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace myoface::http {
namespace {

double SteadySeconds() {  // the clock StreamFrame::capture_time_s is on
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace

Status LivePageSink::Start(const LivePageOptions& options, const LivePageRig& rig) {
  return server_.Start(options, rig);
}

Status LivePageSink::Consume(const StreamFrame& frame) {
  if (frame.state == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "live page: a frame without a FaceState");
  ++frames_;
  LiveSnapshot& p = snap_;
  const FaceState& s = *frame.state;
  p.frame = s.frame;
  const double now = SteadySeconds();
  if (last_s_ > 0 && now > last_s_) {
    const double fps = 1.0 / (now - last_s_);
    fps_ = fps_ > 0 ? 0.9 * fps_ + 0.1 * fps : fps;
  }
  last_s_ = now;
  p.fps = static_cast<float>(fps_);
  p.latency_ms = frame.capture_time_s > 0
                     ? static_cast<float>((now - frame.capture_time_s) * 1000.0)
                     : -1.0f;  // capture to this sink
  const Landmarks* lm = frame.landmarks;
  p.face = lm != nullptr && lm->success;
  p.tracked = lm != nullptr && lm->tracked;
  p.valid = s.valid;
  p.top_expression = s.top_expression;
  p.top_confidence = s.top_confidence;
  // A calibrated neutral says so in both fields.
  p.neutral = s.calibrated ? NeutralSource::kCalibrated : s.neutral_source;
  p.neutral_confidence = s.neutral_confidence;
  p.calibrating = frame.calibration_frames_left;
  p.yaw_deg = s.pose.yaw_deg;
  p.pitch_deg = s.pose.pitch_deg;
  p.roll_deg = s.pose.roll_deg;
  p.num_landmarks = 0;
  if (p.face) {
    const int n = std::min(lm->count, kMaxLandmarks);
    for (int k = 0; k < n; ++k) {
      // A missing point (NaN) goes to the page off the image, so it is not drawn.
      const bool ok = std::isfinite(lm->x_px[k]) && std::isfinite(lm->y_px[k]);
      p.landmarks_px[2 * k] = ok ? lm->x_px[k] : -1000.0f;
      p.landmarks_px[2 * k + 1] = ok ? lm->y_px[k] : -1000.0f;
    }
    p.num_landmarks = n;
  }
  const EyeState* eyes[2] = {&s.eye_left, &s.eye_right};
  for (int e = 0; e < 2; ++e) {
    p.pupil_found[e] = eyes[e]->pupil_found;
    p.pupil_px[e][0] = eyes[e]->pupil_x_px;
    p.pupil_px[e][1] = eyes[e]->pupil_y_px;
  }
  for (int i = 0; i < s.num_muscles && i < kMaxMuscles; ++i) p.contraction[i] = s.contraction[i];
  // Not taken (too soon, or the page's thread is busy): the page skips this frame, which
  // is not an error (the page is capped at its own rate).
  (void)server_.Publish(p, frame.image, frame.deformed_xyz);
  return Status::Ok();
}

Status LivePageSink::Close() {
  server_.Stop();
  return Status::Ok();
}

SinkCounters LivePageSink::counters() const {
  SinkCounters c;
  c.frames = frames_;
  c.units = server_.published();
  return c;
}

void LivePageSink::PrintSummary(std::FILE* out) const {
  std::fprintf(out, "live page: %llu frames published, %llu messages sent, %llu clients refused\n",
               static_cast<unsigned long long>(server_.published()),
               static_cast<unsigned long long>(server_.messages_sent()),
               static_cast<unsigned long long>(server_.clients_refused()));
}

uint32_t LivePageSink::TakeRequests() {
  const uint32_t r = server_.TakeRequests();
  uint32_t out = 0;
  if (r & kRequestCalibrate) out |= kSinkRequestCalibrate;
  if (r & kRequestReset) out |= kSinkRequestResetTracking;
  return out;
}

}  // namespace myoface::http

// DetectAheadStage: see detect_ahead_stage.h.
#include "detect_ahead_stage.h"

#include <chrono>

namespace myoface::run {

DetectAheadStage::~DetectAheadStage() { Stop(); }

Status DetectAheadStage::Init(std::unique_ptr<FrameSource> source, int max_width, int max_height,
                              int detect_max_width, double threshold) {
  if (!source) return Status::Error(StatusCode::kInvalidArgument, "detect-ahead: no source");
  MYOFACE_RETURN_IF_ERROR(source->Open());
  MYOFACE_RETURN_IF_ERROR(detector_.Init(max_width, max_height, detect_max_width, threshold));
  source_ = std::move(source);
  return Status::Ok();
}

void DetectAheadStage::Start(uint64_t first_frame) {
  if (!source_ || running_) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    target_ = first_frame;
    stop_ = false;
    running_ = true;
  }
  thread_ = std::thread([this] { Loop(); });
}

void DetectAheadStage::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mu_);
  running_ = false;
}

bool DetectAheadStage::Coming(uint64_t frame) const {
  if (!running_ || stop_ || finished_) return false;
  if (busy_ && busy_frame_ == frame) return true;
  return target_ == frame && next_read_ <= frame;
}

bool DetectAheadStage::Take(const GrayView& frame, platform::FaceDetection* out) {
  std::unique_lock<std::mutex> lock(mu_);
  bool waited = false;
  while (!(have_result_ && result_.frame == frame.frame)) {
    if (!Coming(frame.frame)) return false;
    if (!waited) {
      ++stats_.waits;
      waited = true;
    }
    // Safety net only: a detection takes tens of ms; a stuck reader must not stall the run.
    if (cv_.wait_for(lock, std::chrono::seconds(10)) == std::cv_status::timeout &&
        !(have_result_ && result_.frame == frame.frame))
      return false;
  }
  *out = result_;
  ++stats_.taken;
  return true;
}

void DetectAheadStage::Schedule(uint64_t frame) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (frame == target_) return;
    // Usually later than the last target; earlier when the face was lost and none found
    // (every frame detects then). The reader never goes back: a target it has passed is
    // simply not served, and the tracker detects that frame itself.
    target_ = frame;
  }
  cv_.notify_all();
}

void DetectAheadStage::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  int idle_reads = 0;  // consecutive kRetry/kSkipped
  while (!stop_) {
    cv_.wait(lock, [this] {
      return stop_ || (target_ >= next_read_ && !(have_result_ && result_.frame == target_));
    });
    if (stop_) break;
    // Read forward to the target (re-read after each frame: the tracker may move it on).
    GrayView view;
    bool got = false;
    while (!stop_ && next_read_ <= target_) {
      // Frames before the target are skipped (image files: not even read), the target
      // itself is decoded.
      const bool skip = next_read_ < target_;
      lock.unlock();
      Status why;
      uint64_t number = 0;
      FrameResult r;
      if (skip) {
        r = source_->Skip(&number, &why);
      } else {
        r = source_->Next(&view, &why);
        number = view.frame;
      }
      lock.lock();
      if (r == FrameResult::kFrame) {
        idle_reads = 0;
        ++stats_.frames_read;
        if (!skip) ++stats_.frames_decoded;
        next_read_ = number + 1;
        if (!skip && number == target_) {
          got = true;
          break;
        }
        continue;
      }
      if ((r == FrameResult::kSkipped || r == FrameResult::kRetry) && ++idle_reads < 1000) continue;
      // Input over (or failing): the tracker detects whatever is left itself.
      finished_ = true;
      end_status_ = r == FrameResult::kEnd ? Status::Ok() : why;
      if (end_status_.ok() && r != FrameResult::kEnd)
        end_status_ =
            Status::Error(StatusCode::kUnavailable, "detect-ahead: the second reader stalls");
      lock.unlock();
      cv_.notify_all();
      return;
    }
    if (!got) {
      // Passed the target without meeting it (frame numbers not consecutive, or it moved
      // back): a tracker waiting for it must hear that it is not coming.
      lock.unlock();
      cv_.notify_all();
      lock.lock();
      continue;
    }
    busy_ = true;
    busy_frame_ = view.frame;
    lock.unlock();
    platform::FaceDetection det;
    const Status st = detector_.DetectPrimary(view, &det);
    lock.lock();
    busy_ = false;
    ++stats_.detections;
    if (st.ok()) {
      result_ = det;
      have_result_ = true;
    }
    lock.unlock();
    cv_.notify_all();
    lock.lock();
  }
}

DetectAheadStats DetectAheadStage::stats() {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

Status DetectAheadStage::end_status() {
  std::lock_guard<std::mutex> lock(mu_);
  return end_status_;
}

void DetectAheadStage::PrintSummary(std::FILE* out) {
  const DetectAheadStats a = stats();
  std::fprintf(
      out,
      "(the stage detected %llu, passed %llu frames, decoded %llu; the tracker "
      "waited for it %llu times)",
      static_cast<unsigned long long>(a.detections), static_cast<unsigned long long>(a.frames_read),
      static_cast<unsigned long long>(a.frames_decoded), static_cast<unsigned long long>(a.waits));
  const Status why = end_status();
  if (!why.ok()) std::fprintf(out, "; detect-ahead stopped: %s", why.message());
}

}  // namespace myoface::run

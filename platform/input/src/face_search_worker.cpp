// FaceSearchWorker: see face_search_worker.h.
#include "face_search_worker.h"

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstring>

namespace myoface::platform {

FaceSearchWorker::~FaceSearchWorker() { Stop(); }

Status FaceSearchWorker::Init(int max_width, int max_height, int detect_max_width,
                              double threshold) {
  Stop();
  MYOFACE_RETURN_IF_ERROR(detector_.Init(max_width, max_height, detect_max_width, threshold));
  pixels_.assign(static_cast<size_t>(max_width) * static_cast<size_t>(max_height), 0);
  threshold_ = threshold;
  state_ = State::kIdle;
  stop_ = false;
  // The thread must not take the process's signals (a run loop handles them on its main
  // thread): start it with them blocked; it inherits the mask.
  sigset_t block, old;
  sigemptyset(&block);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, sig);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  thread_ = std::thread([this] { Loop(); });
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return Status::Ok();
}

void FaceSearchWorker::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool FaceSearchWorker::Submit(const GrayView& frame, const FaceBox* last, uint32_t ticket) {
  std::unique_lock<std::mutex> lock(mu_);
  if (state_ != State::kIdle || !thread_.joinable()) return false;
  const size_t w = static_cast<size_t>(std::max(0, frame.width));
  const size_t h = static_cast<size_t>(std::max(0, frame.height));
  if (frame.empty() || w * h > pixels_.size()) return false;  // CheckFrame() refused it already
  // Copied under the lock: the worker thread reads pixels_ only in kQueued/kRunning,
  // which only this call enters. 640x480 is 0.3 MB, tens of microseconds.
  for (size_t r = 0; r < h; ++r)
    std::memcpy(pixels_.data() + r * w, frame.data + r * static_cast<size_t>(frame.stride_bytes),
                w);
  view_ = frame;
  view_.data = pixels_.data();
  view_.stride_bytes = static_cast<int>(w);
  have_last_ = last != nullptr;
  if (last) last_ = *last;
  ticket_ = ticket;
  state_ = State::kQueued;
  lock.unlock();
  cv_.notify_all();
  return true;
}

bool FaceSearchWorker::Poll(FaceSearch* out) {
  std::lock_guard<std::mutex> lock(mu_);
  if (state_ != State::kDone) return false;
  *out = result_;
  state_ = State::kIdle;
  return true;
}

bool FaceSearchWorker::Busy() {
  std::lock_guard<std::mutex> lock(mu_);
  return state_ == State::kQueued || state_ == State::kRunning;
}

void FaceSearchWorker::WaitUntilDone() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock,
           [this] { return stop_ || (state_ != State::kQueued && state_ != State::kRunning); });
}

void FaceSearchWorker::set_threshold(double threshold) {
  std::lock_guard<std::mutex> lock(mu_);
  threshold_ = threshold;
}

void FaceSearchWorker::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || state_ == State::kQueued; });
    if (stop_) return;
    state_ = State::kRunning;
    detector_.set_threshold(threshold_);
    const bool have_last = have_last_;
    const FaceBox last = last_;
    FaceSearch r;
    r.ticket = ticket_;
    r.frame = view_.frame;
    lock.unlock();
    const auto t0 = std::chrono::steady_clock::now();
    int n = 0;
    if (have_last && detector_.DetectFacesNear(view_, last, &r.box, &r.score, 1, &n).ok() &&
        n > 0) {
      r.near = true;
    } else {
      n = 0;
      if (!detector_.DetectFaces(view_, &r.box, &r.score, 1, &n).ok()) n = 0;
    }
    r.found = n > 0;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    lock.lock();
    result_ = r;
    state_ = State::kDone;
    cv_.notify_all();  // WaitUntilDone()
  }
}

}  // namespace myoface::platform

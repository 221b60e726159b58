// FrameRecycler: camera buffer bookkeeping. See frame_recycler.h.
#include "myoface/platform/input/frame_recycler.h"

#include <chrono>

namespace myoface::platform {

Status FrameRecycler::Init(int buffer_count) {
  if (buffer_count < 1 || buffer_count > kMaxCameraBuffers) {
    return Status::Error(StatusCode::kOutOfMemory, "camera wants %d buffers; 1..%d supported",
                         buffer_count, kMaxCameraBuffers);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  buffer_count_ = buffer_count;
  completed_count_ = 0;
  failed_count_ = 0;
  held_ = -1;
  removed_ = false;
  have_sequence_ = false;
  last_sequence_ = 0;
  dropped_ = failed_ = delivered_ = 0;
  return Status::Ok();
}

void FrameRecycler::OnCompleted(int slot, uint32_t sequence, bool ok) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (slot < 0 || slot >= buffer_count_) return;  // not ours: ignore rather than corrupt
    // A gap in sequence numbers means the sensor ran with no buffer queued. Failed
    // completions take part in the sequence too, so they are counted once (in failed_).
    if (have_sequence_ && sequence > last_sequence_ + 1) dropped_ += sequence - last_sequence_ - 1;
    if (!have_sequence_ || sequence > last_sequence_) last_sequence_ = sequence;
    have_sequence_ = true;
    if (!ok) {
      ++failed_;
      if (failed_count_ < kMaxCameraBuffers) failed_slots_[failed_count_++] = slot;
    } else if (completed_count_ < kMaxCameraBuffers) {
      completed_[completed_count_++] = slot;
    }
  }
  ready_.notify_one();
}

void FrameRecycler::OnRemoved() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    removed_ = true;
  }
  ready_.notify_all();
}

FrameRecycler::Wait FrameRecycler::Acquire(int timeout_ms, int* slot, int* requeue,
                                           int* requeue_count) {
  std::unique_lock<std::mutex> lock(mutex_);
  int n = 0;
  // The slot the caller has been reading since the last call goes back to the camera now:
  // the caller's previous GrayView becomes invalid, as FrameSource documents.
  if (held_ >= 0) {
    requeue[n++] = held_;
    held_ = -1;
  }
  ready_.wait_for(lock, std::chrono::milliseconds(timeout_ms < 0 ? 0 : timeout_ms),
                  [this] { return removed_ || completed_count_ > 0 || failed_count_ > 0; });
  for (int i = 0; i < failed_count_; ++i) requeue[n++] = failed_slots_[i];
  failed_count_ = 0;
  if (removed_) {
    for (int i = 0; i < completed_count_; ++i) requeue[n++] = completed_[i];
    completed_count_ = 0;
    *requeue_count = n;
    return Wait::kRemoved;
  }
  if (completed_count_ == 0) {
    *requeue_count = n;
    return Wait::kTimeout;
  }
  // Newest wins: a live face tracker wants the latest image, not a backlog.
  for (int i = 0; i + 1 < completed_count_; ++i) requeue[n++] = completed_[i];
  dropped_ += static_cast<uint64_t>(completed_count_ - 1);
  held_ = completed_[completed_count_ - 1];
  completed_count_ = 0;
  ++delivered_;
  *slot = held_;
  *requeue_count = n;
  return Wait::kFrame;
}

int FrameRecycler::ReleaseHeld() {
  std::lock_guard<std::mutex> lock(mutex_);
  const int slot = held_;
  held_ = -1;
  return slot;
}

uint64_t FrameRecycler::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

uint64_t FrameRecycler::failed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failed_;
}

uint64_t FrameRecycler::delivered() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return delivered_;
}

}  // namespace myoface::platform

#pragma once
// FrameRecycler: the buffer bookkeeping between a camera's completion thread and the
// frame loop, independent of libcamera so it is unit-tested with plain slot numbers.
//
// Every buffer slot is in exactly one place: queued in the camera, completed and waiting,
// or held by the consumer (whose GrayView points into it). Acquire() hands out the newest
// completed slot and returns everything else to be re-queued: the slot held since the last
// call, older completed slots (dropped: the consumer was slower than the camera), and
// failed completions. Gaps in the camera's sequence numbers are counted as dropped too.
// Fixed capacity, no allocation; one mutex and one condition variable.
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "myoface/core/status.h"

namespace myoface::platform {

/// Most buffers a camera stream may use (libcamera pipelines ask for 2..8).
constexpr int kMaxCameraBuffers = 16;

/// See the file comment.
class FrameRecycler {
 public:
  /// What Acquire() found.
  enum class Wait { kFrame, kTimeout, kRemoved };

  /// Resets for `buffer_count` slots (0..buffer_count-1), all queued in the camera.
  Status Init(int buffer_count);

  /// Camera thread: slot `slot` completed with the camera's frame `sequence`; `ok` false for
  /// an errored or cancelled request (re-queued without being shown).
  void OnCompleted(int slot, uint32_t sequence, bool ok);
  /// Camera thread (or any): the device is gone; wakes a waiting Acquire().
  void OnRemoved();

  /// Consumer: waits up to timeout_ms for a completed frame. Writes the slots the caller
  /// must re-queue to requeue[0..*requeue_count) (capacity kMaxCameraBuffers) and, on
  /// kFrame, the slot now held in *slot. The requeue list is filled on every outcome.
  Wait Acquire(int timeout_ms, int* slot, int* requeue, int* requeue_count);
  /// Consumer: gives back the held slot (at stop); returns -1 if none is held.
  int ReleaseHeld();

  /// Frames lost: older frames replaced by a newer one, plus gaps in sequence numbers.
  uint64_t dropped() const;
  /// Completions that carried an error.
  uint64_t failed() const;
  /// Frames handed out.
  uint64_t delivered() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  int buffer_count_ = 0;
  int completed_[kMaxCameraBuffers] = {};  // FIFO of completed good slots
  int completed_count_ = 0;
  int failed_slots_[kMaxCameraBuffers] = {};
  int failed_count_ = 0;
  int held_ = -1;
  bool removed_ = false;
  bool have_sequence_ = false;
  uint32_t last_sequence_ = 0;
  uint64_t dropped_ = 0;
  uint64_t failed_ = 0;
  uint64_t delivered_ = 0;
};

}  // namespace myoface::platform

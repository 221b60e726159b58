// The pipelined run loop (`--threads 2`): capture + landmarks on a second thread, solve
// + deform + sinks on the calling thread, connected by an SpscRing of preallocated slots
// (pipelined_frame.h). Policies when the emit stage is slower than the capture stage:
//   - file sources (images, Y4M, landmark files, injected test sources): back-pressure.
//     The capture thread waits for a free slot, every frame is emitted in order, and the
//     outputs equal the single-threaded mode's (tests/run/pipeline_test.cpp).
//   - live sources (camera): drop. The emit stage takes the newest queued frame and drops
//     the older ones; when the ring is full the capture thread drops the frame it just
//     read (it never waits, so the camera's own queue never overruns). Drops are counted
//     (RunCounters::dropped, the summary). The tracker still sees every frame.
// On a file input with the dlib detector, a third thread detects the next scheduled
// re-detection frame ahead from a second reader of the file (detect_ahead_stage.h): that is
// where the second core pays off, since landmarks are ~97 % of a frame and a detection
// costs 10-15 tracked frames. It changes no output.
// No allocation per frame: slots, pixel copies and counters are sized in Init().
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <cstring>
#include <thread>

#include "detect_ahead_stage.h"
#include "myoface/platform/input/dlib_landmark_detector.h"
#include "pipelined_frame.h"
#include "run_loop.h"
#include "run_signals.h"

namespace myoface::run {

namespace {

/// Copies `in` row by row into `pixels` (tightly packed) and points `out` at it; a frame
/// larger than the buffer (sources enforce max_width/max_height, so never) gives no view.
void CopyFrame(const GrayView& in, std::vector<uint8_t>* pixels, GrayView* out) {
  *out = in;
  std::size_t w = static_cast<std::size_t>(std::max(0, in.width));
  std::size_t h = static_cast<std::size_t>(std::max(0, in.height));
  if (in.empty() || w * h > pixels->size()) {
    out->data = nullptr;
    return;
  }
  for (std::size_t r = 0; r < h; ++r)
    std::memcpy(pixels->data() + r * w, in.data + r * static_cast<std::size_t>(in.stride_bytes), w);
  out->data = pixels->data();
  out->stride_bytes = static_cast<int>(w);
}

}  // namespace

void RunLoop::CaptureStage() {
  if (thread_hook_) thread_hook_(true);
  Pipeline& p = *pipe_;
  const StopFlag stopped{nullptr, &p.stop_requested};
  RunCounters* c = &p.counters;
  RunEnd end = RunEnd::kInputEnded;
  for (;;) {
    if (stopped()) {
      end = RunEnd::kSignal;
      break;
    }
    if (opts_.max_frames > 0 && c->frames >= static_cast<uint64_t>(opts_.max_frames)) {
      end = RunEnd::kMaxFrames;
      break;
    }
    double t0 = 0, t_read = 0, t_lmk = 0;
    Step s = ReadAndDetect(&p.view, &p.landmarks, c, &t0, &t_read, &t_lmk);
    if (s == Step::kEnd) break;
    if (s == Step::kError) {
      end = RunEnd::kError;
      break;
    }
    if (s == Step::kLost) {
      if (!ReopenSource(stopped, c)) {
        end = stopped() ? RunEnd::kSignal : RunEnd::kSourceLost;
        break;
      }
      continue;
    }
    if (s == Step::kNoFrame) continue;
    uint64_t seen = p.bell.Count();
    PipelineSlot* slot = p.ring.BeginPush();
    if (!slot && drop_when_slow_) {
      p.dropped.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    while (!slot) {  // back-pressure: the emit stage always drains, so this ends
      p.bell.Wait(seen);
      seen = p.bell.Count();
      slot = p.ring.BeginPush();
    }
    slot->end = false;
    slot->landmarks = p.landmarks;
    if (!slot->pixels.empty()) {
      CopyFrame(p.view, &slot->pixels, &slot->view);
    } else {
      slot->view = p.view;
      slot->view.data = nullptr;  // not valid past the next Next(); nobody reads it
    }
    slot->t0 = t0;
    slot->t_read = t_read;
    slot->t_lmk = t_lmk;
    slot->frames = c->frames;
    slot->skipped = c->skipped;
    slot->source_retries = c->source_retries;
    slot->t_push = NowSeconds();
    p.ring.CommitPush();
    p.bell.Ring();
  }
  // The end marker is never dropped: wait for a slot whatever the policy.
  uint64_t seen = p.bell.Count();
  PipelineSlot* slot = p.ring.BeginPush();
  while (!slot) {
    p.bell.Wait(seen);
    seen = p.bell.Count();
    slot = p.ring.BeginPush();
  }
  slot->end = true;
  slot->end_reason = end;
  slot->frames = c->frames;
  slot->skipped = c->skipped;
  slot->source_retries = c->source_retries;
  p.ring.CommitPush();
  p.bell.Ring();
  if (thread_hook_) thread_hook_(false);
}

RunEnd RunLoop::RunPipelined(volatile std::sig_atomic_t* stop) {
  Pipeline& p = *pipe_;
  p.counters = counters_;  // continue the counts of an earlier Run()
  p.stop_requested.store(false, std::memory_order_release);
  // The stage threads start with SIGINT/SIGTERM/SIGHUP blocked (a new thread inherits the
  // mask), so the handler runs on this thread, which forwards the flag to them.
  sigset_t block, old;
  sigemptyset(&block);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGALRM}) sigaddset(&block, sig);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  if (ahead_) {
    // Frame numbers of a file count from 0 on, one per frame read.
    ahead_->Start(p.counters.frames);
    dlib_->set_detection_ahead(ahead_.get());
  }
  std::thread capture([this] { CaptureStage(); });
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (thread_hook_) thread_hook_(true);
  RunEnd end = RunEnd::kInputEnded;
  for (;;) {
    if (stop && *stop && !p.stop_requested.load(std::memory_order_relaxed)) {
      p.stop_requested.store(true, std::memory_order_release);
      p.bell.Ring();  // a capture thread waiting for a free slot looks again
    }
    // A capture thread blocked in a read (stdin, a FIFO whose writer stalls) sees the
    // flag only when the read returns: interrupt it (EINTR), every turn until it ends.
    if (p.stop_requested.load(std::memory_order_relaxed)) WakeThread(capture.native_handle());
    const uint64_t seen = p.bell.Count();
    PipelineSlot* slot = p.ring.Front();
    if (!slot) {
      p.bell.Wait(seen);
      continue;
    }
    if (drop_when_slow_) {
      // Live: skip to the newest queued frame (never past the last frame before the end
      // marker, so the final state is always emitted).
      for (PipelineSlot* next = p.ring.Peek(1); !slot->end && next && !next->end;
           next = p.ring.Peek(1)) {
        p.ring.Pop();
        p.bell.Ring();
        p.dropped.fetch_add(1, std::memory_order_relaxed);
        slot = p.ring.Front();  // non-null: two or more were published
      }
    }
    counters_.frames = slot->frames;
    counters_.skipped = slot->skipped;
    counters_.source_retries = slot->source_retries;
    if (slot->end) {
      end = slot->end_reason;
      p.ring.Pop();
      p.bell.Ring();
      break;
    }
    landmarks_ = slot->landmarks;
    view_ = slot->view;
    SolveAndEmit(slot->t0, slot->t_read, slot->t_lmk, NowSeconds() - slot->t_push);
    view_.data = nullptr;  // the slot is released next
    p.ring.Pop();
    p.bell.Ring();
    counters_.dropped = p.dropped.load(std::memory_order_relaxed);
    StatusLine(false);
  }
  if (thread_hook_) thread_hook_(false);
  capture.join();
  if (ahead_) {
    dlib_->set_detection_ahead(nullptr);
    ahead_->Stop();
  }
  counters_.dropped = p.dropped.load(std::memory_order_relaxed);
  StatusLine(true);
  return end;
}

}  // namespace myoface::run

// The pipelined frame loop (threads == 2): capture + landmarks on a second thread, solve
// + deform + sinks on the calling thread, connected by an SpscRing of preallocated slots
// (pipelined_frame.h). Policies when the emit stage is slower than the capture stage:
//   - drop_when_slow off (files, landmark files, test sources): back-pressure. The
//     capture thread waits for a free slot, every frame is emitted in order, and the
//     outputs equal the single-threaded mode's (tests/run/pipeline_test.cpp).
//   - drop_when_slow on (a live camera): the emit stage takes the newest queued frame and
//     drops the older ones; when the ring is full the capture thread drops the frame it
//     just read (it never waits, so the camera's own queue never overruns). Drops are
//     counted (RunCounters::dropped). The tracker still sees every frame.
// A detector with work of its own on another core (the dlib detector's detections ahead
// from a second reader of a file) starts it in BeginPipelinedRun and stops it in
// EndPipelinedRun: the loop knows no detector by name.
// No allocation per frame: slots, pixel copies and counters are sized in Prepare().
#include <pthread.h>
#include <sched.h>
#include <signal.h>

#include <algorithm>
#include <cstring>
#include <thread>

#include "pipelined_frame.h"

namespace myoface::pipeline {

namespace {

/// Copies `in` row by row into `pixels` (tightly packed) and points `out` at it; a frame
/// larger than the buffer (sources enforce max_width/max_height, so never) gives no view.
void CopyFrame(const GrayView& in, uint8_t* pixels, std::size_t capacity, GrayView* out) {
  *out = in;
  std::size_t w = static_cast<std::size_t>(std::max(0, in.width));
  std::size_t h = static_cast<std::size_t>(std::max(0, in.height));
  if (in.empty() || w * h > capacity) {
    out->data = nullptr;
    return;
  }
  for (std::size_t r = 0; r < h; ++r)
    std::memcpy(pixels + r * w, in.data + r * static_cast<std::size_t>(in.stride_bytes), w);
  out->data = pixels;
  out->stride_bytes = static_cast<int>(w);
}

/// rt_priority > 0: puts the calling thread under SCHED_FIFO at that priority. Returns 0
/// or the errno of the refusal (EPERM without CAP_SYS_NICE / RLIMIT_RTPRIO).
int EnterRealtime(int rt_priority) {
  if (rt_priority <= 0) return 0;
  sched_param p{};
  p.sched_priority = std::min(rt_priority, sched_get_priority_max(SCHED_FIFO));
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
}

/// The calling thread's policy and priority, as the scheduler has them.
void ReadScheduling(int* policy, int* priority) {
  sched_param p{};
  if (pthread_getschedparam(pthread_self(), policy, &p) != 0) *policy = -1;
  *priority = p.sched_priority;
}

}  // namespace

Status FramePipeline::PreparePipelined() {
  pipe_ = std::make_unique<Pipelined>();
  if (sinks_want_image_) {
    const std::size_t bytes =
        static_cast<std::size_t>(config_.max_width) * static_cast<std::size_t>(config_.max_height);
    for (std::size_t i = 0; i < kPipelineDepth; ++i) {
      PipelineSlot& slot = pipe_->ring.slot(i);
      slot.pixels = std::make_unique<uint8_t[]>(bytes);
      slot.pixel_capacity = bytes;
    }
  }
  return Status::Ok();
}

void FramePipeline::CaptureStage() {
  if (thread_hook_) thread_hook_(true);
  Pipelined& p = *pipe_;
  // This thread ends with the run: no need to restore its scheduling.
  p.capture_error = EnterRealtime(config_.rt_priority);
  ReadScheduling(&p.capture_policy, &p.capture_priority);
  const StopFlag stopped{nullptr, &p.stop_requested};
  RunCounters* c = &p.counters;
  RunEnd end = RunEnd::kInputEnded;
  for (;;) {
    if (stopped()) {
      end = RunEnd::kSignal;
      break;
    }
    if (config_.max_frames > 0 && c->frames >= static_cast<uint64_t>(config_.max_frames)) {
      end = RunEnd::kMaxFrames;
      break;
    }
    double t0 = 0, t_read = 0, t_lmk = 0;
    const StepResult s = ReadAndDetect(&p.view, &p.landmarks, c, &t0, &t_read, &t_lmk);
    if (s == StepResult::kEnd) {
      // A read that waited for input ends as the input does when a stop comes.
      if (stopped()) end = RunEnd::kSignal;
      break;
    }
    if (s == StepResult::kError) {
      end = RunEnd::kError;
      break;
    }
    if (s == StepResult::kLost) {
      if (!ReopenSource(stopped, c)) {
        end = stopped() ? RunEnd::kSignal : RunEnd::kSourceLost;
        break;
      }
      continue;
    }
    if (s == StepResult::kNoFrame) continue;
    uint64_t seen = p.bell.Count();
    PipelineSlot* slot = p.ring.BeginPush();
    if (!slot && config_.drop_when_slow) {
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
    if (slot->pixels) {
      CopyFrame(p.view, slot->pixels.get(), slot->pixel_capacity, &slot->view);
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

RunEnd FramePipeline::RunPipelined(volatile std::sig_atomic_t* stop) {
  Pipelined& p = *pipe_;
  p.counters = counters_;  // continue the counts of an earlier Run()
  p.stop_requested.store(false, std::memory_order_release);
  // The stage threads start with SIGINT/SIGTERM/SIGHUP/SIGALRM blocked (a new thread
  // inherits the mask), so the handler never runs on them; this thread forwards its flag.
  sigset_t block, old;
  sigemptyset(&block);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGALRM}) sigaddset(&block, sig);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  // The capture thread must not read the handler's flag (a data race: TSan); a read of
  // it that waits for input is ended by RequestStop() below instead.
  if (source_) source_->WatchStopFlag(nullptr);
  if (feed_) feed_->WatchStopFlag(nullptr);
  // Frame numbers of a file count from 0 on, one per frame read.
  if (detector_) detector_->BeginPipelinedRun(p.counters.frames);
  std::thread capture([this] { CaptureStage(); });
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  // The emitting thread is the caller's: its scheduling is put back after the run.
  int old_policy = SCHED_OTHER;
  sched_param old_param{};
  const bool restore = config_.rt_priority > 0 &&
                       pthread_getschedparam(pthread_self(), &old_policy, &old_param) == 0;
  thread_sched_ = FrameThreadScheduling{};
  thread_sched_.error = EnterRealtime(config_.rt_priority);
  ReadScheduling(&thread_sched_.emit_policy, &thread_sched_.emit_priority);
  if (thread_sched_.error != 0)
    Log("rt_priority %d refused (%s): normal scheduling (CAP_SYS_NICE or LimitRTPRIO= needed)",
        config_.rt_priority, std::strerror(thread_sched_.error));
  if (thread_hook_) thread_hook_(true);
  RunEnd end = RunEnd::kInputEnded;
  for (;;) {
    if (((stop && *stop) || stop_requested_.load(std::memory_order_acquire)) &&
        !p.stop_requested.load(std::memory_order_relaxed)) {
      p.stop_requested.store(true, std::memory_order_release);
      p.bell.Ring();  // a capture thread waiting for a free slot looks again
      // A capture thread waiting for input (stdin, a FIFO whose writer stalls) gives up
      // within one of its poll periods.
      if (source_) source_->RequestStop();
      if (feed_) feed_->RequestStop();
    }
    const uint64_t seen = p.bell.Count();
    PipelineSlot* slot = p.ring.Front();
    if (!slot) {
      p.bell.Wait(seen);
      continue;
    }
    if (config_.drop_when_slow) {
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
    FrameDone(false);
  }
  if (thread_hook_) thread_hook_(false);
  if (restore) pthread_setschedparam(pthread_self(), old_policy, &old_param);
  capture.join();
  thread_sched_.known = true;
  thread_sched_.capture_policy = p.capture_policy;
  thread_sched_.capture_priority = p.capture_priority;
  if (thread_sched_.error == 0) thread_sched_.error = p.capture_error;
  if (detector_) detector_->EndPipelinedRun();
  counters_.dropped = p.dropped.load(std::memory_order_relaxed);
  FrameDone(true);
  return end;
}

}  // namespace myoface::pipeline

#pragma once
// The state shared by the two stages of the pipelined frame loop (threads == 2):
//   capture thread:  source Next + landmark detection/tracking  -> ring slot
//   calling thread:  solver + deformation + stages + sinks      <- ring slot
// A slot holds everything the second stage needs of one frame: the landmarks, the
// capture timestamps, the producer's counters at that frame, and (only when a sink reads
// the pixels) a copy of the gray frame, because a source's GrayView is only valid until
// its next Next(). Every buffer is sized in Prepare().
#include <atomic>
#include <cstdint>
#include <memory>

#include "myoface/pipeline/frame_pipeline.h"
#include "spsc_ring.h"

namespace myoface::pipeline {

/// See FramePipeline::ReopenSource.
struct FramePipeline::StopFlag {
  // Has a stop been asked for? The single-threaded loop reads the caller's flag (a signal
  // handler's) and RequestStop()'s atomic; the pipelined stages read the atomic the
  // calling thread forwards both to.
  volatile std::sig_atomic_t* signal = nullptr;
  const std::atomic<bool>* forwarded = nullptr;
  bool operator()() const {
    return (signal && *signal) || (forwarded && forwarded->load(std::memory_order_acquire));
  }
};

/// One frame (or the end marker) passed from the capture stage to the emit stage.
struct PipelineSlot {
  bool end = false;  ///< True: the capture stage stopped, see `end_reason`.
  RunEnd end_reason = RunEnd::kInputEnded;
  Landmarks landmarks;
  GrayView view;                      ///< data -> pixels, or null when no sink reads them.
  std::unique_ptr<uint8_t[]> pixels;  ///< pixel_capacity bytes, only when a sink reads them.
  std::size_t pixel_capacity = 0;
  double t0 = 0;                 ///< Capture start (NowSeconds()).
  double t_read = 0, t_lmk = 0;  ///< Stage times of the capture thread, s.
  double t_push = 0;             ///< When it was handed to the emit stage (NowSeconds()).
  uint64_t frames = 0, skipped = 0, source_retries = 0;  ///< Producer counters after it.
};

/// Ring depth: deep enough to absorb a slow frame on either side, shallow enough that a
/// live stream stays at most a few frames behind.
constexpr std::size_t kPipelineDepth = 4;

/// The pipelined mode's state of a FramePipeline.
struct FramePipeline::Pipelined {
  SpscRing<PipelineSlot, kPipelineDepth> ring;
  Doorbell bell;                            ///< Rung after every push and pop of `ring`.
  GrayView view;                            ///< Capture thread's current frame.
  Landmarks landmarks;                      ///< Capture thread's current landmarks.
  RunCounters counters;                     ///< Owned by the capture thread while it runs.
  std::atomic<uint64_t> dropped{0};         ///< Frames dropped (live policy).
  std::atomic<bool> stop_requested{false};  ///< The calling thread saw the stop flag.
  int capture_policy = 0, capture_priority = 0, capture_error = 0;  ///< Read after join().
};

}  // namespace myoface::pipeline

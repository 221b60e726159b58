#pragma once
// The state shared by the two stages of the pipelined run loop (`--threads 2`):
//   capture thread:  source Next + landmark detection/tracking  -> ring slot
//   calling thread:  solver + deformation + sinks               <- ring slot
// A slot holds everything the second stage needs of one frame: the landmarks, the
// capture timestamps, the producer's counters at that frame, and (only when a preview is
// written, the one consumer of pixels) a copy of the gray frame, because a source's
// GrayView is only valid until its next Next(). Every buffer is sized in Init().
#include <atomic>
#include <cstdint>
#include <vector>

#include "run_loop.h"
#include "spsc_ring.h"

namespace myoface::run {

/// One frame (or the end marker) passed from the capture stage to the emit stage.
struct PipelineSlot {
  bool end = false;                   ///< True: the capture stage stopped, see `end_reason`.
  RunEnd end_reason = RunEnd::kInputEnded;
  Landmarks landmarks;
  GrayView view;                      ///< data -> pixels, or null when no preview is written.
  std::vector<uint8_t> pixels;        ///< max_width * max_height, only with --preview.
  double t0 = 0;                      ///< Capture start (NowSeconds()).
  double t_read = 0, t_lmk = 0;       ///< Stage times of the capture thread, s.
  double t_push = 0;                  ///< When it was handed to the emit stage (NowSeconds()).
  uint64_t frames = 0, skipped = 0, source_retries = 0;  ///< Producer counters after it.
};

/// Ring depth: deep enough to absorb a slow frame on either side, shallow enough that a
/// live stream stays at most a few frames behind.
constexpr std::size_t kPipelineDepth = 4;

/// The pipeline of a RunLoop.
struct RunLoop::Pipeline {
  SpscRing<PipelineSlot, kPipelineDepth> ring;
  Doorbell bell;                      ///< Rung after every push and pop of `ring`.
  GrayView view;                      ///< Capture thread's current frame.
  Landmarks landmarks;                ///< Capture thread's current landmarks.
  RunCounters counters;               ///< Owned by the capture thread while it runs.
  std::atomic<uint64_t> dropped{0};   ///< Frames dropped (live policy).
  std::atomic<bool> stop_requested{false};  ///< The main thread saw the stop flag.
};

}  // namespace myoface::run

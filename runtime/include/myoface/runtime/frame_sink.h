#pragma once
// FrameSink: one output of the frame loop (a UDP destination speaking one protocol, a
// CSV record, a landmark CSV, a FAP file, the preview, the live page). The loop hands
// every sink the same StreamFrame once per emitted frame and knows nothing else about
// them: adding an output is one new FrameSink plus its registration where the outputs
// are built from the options.
//
// Contract (the same as every runtime component's): whatever a sink needs is sized when
// it is built or opened; Consume() never allocates and never blocks on a slow reader
// (a network or page sink drops, a file sink writes to its own buffer). A sink that
// fails keeps failing quietly: the run goes on for the others, the loop logs the first
// failure and the counts say what was lost.
#include <cstdint>
#include <cstdio>

#include "myoface/core/status.h"
#include "myoface/runtime/stream_frame.h"

namespace myoface {

/// What a sink delivers to: counted apart in the status line and the exit status.
enum class SinkKind {
  kNetwork,  ///< Datagrams to a receiver: counted as packets and send errors.
  kFile,     ///< A file on disk: its write errors make `myoface run` exit 1.
  kView,     ///< Something a person looks at (preview images, the live page).
};

/// Running counts of one sink.
struct SinkCounters {
  uint64_t frames = 0;  ///< Frames consumed and delivered (at least in part).
  uint64_t units = 0;   ///< What it produced: datagrams sent, rows written, images.
  uint64_t errors = 0;  ///< Units lost: refused sends, failed writes.
};

/// Requests a sink's user made (bits of TakeRequests(); the live page's buttons).
enum SinkRequest : uint32_t {
  kSinkRequestCalibrate = 1u << 0,      ///< Calibrate the neutral face from the next frames.
  kSinkRequestResetTracking = 1u << 1,  ///< Forget the track, detect afresh.
};

/// One output of the frame loop.
class FrameSink {
 public:
  virtual ~FrameSink() = default;

  /// A short name for messages, e.g. "udp 127.0.0.1:9000 (vmc)" or "record out.csv".
  virtual const char* name() const = 0;
  virtual SinkKind kind() const = 0;
  /// True if the sink reads StreamFrame::image (the loop then keeps a copy of each
  /// frame's pixels for the emitting thread when capture runs on another one).
  virtual bool wants_image() const { return false; }

  /// Delivers one frame. No allocation. An error means this frame was (partly) lost for
  /// this sink; the caller logs it at a limited rate and goes on.
  virtual Status Consume(const StreamFrame& frame) = 0;
  /// Pushes buffered data to its destination (a file's buffer to the disk).
  virtual Status Flush() { return Status(); }
  /// Flushes and releases the destination; Consume() afterwards does nothing. Idempotent.
  virtual Status Close() { return Status(); }

  virtual SinkCounters counters() const = 0;
  /// One line of the end-of-run summary (what was delivered, what was lost).
  virtual void PrintSummary(std::FILE* out) const = 0;
  /// Requests made since the last call (SinkRequest bits), e.g. the live page's buttons;
  /// 0 for sinks nobody can talk back through. Called once per frame, never blocks.
  virtual uint32_t TakeRequests() { return 0; }
};

}  // namespace myoface

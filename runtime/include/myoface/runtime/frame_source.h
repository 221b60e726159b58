#pragma once
// FrameSource: where frames come from (camera, image files, Y4M video). Implementations
// live in platform/; the run loop only sees this interface.
#include <csignal>

#include "myoface/core/status.h"
#include "myoface/runtime/gray_view.h"

namespace myoface {

/// Outcome of asking a source for the next frame.
enum class FrameResult {
  kFrame,    ///< `view` holds a new frame.
  kEnd,      ///< The sequence is over (files); cameras never end by themselves.
  kSkipped,  ///< This frame was bad (named in the status); the source can go on.
  kRetry,    ///< Nothing yet (timeout, stall); try again.
  kFatal,    ///< The source is gone (camera unplugged); Close() and reopen or stop.
};

/// A source of grayscale frames: Open() -> Next()* -> Close(). Buffers are sized at Open()
/// for the largest allowed frame; Next() does not allocate.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Prepares the source; fails with a message saying what is wrong (no camera, no file...).
  virtual Status Open() = 0;
  /// Produces the next frame into `view`. On kSkipped/kFatal/kRetry, `why` says what happened.
  virtual FrameResult Next(GrayView* view, Status* why) = 0;
  /// Releases the device/files. Safe to call twice.
  virtual void Close() = 0;
  /// Human-readable description ("camera 0 (imx219) 640x480", "clip.y4m").
  virtual const char* Describe() const = 0;
  /// Moves past the next frame without producing it, for a reader that needs only some
  /// frames (the pipelined run's detect-ahead stage): kFrame with *frame = the number
  /// Next() would have given it (a file Next() would skip as bad still uses up its
  /// number, so numbers stay those of Next()); kEnd / kFatal as Next(). The default
  /// decodes it with Next(); a source that can skip cheaply (image files) overrides it.
  virtual FrameResult Skip(uint64_t* frame, Status* why) {
    GrayView view;
    const FrameResult r = Next(&view, why);
    if (r == FrameResult::kFrame) *frame = view.frame;
    return r;
  }
  /// True for a source whose frames happen whether or not they are read, and cannot be
  /// read twice: a camera, a pipe. Nothing may make it wait (the dlib detector then runs
  /// its detections on a thread of its own), and a frame's latency is measured from the
  /// moment Next() returned it, not from the start of a Next() that was waiting for it.
  virtual bool live() const { return false; }
  /// Ends a wait for input (standard input or a FIFO whose writer stalls) within one poll
  /// period (tens of ms): that Next() or Open() gives up quietly (Next(): kEnd), and so
  /// does every later wait; a source asked to stop stays stopped. Thread-safe and
  /// async-signal-safe (it only sets an atomic flag): the pipelined run calls it from the
  /// emitting thread while the capture thread reads. A source that never waits for long
  /// (files, a camera with its own timeout) keeps the default, which does nothing.
  virtual void RequestStop() {}
  /// A stop flag that a signal handler sets (non-zero = stop), looked at like
  /// RequestStop()'s by a waiting Next() or Open() between its poll periods, so the stop
  /// needs no EINTR in the reading thread (the handler may run on any thread that does
  /// not block the signal). The single-threaded run has the source watch its `stop` flag;
  /// the pipelined run watches none (its capture thread must not read a handler's flag)
  /// and calls RequestStop() instead. Null = none; the flag must outlive its use.
  virtual void WatchStopFlag(const volatile std::sig_atomic_t* flag) { (void)flag; }
  /// Frames the source had to drop (camera queue overrun), cumulative.
  virtual uint64_t dropped_frames() const { return 0; }
};

}  // namespace myoface

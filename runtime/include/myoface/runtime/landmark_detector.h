#pragma once
// LandmarkDetector: image -> 68 facial landmarks (dlib in platform/, or a file reader).
#include <cstdint>
#include <cstdio>

#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"
#include "myoface/runtime/gray_view.h"

namespace myoface {

/// Finds the primary face and its landmarks in a frame, tracking between frames.
class LandmarkDetector {
 public:
  virtual ~LandmarkDetector() = default;
  /// Sizes internal buffers for frames up to max_width x max_height; loads the model.
  virtual Status Init(int max_width, int max_height) = 0;
  /// Fills `out` for this frame. A frame without a face is not an error: out->success = false.
  /// An error status means the frame itself was unusable (wrong size...).
  virtual Status Detect(const GrayView& frame, Landmarks* out) = 0;
  /// Forgets the tracked face, so the next frame runs a full detection.
  virtual void Reset() = 0;

  // What a detector may do beside Detect(), through the interface (the frame loop knows no
  // detector by name). The defaults do nothing.

  /// The pipelined loop starts; its next frame has number `next_frame`. A detector with
  /// work on another core (dlib's detections ahead of the track, computed from a second
  /// reader of the same file) starts it here.
  virtual void BeginPipelinedRun(uint64_t next_frame) { (void)next_frame; }
  /// The pipelined loop has stopped calling Detect(): stop and join that work.
  virtual void EndPipelinedRun() {}
  /// Full face detections so far, and how many of them were computed on another thread.
  virtual uint64_t detections() const { return 0; }
  virtual uint64_t detections_ahead() const { return 0; }
  /// One or more lines for the end-of-run summary (how the detections went); none by
  /// default.
  virtual void PrintSummary(std::FILE* out) const { (void)out; }
};

}  // namespace myoface

#pragma once
// LandmarkDetector: image -> 68 facial landmarks (dlib in platform/, or a file reader).
#include "myoface/runtime/gray_view.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"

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
};

}  // namespace myoface

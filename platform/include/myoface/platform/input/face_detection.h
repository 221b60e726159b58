#pragma once
// FaceDetection and DetectionAhead: how a full face detection computed on another thread
// reaches DlibLandmarkDetector. A HOG detection takes 10-15x as long as tracking one frame
// (docs/performance.md), so the pipelined run (`myoface run --threads 2`) detects the
// next scheduled re-detection frame ahead, on the second core, from a second reader of
// the same file, while tracking goes on. A detection is a pure function of the frame's
// pixels and the detector options, so using one computed ahead gives exactly the landmarks
// that computing it in place would: a result is only used for the frame it was computed
// on, checked by frame number, size and a digest of every pixel.
#include <cstdint>
#include <cstdio>

#include "myoface/core/landmarks.h"
#include "myoface/runtime/gray_view.h"

namespace myoface::platform {

/// The primary face of one full HOG detection (what tracking restarts from).
struct FaceDetection {
  uint64_t frame = 0;  ///< GrayView::frame of the frame detected on.
  int width = 0, height = 0;
  uint64_t digest = 0;  ///< FrameDigest() of that frame.
  bool found = false;   ///< False: no face above the threshold.
  FaceBox box;          ///< Full-resolution pixels (when found).
  float score = 0;      ///< HOG score (when found).
};

/// A 64-bit digest of every pixel of `frame` (rows of `width` bytes; stride ignored), to
/// tell that a detection computed ahead belongs to exactly this frame. Not cryptographic:
/// it guards against a second reader that delivered a different frame under the same
/// number (a file rewritten between the reads), not against an adversary.
uint64_t FrameDigest(const GrayView& frame);

/// Supplies full detections computed ahead (implemented by the pipelined run loop).
/// Both calls come from the thread that calls DlibLandmarkDetector::Detect().
class DetectionAhead {
 public:
  virtual ~DetectionAhead() = default;
  /// Detect() needs a full detection of `frame`. Returns true with *out filled when the
  /// detection of this frame number was computed ahead (waiting for it while it is being
  /// computed); false = detect here. Detect() then checks *out's size and digest against
  /// the frame and detects here if they differ.
  virtual bool Take(const GrayView& frame, FaceDetection* out) = 0;
  /// After each Detect(): the frame number the next scheduled detection falls on, if the
  /// track is not lost before (frame numbers of consecutive frames differ by 1).
  virtual void Schedule(uint64_t frame) = 0;
  /// A stage attached with DlibLandmarkDetector::attach_detection_ahead() is started when
  /// the pipelined loop begins (its first detection is of frame `first_frame`) and stopped
  /// (joined) when it ends. Defaults: nothing to start.
  virtual void Start(uint64_t first_frame) { (void)first_frame; }
  virtual void Stop() {}
  /// The summary's words on the stage, after "N computed ahead" (e.g. "(the stage
  /// detected ...)"); nothing by default.
  virtual void PrintSummary(std::FILE* out) { (void)out; }
};

}  // namespace myoface::platform

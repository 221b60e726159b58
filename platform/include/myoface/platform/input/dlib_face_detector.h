#pragma once
// DlibFaceDetector: dlib's HOG frontal face detector alone (no shape predictor, no model
// file): the frame is area-averaged down to at most `detect_max_width` wide, detected on,
// and the boxes scaled back, highest score first. DlibLandmarkDetector detects with one;
// the pipelined run's detect-ahead stage has its own, so two threads never share dlib
// state. dlib stays behind a pointer to an implementation.
#include <memory>

#include "myoface/core/status.h"
#include "myoface/platform/input/face_detection.h"

namespace myoface::platform {

/// Most faces DetectFaces() reports.
constexpr int kMaxDetectedFaces = 16;
/// dlib's frontal face detector scans an 80x80 px window: smaller faces are not found.
constexpr int kHogWindowPx = 80;
/// DetectFacesNear(): the region searched is this many face sides wide, around the last face.
constexpr float kNeighbourhoodSides = 2.0f;
/// DetectFacesNear(): the region is downscaled by the largest integer factor that leaves
/// the last face at least this wide (so 96-192 px): 1.2 HOG windows, so a face that shrank
/// by a sixth is still found, at a quarter or less of the pixels of a full-size region.
constexpr float kNeighbourhoodFacePx = 96.0f;

/// See the file comment.
class DlibFaceDetector {
 public:
  DlibFaceDetector();
  ~DlibFaceDetector();
  DlibFaceDetector(const DlibFaceDetector&) = delete;
  DlibFaceDetector& operator=(const DlibFaceDetector&) = delete;

  /// Builds dlib's detector (from data compiled into dlib: no file) and sizes the
  /// downscaled detection image for frames up to max_width x max_height.
  /// detect_max_width: 0 = detect at full resolution; threshold: dlib's HOG score threshold.
  Status Init(int max_width, int max_height, int detect_max_width, double threshold);
  /// Up to `capacity` faces of `frame`, highest score first, in full-resolution pixels.
  Status DetectFaces(const GrayView& frame, FaceBox* boxes, float* scores, int capacity,
                     int* count);
  /// Like DetectFaces(), but only in the neighbourhood of `last` (a face box of an earlier
  /// frame): kNeighbourhoodSides of its sides around its centre, downscaled so that it is
  /// kNeighbourhoodFacePx to twice that wide. A face still near where it was is found at a
  /// fraction of a whole-frame detection's cost (a 2x2-face region instead of the frame).
  Status DetectFacesNear(const GrayView& frame, const FaceBox& last, FaceBox* boxes, float* scores,
                         int capacity, int* count);
  /// The primary (highest-scoring) face of `frame`, with the frame's number, size and
  /// FrameDigest() filled in, as DetectionAhead hands it on.
  Status DetectPrimary(const GrayView& frame, FaceDetection* out);
  /// The checks every detection makes of a frame: Init() done, the frame not empty, its
  /// stride not below its width, and no larger than the size given to Init().
  Status CheckFrame(const GrayView& frame) const;
  /// Changes the HOG score threshold.
  void set_threshold(double threshold);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace myoface::platform

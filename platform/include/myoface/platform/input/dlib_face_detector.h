#pragma once
// DlibFaceDetector: dlib's HOG frontal face detector alone (no shape predictor, no model
// file): the frame is area-averaged down to at most `detect_max_width` wide, detected on,
// and the boxes scaled back, highest score first. DlibLandmarkDetector detects with one;
// the pipelined run's detect-ahead stage has its own, so two threads never share dlib
// state. dlib stays behind a pointer to an implementation.
#include <memory>

#include "myoface/platform/input/face_detection.h"
#include "myoface/solver/status.h"

namespace myoface::platform {

/// Most faces DetectFaces() reports.
constexpr int kMaxDetectedFaces = 16;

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

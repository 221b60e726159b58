#pragma once
// Landmarks: one frame of 2D facial feature points in image pixels, fixed capacity.
#include <cstdint>

#include "myoface/core/limits.h"

namespace myoface {

/// A face box in pixels (left, top, width, height).
struct FaceBox {
  float left = 0, top = 0, width = 0, height = 0;
};

/// One frame's landmarks. Points follow the iBUG-68 numbering when count == 68.
/// A missing point has NaN coordinates and confidence 0.
struct Landmarks {
  int count = 0;                         ///< Number of points in use (<= kMaxLandmarks).
  float x_px[kMaxLandmarks] = {};        ///< Column, pixels, origin top-left.
  float y_px[kMaxLandmarks] = {};        ///< Row, pixels, downwards.
  float confidence[kMaxLandmarks] = {};  ///< 0..1 per point.
  bool success = false;                  ///< A face was found on this frame.
  bool tracked = false;                  ///< Landmarks came from tracking, not a fresh detection.
  float detection_score = 0;             ///< Detector score of the face (when detected).
  FaceBox box;                           ///< Box the landmarks were predicted in.
  int image_width = 0;                   ///< Size of the image the points refer to.
  int image_height = 0;
  /// Pupil centres found in the image (PupilLocator), [0] the subject's left eye (iBUG
  /// 42-47), [1] the right (36-41). Not found, or no image (a landmarks file): false.
  bool pupil_found[2] = {};
  float pupil_x_px[2] = {};
  float pupil_y_px[2] = {};
  uint64_t frame = 0;  ///< Frame number from the source.
  double time_s = 0;   ///< Capture time in seconds (source clock).
};

}  // namespace myoface

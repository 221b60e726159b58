#pragma once
// DlibLandmarkDetector: dlib's HOG frontal face detector + the 68-point iBUG shape
// predictor, with tracking. dlib stays behind a pointer to an implementation: this header
// includes only the standard library and myoface headers.
//
// Per frame: while tracking, the box comes from the previous landmarks (same centre/size
// relation to the landmarks as the detector's box had at the last detection) and only the
// shape predictor runs. A full detection runs on the first frame, after Reset(), every
// `redetect_every` frames, when the tracked box leaves the image, and when the fit check
// says tracking is lost (shape no longer similar to the detected one, a jump in size, or
// the face's appearance no longer correlating with the detected one). The primary face is
// the detection with the highest HOG score. A full detection may come from a
// DetectionAhead (set_detection_ahead(): the pipelined run computes scheduled detections
// on another thread); it is used only for the exact frame it was computed on, so the
// landmarks are the same either way.
#include <memory>
#include <string>

#include "myoface/platform/input/dlib_face_detector.h"
#include "myoface/platform/input/face_detection.h"
#include "myoface/runtime/landmark_detector.h"

namespace myoface::platform {

/// Debian's 68-point model (libdlib-data), dlib format.
constexpr const char* kDebianDlibLandmarkModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

/// The landmark model used when none is given: the compact model the package installs
/// (built from Debian's at build time; <datadir>/myoface/face68.myl) when that file exists,
/// else Debian's dlib model.
std::string DefaultLandmarkModel();

/// Configuration of the dlib detector.
struct DlibDetectorOptions {
  /// The 68-point shape predictor: a dlib .dat (any dlib-format 68-point model) or a
  /// compact .myl from `myoface compile-landmarks`, told apart by the file's first bytes.
  std::string model_path = DefaultLandmarkModel();
  /// Full detection at least every this many frames (0 = only when tracking is lost).
  int redetect_every = 30;
  /// Detection runs on the frame downscaled by an integer factor so that its width is at
  /// most this (0 = always full resolution). dlib's HOG window is 80x80 px, so faces must
  /// be about 80 px wide in the downscaled image. Tracking always uses full resolution.
  int detect_max_width = 640;
  /// HOG score threshold for accepting a face (dlib's default 0).
  double detect_threshold = 0.0;
  /// Fit check: RMS distance of the similarity-aligned shape from the shape at the last
  /// detection, as a fraction of the face size. Larger means tracking is lost.
  float lost_shape_error = 0.12f;
  /// Fit check: the pixels sampled by the predictor's last cascade level (anchored to the
  /// landmarks) must correlate at least this much with those at the last detection.
  float lost_appearance_correlation = 0.5f;
  /// Fit check: largest change of face size between frames (ratio - 1).
  float lost_scale_change = 0.25f;
  /// Use dlib's own shape_predictor (allocates ~335 blocks per call, integer points)
  /// instead of myoface's allocation-free evaluation of the same model (sub-pixel points).
  /// For comparison and tests; costs a second copy of the model in memory.
  bool use_dlib_shape_predictor = false;
};

/// Counters since Init().
struct DlibDetectorStats {
  uint64_t frames = 0;
  uint64_t detections = 0;       ///< Full HOG detections (here or ahead).
  uint64_t detections_ahead = 0; ///< ... of which computed ahead by a DetectionAhead.
  uint64_t ahead_rejected = 0;   ///< Detections ahead not for this frame (digest/size differ).
  uint64_t tracked = 0;          ///< Frames served by tracking alone.
  uint64_t lost = 0;             ///< Fit check failures (forced a re-detection).
  uint64_t left_frame = 0;       ///< Tracked box left the image (forced a re-detection).
  uint64_t no_face = 0;          ///< Frames without a face.
};

/// See the file comment. Landmarks::detection_score is the HOG score of the detection; on
/// tracked frames, that of the detection the track started from. Per-point confidence: dlib gives none; a point inside the image
/// gets 1.0 and a point the predictor placed outside it gets 0.0 (docs/platform.md).
class DlibLandmarkDetector final : public LandmarkDetector {
 public:
  explicit DlibLandmarkDetector(DlibDetectorOptions options = {});
  ~DlibLandmarkDetector() override;
  DlibLandmarkDetector(const DlibLandmarkDetector&) = delete;
  DlibLandmarkDetector& operator=(const DlibLandmarkDetector&) = delete;

  /// Loads the model (about 100 MB, ~1 s) and sizes the detection buffers.
  Status Init(int max_width, int max_height) override;
  /// Detects or tracks the primary face; see the file comment.
  Status Detect(const GrayView& frame, Landmarks* out) override;
  /// Forgets the tracked face.
  void Reset() override;

  /// Runs the HOG detector only: up to `capacity` faces, highest score first.
  Status DetectFaces(const GrayView& frame, FaceBox* boxes, float* scores, int capacity,
                     int* count);
  /// Runs the shape predictor only, in `box` (no detection, no tracking state change).
  Status PredictInBox(const GrayView& frame, const FaceBox& box, Landmarks* out);

  /// Counters since Init().
  const DlibDetectorStats& stats() const;
  /// Seconds the last Init() took to read and check the landmark model (HOG set-up not
  /// included).
  double model_load_seconds() const;
  /// Appearance correlation of the last tracked frame with the last detection (fit check).
  float last_appearance_correlation() const;
  /// Changes DlibDetectorOptions::redetect_every after Init().
  void set_redetect_every(int frames);
  /// Changes DlibDetectorOptions::detect_threshold after Init() (lower finds more, weaker faces).
  void set_detect_threshold(double threshold);
  /// Takes full detections from `ahead` when it has them (null = always detect here).
  /// `ahead` must outlive its use; it is called from the thread that calls Detect().
  void set_detection_ahead(DetectionAhead* ahead);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// True when this build has the dlib detector (MYOFACE_WITH_DLIB).
bool DlibSupportBuiltIn();

}  // namespace myoface::platform

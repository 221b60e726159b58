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
//
// Live sources (background_detection): a camera or a pipe cannot wait for a detection
// (21-25 ms here, 210-280 ms reported on a Pi 3), so Detect() never runs one. A search
// (near the last face first, then the whole frame; face_search_worker.h) runs on a thread
// of the detector's own, on a copy of the frame that asked for it, while tracking goes on;
// at the next Detect() after it finished, its box is reconciled with the track: a box
// that agrees with the track (IoU >= agree_iou) refreshes the track's references (box
// geometry, shape, appearance, taken from the searched frame); one that disagrees, or any
// box while there is no track, restarts tracking from it on that frame. Frames without a
// track report no face until a search finds one. A search is asked for when the track is
// lost (then on every frame the worker is free), when the fit check calls it doubtful
// (appearance correlation below doubtful_appearance_correlation or shape error above
// doubtful_shape_error, at most every min_search_interval frames), and at the latest
// every redetect_every frames (the ceiling).
#include <memory>
#include <string>

#include "myoface/platform/input/dlib_face_detector.h"
#include "myoface/platform/input/face_detection.h"
#include "myoface/runtime/landmark_detector.h"

namespace myoface::platform {

/// Debian's 68-point model (libdlib-data), dlib format.
constexpr const char* kDebianDlibLandmarkModel =
    "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

/// The landmark model used when none is given: the compact model the package installs
/// (built from Debian's at build time; <datadir>/myoface/face68.myl) when that file exists,
/// else Debian's dlib model.
std::string DefaultLandmarkModel();

/// Full detection at least every this many frames, by default (the one declaration that
/// `myoface run --redetect-every` also takes its default from).
constexpr int kDefaultRedetectEvery = 30;

/// Configuration of the dlib detector.
struct DlibDetectorOptions {
  /// The 68-point shape predictor: a dlib .dat (any dlib-format 68-point model) or a
  /// compact .myl from `myoface compile-landmarks`, told apart by the file's first bytes.
  std::string model_path = DefaultLandmarkModel();
  /// Full detection at least every this many frames (0 = only when tracking is lost).
  int redetect_every = kDefaultRedetectEvery;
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
  /// Live sources: detections on the detector's own thread, reconciled with the track (see
  /// the file comment). Off: they run inside Detect() (files; identical results).
  bool background_detection = false;
  /// background_detection: a track this doubtful asks for a detection (it is still used).
  float doubtful_appearance_correlation = 0.9f;
  /// background_detection: ... or one whose aligned shape error is above this.
  float doubtful_shape_error = 0.08f;
  /// background_detection: doubtful tracks ask at most every this many frames.
  int min_search_interval = 5;
  /// background_detection: a detection agrees with the track when the boxes overlap by at
  /// least this (intersection over union); else it restarts the track.
  float agree_iou = 0.5f;
};

/// Counters since Init().
struct DlibDetectorStats {
  uint64_t frames = 0;
  uint64_t detections = 0;        ///< Full HOG detections (here or ahead).
  uint64_t detections_ahead = 0;  ///< ... of which computed ahead by a DetectionAhead.
  uint64_t ahead_rejected = 0;    ///< Detections ahead not for this frame (digest/size differ).
  uint64_t tracked = 0;           ///< Frames served by tracking alone.
  uint64_t lost = 0;              ///< Fit check failures (forced a re-detection).
  uint64_t left_frame = 0;        ///< Tracked box left the image (forced a re-detection).
  uint64_t no_face = 0;           ///< Frames without a face.
  // background_detection only (detections then counts the searches that came back):
  uint64_t searches = 0;       ///< Searches handed to the detector's thread.
  uint64_t found_near = 0;     ///< ... that found the face near the last one.
  uint64_t search_misses = 0;  ///< ... that found no face.
  uint64_t refreshed = 0;      ///< ... whose box agreed with the track and refreshed it.
  uint64_t restarts = 0;       ///< ... whose box restarted tracking.
  uint64_t doubtful = 0;       ///< Tracked frames the fit check called doubtful.
};

/// See the file comment. Landmarks::detection_score is the HOG score of the detection; on
/// tracked frames, that of the detection the track started from. Per-point confidence: dlib gives
/// none; a point inside the image gets 1.0 and a point the predictor placed outside it gets 0.0
/// (docs/platform.md).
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
  /// DlibDetectorOptions::background_detection, as constructed.
  bool background_detection() const;
  /// Appearance correlation of the last tracked frame with the last detection (fit check).
  float last_appearance_correlation() const;
  /// Changes DlibDetectorOptions::redetect_every after Init().
  void set_redetect_every(int frames);
  /// Changes DlibDetectorOptions::detect_threshold after Init() (lower finds more, weaker faces).
  void set_detect_threshold(double threshold);
  /// Takes full detections from `ahead` when it has them (null = always detect here).
  /// `ahead` must outlive its use; it is called from the thread that calls Detect().
  void set_detection_ahead(DetectionAhead* ahead);
  /// Attaches a stage that computes scheduled detections ahead (the pipelined run's second
  /// reader of the same file): started by BeginPipelinedRun, used by Detect() until
  /// EndPipelinedRun stops it. Not owned; null detaches.
  void attach_detection_ahead(DetectionAhead* stage);

  // The frame loop's hooks (LandmarkDetector): the attached stage, the detections, the
  // summary lines.
  void BeginPipelinedRun(uint64_t next_frame) override;
  void EndPipelinedRun() override;
  uint64_t detections() const override;
  uint64_t detections_ahead() const override;
  void PrintSummary(std::FILE* out) const override;

  /// background_detection: blocks until the search in flight (if any) has finished, so
  /// that the next Detect() reconciles it. For tests that need a run to be deterministic.
  void WaitForSearch();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// True when this build has the dlib detector (MYOFACE_WITH_DLIB).
bool DlibSupportBuiltIn();

}  // namespace myoface::platform

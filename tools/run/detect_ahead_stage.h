#pragma once
// DetectAheadStage: the third stage of the pipelined run loop (`--threads 2` on a file
// input). A full HOG detection costs 10-15 tracked frames (docs/performance.md), and the
// tracker schedules one every `redetect_every` frames, so the frame it will fall on is
// known in advance. This stage has its own reader of the same file and its own HOG
// detector (dlib_face_detector.h): it skips forward to the scheduled frame
// (FrameSource::Skip: image files are not even read), decodes and detects the
// face there on the second core while tracking goes on, and hands the result to the
// tracker through DetectionAhead. The tracker uses it only for that exact frame (number,
// size and pixel digest checked), so the landmarks, and every output, are those of the
// single-threaded run (tests/run/detect_ahead_test.cpp).
//   - The tracker reaches the frame while the stage is still on its way or detecting:
//     it waits for the result (the wait is what the detection would have cost it anyway).
//   - The track is lost before the scheduled frame: the tracker detects that frame itself
//     and schedules the next; what the stage computed for the old schedule is unused.
//   - The second reader fails or ends early: the stage stops and the tracker detects
//     everything itself, as with --threads 1.
// Live cameras and pipes cannot be read twice, so their runs have no detect-ahead stage:
// the detector runs their detections on a thread of its own (background_detection).
// Memory: a second source (its frame buffer) and a second detection image; no allocation
// per frame in this file. dlib's HOG detector allocates per detection on this thread as it
// does on the tracker's (dlib's own allocations, counted separately in the performance doc).
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "myoface/platform/input/dlib_face_detector.h"
#include "myoface/platform/input/face_detection.h"
#include "myoface/runtime/frame_source.h"

namespace myoface::run {

/// Counters of the stage (a snapshot).
struct DetectAheadStats {
  uint64_t frames_read = 0;     ///< Frames its reader passed (skipped or decoded).
  uint64_t frames_decoded = 0;  ///< ... of which decoded (the targets).
  uint64_t detections = 0;      ///< Detections it computed.
  uint64_t taken = 0;           ///< ... that the tracker used.
  uint64_t waits = 0;           ///< Times the tracker waited for one.
};

/// See the file comment.
class DetectAheadStage final : public platform::DetectionAhead {
 public:
  DetectAheadStage() = default;
  ~DetectAheadStage() override;
  DetectAheadStage(const DetectAheadStage&) = delete;
  DetectAheadStage& operator=(const DetectAheadStage&) = delete;

  /// Opens `source` (a second reader of the run's input, not yet opened) and sizes the
  /// detector exactly as the tracker's (same limits, downscale and threshold).
  Status Init(std::unique_ptr<FrameSource> source, int max_width, int max_height,
              int detect_max_width, double threshold);
  /// Starts the thread; the first detection is of frame `first_frame`.
  void Start(uint64_t first_frame) override;
  /// Stops and joins the thread (returns within one detection). Safe to call twice.
  void Stop() override;
  /// "(the stage detected ..., the tracker waited for it ... times)" and why it stopped
  /// early, if it did: the summary's words after the detector's count of detections ahead.
  void PrintSummary(std::FILE* out) override;

  bool Take(const GrayView& frame, platform::FaceDetection* out) override;
  void Schedule(uint64_t frame) override;

  /// Counters so far.
  DetectAheadStats stats();
  /// Why the stage stopped before the end of the run (ok while it runs).
  Status end_status();

 private:
  void Loop();
  // True while the stage may still deliver a detection of `frame` (mu_ held).
  bool Coming(uint64_t frame) const;

  std::unique_ptr<FrameSource> source_;
  platform::DlibFaceDetector detector_;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  // Shared state, under mu_.
  uint64_t target_ = 0;     // frame number to detect next
  uint64_t next_read_ = 0;  // frames below this number are gone from the reader
  bool busy_ = false;       // detecting frame `busy_frame_`
  uint64_t busy_frame_ = 0;
  bool have_result_ = false;
  platform::FaceDetection result_;
  bool stop_ = false;
  bool finished_ = false;  // reader ended or failed: nothing more is coming
  bool running_ = false;
  Status end_status_;
  DetectAheadStats stats_;
};

}  // namespace myoface::run

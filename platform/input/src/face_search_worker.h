#pragma once
// FaceSearchWorker: the face searches of a live DlibLandmarkDetector, on a thread of their
// own. A live source (a camera, a pipe) cannot wait 20-250 ms for a HOG detection, so the
// tracker hands a copy of a recent frame to this worker and goes on tracking; the result
// comes back a frame or more later and the tracker reconciles it with its track
// (dlib_landmark_detector.cpp). Each search looks near the last face first
// (DlibFaceDetector::DetectFacesNear: a 2x2-face region, downscaled), and only when
// nothing is there at the whole frame.
// One search at a time: Submit() refuses while one is queued, running or unpolled. The
// pixel buffer, the detection image and the thread are made in Init(); Submit() and
// Poll() do not allocate (dlib's HOG detector allocates inside the search, on this
// thread).
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "myoface/platform/input/dlib_face_detector.h"

namespace myoface::platform {

/// The outcome of one search.
struct FaceSearch {
  uint32_t ticket = 0;  ///< Submit()'s ticket.
  uint64_t frame = 0;   ///< GrayView::frame of the frame searched.
  bool found = false;   ///< A face was found (box, score valid).
  bool near = false;    ///< ... in the neighbourhood of the last face (no whole-frame search).
  FaceBox box;          ///< Full-resolution pixels of the searched frame.
  float score = 0;      ///< HOG score.
  double seconds = 0;   ///< How long the search took.
};

/// See the file comment.
class FaceSearchWorker {
 public:
  FaceSearchWorker() = default;
  ~FaceSearchWorker();
  FaceSearchWorker(const FaceSearchWorker&) = delete;
  FaceSearchWorker& operator=(const FaceSearchWorker&) = delete;

  /// Sizes the frame copy and the detector (as DlibFaceDetector::Init) and starts the
  /// thread.
  Status Init(int max_width, int max_height, int detect_max_width, double threshold);
  /// Stops and joins the thread (returns within one search). Safe to call twice.
  void Stop();
  /// Copies `frame` and queues a search of it: near `last` first when it is given, then
  /// the whole frame. False (nothing queued) while the previous search is not polled yet.
  bool Submit(const GrayView& frame, const FaceBox* last, uint32_t ticket);
  /// True (with *out) once when a search has finished; never blocks.
  bool Poll(FaceSearch* out);
  /// True when a search is queued or running (its result not ready yet).
  bool Busy();
  /// Blocks until no search is queued or running (its result is then ready to Poll()).
  void WaitUntilDone();
  /// Changes the HOG threshold from the next search on.
  void set_threshold(double threshold);

 private:
  enum class State { kIdle, kQueued, kRunning, kDone };
  void Loop();

  DlibFaceDetector detector_;  // used by the worker thread only
  std::vector<uint8_t> pixels_;
  GrayView view_;  // the copy, tightly packed in pixels_
  FaceBox last_;
  bool have_last_ = false;
  uint32_t ticket_ = 0;
  double threshold_ = 0;  // the next search's threshold
  State state_ = State::kIdle;
  FaceSearch result_;
  bool stop_ = false;
  std::mutex mu_;
  std::condition_variable cv_;
  std::thread thread_;
};

}  // namespace myoface::platform

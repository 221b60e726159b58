#pragma once
// Landmark CSV sequences: landmarks from any tracker, one frame per row, so they can drive
// the solver without images (and tests can run without dlib).
//
//   frame,x0,y0,x1,y1,...,x67,y67
//   0,203.5,118.25,...
//   1,,,204.0,119.0,...        <- empty (or "nan") = missing point
//
// The header fixes the point count (any count 1..kMaxLandmarks). Frame numbers must
// increase. Reading goes through a fixed line buffer and a reader buffer sized at Open():
// no allocation per row. A FIFO is read through waits a stop ends (RequestStop,
// WatchStopFlag; src/fd_reader.h). The writer is sinks::LandmarkCsvWriter
// (platform/sinks/landmark_csv_writer.h).
#include <csignal>
#include <memory>
#include <string>

#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"
#include "myoface/runtime/frame_source.h"
#include "myoface/runtime/landmark_detector.h"

namespace myoface::platform {

class FdReader;

/// Longest CSV row accepted, bytes (128 points x 2 values x ~24 chars fit).
constexpr int kMaxLandmarkCsvLine = 8192;

/// Reads a landmark CSV row by row: Open() -> Next()* -> Close(), like a FrameSource.
class LandmarkCsvSource {
 public:
  explicit LandmarkCsvSource(std::string path);
  ~LandmarkCsvSource();
  LandmarkCsvSource(const LandmarkCsvSource&) = delete;
  LandmarkCsvSource& operator=(const LandmarkCsvSource&) = delete;

  /// Opens the file (a regular file or a FIFO) and validates the header row.
  Status Open();
  /// Next row into `out`: kFrame; kEnd at end of file (and when a stop was asked for
  /// while the read waited); kSkipped for a malformed row (`why` names file and line; the
  /// next call goes on with the next row).
  /// A row whose points are all missing gives out->success = false.
  FrameResult Next(Landmarks* out, Status* why);
  /// Closes the file. Safe to call twice.
  void Close();
  /// Points per row, from the header (valid after Open()).
  int point_count() const { return point_count_; }
  /// 1-based line number of the row last read (for messages).
  int line_number() const { return line_; }
  /// The file name.
  const char* path() const { return path_.c_str(); }
  /// As FrameSource::RequestStop / WatchStopFlag: end a read that waits on a FIFO.
  void RequestStop();
  void WatchStopFlag(const volatile std::sig_atomic_t* flag);

 private:
  std::string path_;
  std::unique_ptr<FdReader> reader_;  // made with the source: RequestStop() may come at once
  int point_count_ = 0;
  int line_ = 0;
  long long last_frame_ = -1;
  char line_buffer_[kMaxLandmarkCsvLine + 2] = {};
};

/// A LandmarkDetector that ignores the image and returns the CSV row whose frame number
/// matches the frame's (reading forward). A frame with no row gives success = false.
class LandmarkFileDetector final : public LandmarkDetector {
 public:
  explicit LandmarkFileDetector(std::string path);
  /// Opens the file (the size arguments are not needed).
  Status Init(int max_width, int max_height) override;
  /// The row for frame.frame; frames must be requested in increasing order.
  Status Detect(const GrayView& frame, Landmarks* out) override;
  /// Rewinds to the first row.
  void Reset() override;

 private:
  LandmarkCsvSource source_;
  Landmarks pending_;  // row read ahead (frame number greater than the last asked)
  bool has_pending_ = false;
  bool at_end_ = false;
};

}  // namespace myoface::platform

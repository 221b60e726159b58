#pragma once
// LandmarkCsvWriter: `myoface run --record-landmarks out.csv`, the CSV landmark sequence
// format of the platform input (readable by its landmark-file source):
//   frame,x0,y0,x1,y1,...,x67,y67
// one row per frame, pixels with 3 decimals; a missing point (NaN, confidence 0, or no
// face on the frame) is an empty cell pair.
#include <cstddef>

#include "myoface/platform/sinks/record_file.h"
#include "myoface/solver/landmarks.h"

namespace myoface::sinks {

/// Writer of the landmark CSV.
class LandmarkCsvWriter {
 public:
  static constexpr std::size_t kMaxRowBytes = 24 + kMaxLandmarks * 2 * 16;

  /// Opens `path` and writes the header for `num_points` points (1..kMaxLandmarks).
  Status Open(const char* path, int num_points = 68, LogFn log = LogToStderr, void* log_ctx = nullptr);
  /// Appends one row (points beyond landmarks.count are empty).
  void Write(const Landmarks& landmarks);
  void Flush() { file_.Flush(); }
  Status Close();

  const RecordStats& stats() const { return file_.stats(); }
  uint64_t rows() const { return rows_; }

 private:
  int num_points_ = 0;
  uint64_t rows_ = 0;
  char row_[kMaxRowBytes];
  RecordFile file_;
};

}  // namespace myoface::sinks

#pragma once
// LandmarkCsvWriter: the one writer of the CSV landmark sequence format that the platform
// input reads back (LandmarkCsvSource, `--landmarks FILE`), used by
// `myoface run --record-landmarks out.csv` and `myoface detect --csv out.csv`:
//   frame,x0,y0,x1,y1,...,x67,y67
// one row per frame, pixels with 3 decimals; a missing point (NaN, or no face on the
// frame) is an empty cell pair, and so is a coordinate the reader would refuse (|v| >= 1e6),
// so every row written can be read. Rows go through a fixed buffer: no allocation.
#include <cstddef>

#include "myoface/core/ibug68.h"
#include "myoface/core/landmarks.h"
#include "myoface/platform/sinks/record_file.h"
#include "myoface/runtime/frame_sink.h"

namespace myoface::sinks {

/// Writer of the landmark CSV.
class LandmarkCsvWriter final : public FrameSink {
 public:
  static constexpr std::size_t kMaxRowBytes = 24 + kMaxLandmarks * 2 * 16;

  /// Opens `path` ("-" = standard output) and writes the header for `num_points` points
  /// (1..kMaxLandmarks).
  Status Open(const char* path, int num_points = kIbugPoints, LogFn log = LogToStderr,
              void* log_ctx = nullptr);
  /// Appends one row (points beyond landmarks.count are empty). A failed write is logged
  /// once and counted; Close() reports it.
  void Write(const Landmarks& landmarks);
  Status Flush() override;
  Status Close() override;

  // FrameSink: a row per frame; a frame without landmarks is an error (nothing written).
  const char* name() const override { return "record-landmarks"; }
  SinkKind kind() const override { return SinkKind::kFile; }
  Status Consume(const StreamFrame& frame) override;
  SinkCounters counters() const override;
  void PrintSummary(std::FILE* out) const override;

  const RecordStats& stats() const { return file_.stats(); }
  uint64_t rows() const { return rows_; }

 private:
  int num_points_ = 0;
  uint64_t rows_ = 0;
  char row_[kMaxRowBytes];
  RecordFile file_;
};

}  // namespace myoface::sinks

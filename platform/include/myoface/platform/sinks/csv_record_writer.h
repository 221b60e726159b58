#pragma once
// CsvRecordWriter: `myoface run --record out.csv`. Header
//   frame,time,success,yaw,pitch,roll,tx,ty,scale,<muscle names>,expr_<name>...,AU<nn>...,
//   arkit_<name>... (the 39 ARKit shapes the retargeting maps, ArkitMapped)
// then one row per frame, formatted into a fixed buffer (no allocation per frame).
// Pose angles in degrees, tx/ty in pixels, scale in pixels per model unit, floats with
// 7 significant digits ("%.7g"), non-finite values as an empty cell.
#include <cstddef>

#include "myoface/platform/sinks/record_file.h"
#include "myoface/runtime/frame_sink.h"
#include "myoface/runtime/stream_frame.h"

namespace myoface::sinks {

/// Writer of the per-frame CSV record.
class CsvRecordWriter final : public FrameSink {
 public:
  /// Bytes of one formatted row (fits 9 + 64 + 16 + 32 columns of 16 characters).
  static constexpr std::size_t kMaxRowBytes = 8192;

  /// Opens `path` (error naming it if it cannot be created) and checks the names.
  /// The header is written with the first frame, when the AU columns are known.
  Status Open(const char* path, const StreamNames& names, LogFn log = LogToStderr,
              void* log_ctx = nullptr);
  /// Appends one row. Fails only when the frame does not fit the names; write errors
  /// are counted in stats() and reported once.
  /// `arkit`: the frame's 52 ARKit values (ReceiverValues::arkit); null writes empty cells.
  Status Write(const FaceState& state, const float* arkit = nullptr);
  /// Flushes buffered rows to the file.
  Status Flush() override;
  /// Flushes and closes; error if any write failed.
  Status Close() override;

  // FrameSink: a row per frame (the ARKit cells from the frame's retargeted values).
  const char* name() const override { return "record"; }
  SinkKind kind() const override { return SinkKind::kFile; }
  Status Consume(const StreamFrame& frame) override;
  SinkCounters counters() const override;
  void PrintSummary(std::FILE* out) const override;

  const RecordStats& stats() const { return file_.stats(); }
  uint64_t rows() const { return rows_; }

  /// Formats the header line (with '\n') into buf; returns its length (0 if it does not fit).
  std::size_t FormatHeader(char* buf, std::size_t capacity) const;
  /// Formats one row (with '\n'); returns its length (0 if it does not fit).
  std::size_t FormatRow(const FaceState& state, const float* arkit, char* buf,
                        std::size_t capacity) const;

 private:
  StreamNames names_;
  int num_aus_ = 0;
  int au_numbers_[kMaxActionUnits] = {};
  bool header_written_ = false;
  uint64_t rows_ = 0;
  char row_[kMaxRowBytes];
  RecordFile file_;
};

}  // namespace myoface::sinks

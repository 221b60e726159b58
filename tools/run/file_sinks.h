#pragma once
// FileSinks: the file outputs of `myoface run` (--record, --record-landmarks, --fap).
// A file that cannot be opened or written is reported and counted, and the run goes on
// without it: a full SD card must not stop the UDP stream.
#include <cstdio>
#include <functional>
#include <memory>

#include "myoface/platform/sinks/csv_record_writer.h"
#include "myoface/platform/sinks/fap_writer.h"
#include "myoface/platform/sinks/landmark_csv_writer.h"
#include "myoface/runtime/rig.h"
#include "run_options.h"

namespace myoface::run {

/// The optional file sinks of one run.
class FileSinks {
 public:
  using Logger = std::function<void(const char*)>;

  /// Opens the files the options name. Failures are logged and leave that sink off.
  void Init(const RunOptions& opts, const Rig& rig, const sinks::StreamNames& names,
            Logger log);
  /// Writes one frame to every open file sink (no allocation).
  void Write(const sinks::StreamFrame& frame, const Landmarks& landmarks);
  /// Write errors so far, all files together (open failures included).
  uint64_t errors() const;
  /// One line per open sink: path, rows, errors.
  void PrintSummary(std::FILE* out) const;
  /// Flushes and closes everything (also done by the destructor).
  void Close();
  ~FileSinks();

 private:
  static void LogThunk(void* ctx, const char* line);
  Logger log_;
  uint64_t open_failures_ = 0;
  bool closed_ = false;
  std::unique_ptr<sinks::CsvRecordWriter> csv_;
  std::unique_ptr<sinks::LandmarkCsvWriter> landmarks_;
  std::unique_ptr<sinks::FapWriter> fap_;
  float neutral_points3d_[68 * 3] = {};
};

}  // namespace myoface::run

#pragma once
// RecordFile: an append-only output file with its own fixed buffer, for the CSV and FAP
// recorders. Open may allocate nothing but the kernel's file; Append copies into the
// buffer and writes it out with write(2) when full. Each Append is one unit (a CSV row,
// a FAP frame) and the file only ever holds whole units: a failing write (disk full,
// file too large, I/O error) cuts the file back to the end of the last whole unit
// (ftruncate; for a pipe nothing can be taken back) and stops the file: it is reported
// once through the LogFn, later units are only counted as dropped (appending after a
// freed disk spliced half rows), and Close() returns the error so the run's status says
// data was lost. The run itself goes on.
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "myoface/core/status.h"
#include "myoface/platform/sinks/send_stats.h"
#include "myoface/runtime/frame_sink.h"

namespace myoface::sinks {

/// Bytes of a record file's path, NUL included.
constexpr int kMaxRecordPathBytes = 512;

/// Counters of a record file.
struct RecordStats {
  uint64_t bytes_written = 0;
  uint64_t write_errors = 0;   ///< Failed write(2) calls.
  uint64_t bytes_dropped = 0;  ///< Bytes lost to those failures (and appended after).
  int last_errno = 0;
};

/// A buffered append-only file.
class RecordFile {
 public:
  static constexpr std::size_t kBufferBytes = 32 * 1024;
  /// Units (Appends) held in the buffer at most: their ends are kept so a write that
  /// fails part-way keeps every unit that made it whole.
  static constexpr std::size_t kMaxBufferedUnits = 1024;

  RecordFile() = default;
  ~RecordFile();
  RecordFile(const RecordFile&) = delete;
  RecordFile& operator=(const RecordFile&) = delete;

  /// Creates/truncates `path` ("-": standard output, as OpenStandardOutput). `what` names
  /// the recorder in messages ("csv record").
  Status Open(const char* path, const char* what, LogFn log, void* log_ctx);
  /// Writes to a duplicate of standard output instead (path "stdout" in messages), so the
  /// rows share the shell's file offset; Close() closes only the duplicate.
  Status OpenStandardOutput(const char* what, LogFn log, void* log_ctx);
  /// Appends bytes; flushes first when they would not fit. Never fails the caller.
  void Append(const char* data, std::size_t size);
  /// Writes the buffer out. Returns false if a write failed (already counted/logged).
  bool Flush();
  /// Overwrites bytes at `offset` (after flushing), e.g. a header's frame count; also
  /// after the file stopped (it needs no new space).
  bool WriteAt(std::size_t offset, const char* data, std::size_t size);
  /// Flushes and closes; returns an error Status if any write ever failed.
  Status Close();

  /// A header field that counts the file's units, kept right by EmergencyFlushAll(): at
  /// `offset`, `width` characters, the units written minus `uncounted` (e.g. the header
  /// itself), left-aligned and space-padded (printf "%-<width>llu"). width 0 = none.
  void SetCountField(std::size_t offset, int width, uint64_t uncounted);

  /// For a process about to _exit on a second stop signal: writes every open record
  /// file's buffered whole units with write(2), then its count field with pwrite(2).
  /// Async-signal-safe: no locks, no allocation, no stdio. A file that the interrupted
  /// code was writing at that moment is left as it is (its bytes on disk are whole units;
  /// writing its buffer too could repeat or split them).
  static void EmergencyFlushAll();

  bool is_open() const { return fd_ >= 0; }
  /// False for a pipe or terminal (standard output, usually): WriteAt cannot work there.
  bool seekable() const;
  /// Whole units in the file (Appends written out and kept).
  uint64_t units_written() const { return units_written_; }
  /// True once a write failed: nothing more is appended.
  bool stopped() const { return stopped_; }
  const RecordStats& stats() const { return stats_; }
  const char* path() const { return path_; }

 private:
  /// Closes any open file and resets stats and the name/log for a new Open*.
  void Begin(const char* what, LogFn log, void* log_ctx);
  void Fail(int err, std::size_t dropped);
  /// write(2)s `units` whole units; on failure cuts back to the last whole one and stops.
  bool WriteUnits(const char* data, std::size_t size, uint64_t units);

  int fd_ = -1;
  char path_[kMaxRecordPathBytes] = {};
  const char* what_ = "record";
  LogFn log_ = nullptr;
  void* log_ctx_ = nullptr;
  bool reported_ = false;
  bool stopped_ = false;
  uint64_t units_written_ = 0;
  uint64_t units_buffered_ = 0;
  uint32_t unit_ends_[kMaxBufferedUnits] = {};  // end offset of each buffered unit
  // Set while a member writes or changes the buffer: EmergencyFlushAll() skips the file.
  volatile std::sig_atomic_t busy_ = 0;
  std::size_t count_offset_ = 0;
  int count_width_ = 0;
  uint64_t count_uncounted_ = 0;
  void Register();  // into the table EmergencyFlushAll() walks
  void Unregister();
  void EmergencyFlush();
  RecordStats stats_;
  std::size_t used_ = 0;
  char buffer_[kBufferBytes];
};

/// The FrameSink side every record writer shares (Flush, counters), one copy for all.
/// Flush: kIoError naming `what` once the file stopped after a failed write (that failure
/// was logged when it happened).
Status FlushRecord(RecordFile* file, const char* what);
/// `units` frames delivered (a row or FAP frame each), the file's write errors lost.
SinkCounters RecordCounters(uint64_t units, const RecordStats& stats);

/// The end-of-run summary line of a record file: "<what>: N rows, B bytes, E write errors".
void PrintRecordSummary(std::FILE* out, const char* what, uint64_t rows, const RecordStats& stats);

}  // namespace myoface::sinks

#pragma once
// FdReader: buffered reads from a file descriptor (a regular file, standard input, a
// FIFO) that a stop request ends, for the inputs a run streams from (Y4M video, landmark
// CSV). A pipe's writer can stall for ever; a read blocked in read(2) could only be ended
// by a signal delivered to that very thread (EINTR), which neither a handler that runs on
// another thread nor a thread with the stop signals blocked gets. So a read of anything
// but a regular file first waits in poll(2) for at most kStopPollMs, then looks at the
// stop flags (RequestStop from any thread, or a signal handler's flag, WatchStopFlag) and
// waits again: a stop ends the read within one poll period, whichever thread the signal
// landed on. An EINTR only brings that look forward. A regular file never waits: it is
// read directly, and can be sought (a looping Y4M).
// One buffer, sized at Open(); the reads never allocate.
#include <sys/types.h>

#include <atomic>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace myoface::platform {

/// The longest a read waits in poll() before it looks at the stop flags again, ms: short
/// enough that a stop is prompt, long enough that a stalled input costs no CPU.
constexpr int kStopPollMs = 50;

/// What a read of an FdReader found.
enum class ReadStatus {
  kOk,           ///< What was asked for (ReadExact: every byte; ReadLine: see there).
  kEnd,          ///< The end of the input came first (the writer closed, end of file).
  kInterrupted,  ///< A stop was asked for while the read waited for input.
  kError,        ///< read(2) or poll(2) failed: error() is its errno.
};

/// See the file comment.
class FdReader {
 public:
  /// The buffer Open() sizes unless told otherwise: a few pipe loads.
  static constexpr std::size_t kDefaultBufferBytes = 64 * 1024;

  FdReader() = default;
  ~FdReader();
  FdReader(const FdReader&) = delete;
  FdReader& operator=(const FdReader&) = delete;

  /// Reads from `fd` from its current offset (closed by Close() when `owns`), through a
  /// buffer of `buffer_bytes` allocated here (kept from an earlier Open() when it is as
  /// large). Returns 0, or an errno (fstat failed; `fd` is then not taken). The stop
  /// flags are not reset: a reader asked to stop stays stopped.
  int Open(int fd, bool owns, std::size_t buffer_bytes = kDefaultBufferBytes);
  /// Closes the descriptor if owned. Safe to call twice.
  void Close();
  bool is_open() const { return fd_ >= 0; }
  /// A regular file: read without waiting, Tell()/Seek() work.
  bool regular() const { return regular_; }

  /// Reads up to and including the next '\n', at most `cap` - 1 bytes, into `line`
  /// (NUL-terminated), as fgets does; `*len` is the number of bytes stored. kOk when any
  /// were: a whole line ends in '\n'; one cut short by `cap` or by the end of the input
  /// does not (the caller tells them apart by `*len`). kEnd when the input had ended
  /// before the first byte; kInterrupted / kError whatever was stored.
  ReadStatus ReadLine(char* line, std::size_t cap, std::size_t* len);
  /// Reads exactly `n` bytes into `out`. kOk when all came; else `*got` says how many.
  ReadStatus ReadExact(void* out, std::size_t n, std::size_t* got);
  /// Discards up to and including the next '\n' (the rest of an over-long line).
  ReadStatus SkipLine();

  /// Regular files: the offset of the next byte a read gives (-1 for anything else).
  off_t Tell() const;
  /// Regular files: the next read starts at `offset`. False for anything else, or when
  /// lseek fails.
  bool Seek(off_t offset);

  /// Ends a read that waits for input within one poll period, and every later wait at
  /// once (kInterrupted). Thread-safe and async-signal-safe (a lock-free atomic store).
  void RequestStop() { stop_.store(true, std::memory_order_release); }
  /// A signal handler's stop flag (non-zero = stop), looked at with RequestStop's between
  /// poll periods; null = none. The flag must outlive its use here.
  void WatchStopFlag(const volatile std::sig_atomic_t* flag) {
    watched_.store(flag, std::memory_order_release);
  }
  /// Either flag is set.
  bool stop_requested() const;
  /// The errno of the last kError.
  int error() const { return error_; }

 private:
  // Waits until `fd_` can be read (not for a regular file): kOk, kInterrupted or kError.
  ReadStatus Wait();
  // One read(2) of at most `cap` bytes into `dst` after Wait(); *n = bytes read (0 = end).
  ReadStatus ReadSome(uint8_t* dst, std::size_t cap, std::size_t* n);
  // Refills the empty buffer: kOk with at least one byte, else why not.
  ReadStatus Fill();

  int fd_ = -1;
  bool owns_ = false;
  bool regular_ = false;
  std::unique_ptr<uint8_t[]> buffer_;
  std::size_t capacity_ = 0;
  std::size_t begin_ = 0, end_ = 0;  // the unread bytes are buffer_[begin_, end_)
  off_t offset_ = 0;                 // regular files: the file offset of buffer_[end_]
  int error_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<const volatile std::sig_atomic_t*> watched_{nullptr};
};

}  // namespace myoface::platform

#include "myoface/platform/sinks/record_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace myoface::sinks {
namespace {

// The open record files, for EmergencyFlushAll() (a signal handler): fixed, lock-free.
constexpr int kMaxOpenRecordFiles = 32;
std::atomic<RecordFile*> g_open[kMaxOpenRecordFiles];

// Marks a file busy for the scope (EmergencyFlushAll() leaves it alone meanwhile);
// nests (Append flushes), so the outermost scope clears it.
struct BusyScope {
  explicit BusyScope(volatile std::sig_atomic_t* b) : busy(b), was(*b) { *busy = 1; }
  ~BusyScope() { *busy = was; }
  volatile std::sig_atomic_t* busy;
  std::sig_atomic_t was;
};

// Async-signal-safe "%-<width>llu" into out[width].
void FormatCount(uint64_t v, int width, char* out) {
  char digits[24];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 && n < 24);
  int k = 0;
  while (n > 0 && k < width) out[k++] = digits[--n];
  while (k < width) out[k++] = ' ';
}

}  // namespace

RecordFile::~RecordFile() {
  if (fd_ >= 0) {
    Flush();
    Unregister();
    ::close(fd_);
  }
}

void RecordFile::Register() {
  for (auto& slot : g_open) {
    RecordFile* expected = nullptr;
    if (slot.compare_exchange_strong(expected, this)) return;
  }
  // More open record files than the table holds: this one is not emergency-flushed.
}

void RecordFile::Unregister() {
  for (auto& slot : g_open) {
    RecordFile* expected = this;
    if (slot.compare_exchange_strong(expected, nullptr)) return;
  }
}

void RecordFile::SetCountField(std::size_t offset, int width, uint64_t uncounted) {
  count_offset_ = offset;
  count_width_ = width < 0 ? 0 : (width > 20 ? 20 : width);
  count_uncounted_ = uncounted;
}

void RecordFile::EmergencyFlush() {
  if (busy_ || fd_ < 0 || stopped_) return;
  std::size_t off = 0;
  while (off < used_) {
    const ssize_t n = ::write(fd_, buffer_ + off, used_ - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // a full disk now: what is on disk stays as it is
    off += static_cast<std::size_t>(n);
  }
  const uint64_t units = units_written_ + units_buffered_;
  if (count_width_ > 0 && units >= count_uncounted_) {
    char field[20];
    FormatCount(units - count_uncounted_, count_width_, field);
    (void)::pwrite(fd_, field, static_cast<std::size_t>(count_width_),
                   static_cast<off_t>(count_offset_));
  }
}

void RecordFile::EmergencyFlushAll() {
  for (auto& slot : g_open) {
    RecordFile* f = slot.load();
    if (f != nullptr) f->EmergencyFlush();
  }
}

void RecordFile::Begin(const char* what, LogFn log, void* log_ctx) {
  if (fd_ >= 0) (void)Close();
  stats_ = RecordStats{};
  used_ = 0;
  reported_ = false;
  stopped_ = false;
  units_written_ = 0;
  units_buffered_ = 0;
  what_ = what != nullptr ? what : "record";
  log_ = log;
  log_ctx_ = log_ctx;
}

Status RecordFile::Open(const char* path, const char* what, LogFn log, void* log_ctx) {
  Begin(what, log, log_ctx);
  if (path == nullptr || path[0] == '\0') {
    return Status::Error(StatusCode::kInvalidArgument, "%s: empty output path", what_);
  }
  // "-" is standard output, as everywhere on the command line (--record -, --fap -).
  if (std::strcmp(path, "-") == 0) return OpenStandardOutput(what, log, log_ctx);
  if (std::strlen(path) >= sizeof path_) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: path longer than %zu bytes", what_,
                         sizeof path_ - 1);
  }
  int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return Status::Error(StatusCode::kIoError, "%s: cannot create \"%s\": %s", what_, path,
                         std::strerror(errno));
  }
  std::snprintf(path_, sizeof path_, "%s", path);
  fd_ = fd;
  Register();
  return Status::Ok();
}

Status RecordFile::OpenStandardOutput(const char* what, LogFn log, void* log_ctx) {
  Begin(what, log, log_ctx);
  const int fd = ::fcntl(STDOUT_FILENO, F_DUPFD_CLOEXEC, 0);
  if (fd < 0)
    return Status::Error(StatusCode::kIoError, "%s: standard output: %s", what_,
                         std::strerror(errno));
  std::snprintf(path_, sizeof path_, "stdout");
  fd_ = fd;
  Register();
  return Status::Ok();
}

bool RecordFile::seekable() const { return fd_ >= 0 && ::lseek(fd_, 0, SEEK_CUR) >= 0; }

void RecordFile::Fail(int err, std::size_t dropped) {
  ++stats_.write_errors;
  stats_.bytes_dropped += dropped;
  stats_.last_errno = err;
  if (!reported_ && log_ != nullptr) {
    char line[700];
    std::snprintf(line, sizeof line,
                  "%s \"%s\": write failed: %s; the file keeps its %llu whole rows and is closed "
                  "for writing (the run goes on; the exit status will say data was lost)",
                  what_, path_, std::strerror(err),
                  static_cast<unsigned long long>(units_written_));
    log_(log_ctx_, line);
  }
  reported_ = true;
}

bool RecordFile::Flush() {
  if (fd_ < 0 || used_ == 0) return !stopped_;
  BusyScope busy(&busy_);
  bool ok = WriteUnits(buffer_, used_, units_buffered_);
  used_ = 0;
  units_buffered_ = 0;
  return ok;
}

bool RecordFile::WriteUnits(const char* data, std::size_t size, uint64_t units) {
  if (stopped_) {
    stats_.bytes_dropped += size;
    return false;
  }
  std::size_t off = 0;
  int err = 0;
  while (off < size) {
    ssize_t n = ::write(fd_, data + off, size - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      err = n < 0 ? errno : EIO;
      break;
    }
    off += static_cast<std::size_t>(n);
  }
  if (err == 0) {
    stats_.bytes_written += size;
    units_written_ += units;
    return true;
  }
  // Back to the last whole unit: of the units that landed, the whole ones are kept and
  // the cut one is taken off again (for a pipe nothing can be taken back).
  std::size_t keep = 0;
  uint64_t kept_units = 0;
  if (data == buffer_) {
    while (kept_units < units && unit_ends_[kept_units] <= off) keep = unit_ends_[kept_units++];
  }
  if (off > keep && ::ftruncate(fd_, static_cast<off_t>(stats_.bytes_written + keep)) != 0) {
    keep = off;  // not truncatable (a pipe): what went out stays counted
  }
  stats_.bytes_written += keep;
  units_written_ += kept_units;
  stopped_ = true;
  Fail(err, size - keep);
  return false;
}

void RecordFile::Append(const char* data, std::size_t size) {
  if (fd_ < 0) return;
  BusyScope busy(&busy_);
  if (stopped_) {
    stats_.bytes_dropped += size;
    return;
  }
  if (used_ + size > kBufferBytes || units_buffered_ == kMaxBufferedUnits) Flush();
  if (size > kBufferBytes) {  // larger than the buffer: write straight through
    WriteUnits(data, size, 1);
    return;
  }
  std::memcpy(buffer_ + used_, data, size);
  used_ += size;
  unit_ends_[units_buffered_++] = static_cast<uint32_t>(used_);
}

bool RecordFile::WriteAt(std::size_t offset, const char* data, std::size_t size) {
  if (fd_ < 0) return false;
  Flush();
  BusyScope busy(&busy_);
  if (offset + size > stats_.bytes_written) return false;  // never past the whole units
  ssize_t n = ::pwrite(fd_, data, size, static_cast<off_t>(offset));
  if (n < 0 || static_cast<std::size_t>(n) != size) {
    Fail(n < 0 ? errno : EIO, size);
    return false;
  }
  return true;
}

Status RecordFile::Close() {
  if (fd_ < 0) return Status::Ok();
  Flush();
  Unregister();  // before the descriptor goes: a handler must never write to a reused one
  if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) {
    ++stats_.write_errors;
    stats_.last_errno = errno;
  }
  if (::close(fd_) != 0) {
    ++stats_.write_errors;
    stats_.last_errno = errno;
  }
  fd_ = -1;
  if (stats_.write_errors > 0) {
    return Status::Error(
        StatusCode::kIoError, "%s \"%s\": %llu write(s) failed, %llu bytes lost (last: %s)", what_,
        path_, static_cast<unsigned long long>(stats_.write_errors),
        static_cast<unsigned long long>(stats_.bytes_dropped), std::strerror(stats_.last_errno));
  }
  return Status::Ok();
}

Status FlushRecord(RecordFile* file, const char* what) {
  if (!file->Flush())
    return Status::Error(StatusCode::kIoError, "%s: the file stopped after a failed write", what);
  return Status::Ok();
}

SinkCounters RecordCounters(uint64_t units, const RecordStats& stats) {
  SinkCounters c;
  c.frames = c.units = units;
  c.errors = stats.write_errors;
  return c;
}

void PrintRecordSummary(std::FILE* out, const char* what, uint64_t rows, const RecordStats& stats) {
  std::fprintf(out, "%s: %llu rows, %llu bytes, %llu write errors\n", what,
               static_cast<unsigned long long>(rows),
               static_cast<unsigned long long>(stats.bytes_written),
               static_cast<unsigned long long>(stats.write_errors));
}

}  // namespace myoface::sinks

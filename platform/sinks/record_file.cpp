#include "myoface/platform/sinks/record_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace myoface::sinks {

RecordFile::~RecordFile() {
  if (fd_ >= 0) {
    Flush();
    ::close(fd_);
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
    return Status::Error(StatusCode::kInvalidArgument, "%s: path longer than %zu bytes", what_, sizeof path_ - 1);
  }
  int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return Status::Error(StatusCode::kIoError, "%s: cannot create \"%s\": %s", what_, path, std::strerror(errno));
  }
  std::snprintf(path_, sizeof path_, "%s", path);
  fd_ = fd;
  return Status::Ok();
}

Status RecordFile::OpenStandardOutput(const char* what, LogFn log, void* log_ctx) {
  Begin(what, log, log_ctx);
  const int fd = ::fcntl(STDOUT_FILENO, F_DUPFD_CLOEXEC, 0);
  if (fd < 0) return Status::Error(StatusCode::kIoError, "%s: standard output: %s", what_, std::strerror(errno));
  std::snprintf(path_, sizeof path_, "stdout");
  fd_ = fd;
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
                  what_, path_, std::strerror(err), static_cast<unsigned long long>(units_written_));
    log_(log_ctx_, line);
  }
  reported_ = true;
}

bool RecordFile::Flush() {
  if (fd_ < 0 || used_ == 0) return !stopped_;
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
    return Status::Error(StatusCode::kIoError, "%s \"%s\": %llu write(s) failed, %llu bytes lost (last: %s)",
                         what_, path_, static_cast<unsigned long long>(stats_.write_errors),
                         static_cast<unsigned long long>(stats_.bytes_dropped), std::strerror(stats_.last_errno));
  }
  return Status::Ok();
}

void PrintRecordSummary(std::FILE* out, const char* what, uint64_t rows, const RecordStats& stats) {
  std::fprintf(out, "%s: %llu rows, %llu bytes, %llu write errors\n", what,
               static_cast<unsigned long long>(rows),
               static_cast<unsigned long long>(stats.bytes_written),
               static_cast<unsigned long long>(stats.write_errors));
}

}  // namespace myoface::sinks

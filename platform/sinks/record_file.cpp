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
    std::snprintf(line, sizeof line, "%s \"%s\": write failed: %s (the run goes on; further failures are "
                  "counted, not logged)", what_, path_, std::strerror(err));
    log_(log_ctx_, line);
  }
  reported_ = true;
}

bool RecordFile::Flush() {
  if (fd_ < 0 || used_ == 0) return true;
  std::size_t off = 0;
  bool ok = true;
  while (off < used_) {
    ssize_t n = ::write(fd_, buffer_ + off, used_ - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail(errno, used_ - off);
      ok = false;
      break;
    }
    if (n == 0) {
      Fail(EIO, used_ - off);
      ok = false;
      break;
    }
    off += static_cast<std::size_t>(n);
    stats_.bytes_written += static_cast<uint64_t>(n);
  }
  used_ = 0;  // on failure the rest is dropped (counted): never grow, never block the loop
  return ok;
}

void RecordFile::Append(const char* data, std::size_t size) {
  if (fd_ < 0) return;
  if (used_ + size > kBufferBytes) Flush();
  if (size > kBufferBytes) {  // larger than the buffer: write straight through
    ssize_t n = ::write(fd_, data, size);
    if (n < 0 || static_cast<std::size_t>(n) != size) {
      Fail(n < 0 ? errno : EIO, n < 0 ? size : size - static_cast<std::size_t>(n));
    }
    if (n > 0) stats_.bytes_written += static_cast<uint64_t>(n);
    return;
  }
  std::memcpy(buffer_ + used_, data, size);
  used_ += size;
}

bool RecordFile::WriteAt(std::size_t offset, const char* data, std::size_t size) {
  if (fd_ < 0) return false;
  Flush();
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
  if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) Fail(errno, 0);
  if (::close(fd_) != 0) Fail(errno, 0);
  fd_ = -1;
  if (stats_.write_errors > 0) {
    return Status::Error(StatusCode::kIoError, "%s \"%s\": %llu write(s) failed, %llu bytes lost (last: %s)",
                         what_, path_, static_cast<unsigned long long>(stats_.write_errors),
                         static_cast<unsigned long long>(stats_.bytes_dropped), std::strerror(stats_.last_errno));
  }
  return Status::Ok();
}

}  // namespace myoface::sinks

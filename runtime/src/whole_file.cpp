#include "myoface/runtime/whole_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace myoface {
namespace {

// Writes all of `size` bytes (EINTR and short writes retried); false with errno set.
bool WriteAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

Status OpenInputFile(const std::string& path, bool allow_fifo, std::size_t max_bytes, int* fd,
                     std::size_t* size) {
  *fd = -1;
  *size = 0;
  const int f = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (f < 0) {
    const int e = errno;
    return Status::Error(e == ENOENT ? StatusCode::kNotFound : StatusCode::kIoError,
                         "%s: cannot open: %s", path.c_str(), std::strerror(e));
  }
  struct stat st {};
  if (::fstat(f, &st) != 0) {
    const int e = errno;
    ::close(f);
    return Status::Error(StatusCode::kIoError, "%s: %s", path.c_str(), std::strerror(e));
  }
  const bool fifo = S_ISFIFO(st.st_mode);
  if (!S_ISREG(st.st_mode) && !(allow_fifo && fifo)) {
    ::close(f);
    return Status::Error(StatusCode::kInvalidArgument, "%s: not a regular file", path.c_str());
  }
  if (!fifo && static_cast<uint64_t>(st.st_size) > max_bytes) {
    ::close(f);
    return Status::Error(StatusCode::kOutOfMemory, "%s is %llu bytes, more than the %zu allowed",
                         path.c_str(), static_cast<unsigned long long>(st.st_size), max_bytes);
  }
  // Back to blocking reads: a regular file never blocks, and a FIFO the user named is
  // read by a caller that waits with poll() (so a signal still ends the run).
  const int flags = ::fcntl(f, F_GETFL);
  if (flags < 0 || (!fifo && ::fcntl(f, F_SETFL, flags & ~O_NONBLOCK) != 0)) {
    const int e = errno;
    ::close(f);
    return Status::Error(StatusCode::kIoError, "%s: %s", path.c_str(), std::strerror(e));
  }
  *fd = f;
  *size = fifo ? 0 : static_cast<std::size_t>(st.st_size);
  return Status::Ok();
}

Status ReadWholeFile(const std::string& path, std::size_t max_bytes, std::string* out) {
  int fd = -1;
  std::size_t size = 0;
  MYOFACE_RETURN_IF_ERROR(OpenInputFile(path, /*allow_fifo=*/false, max_bytes, &fd, &size));
  out->resize(size);
  std::size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, &(*out)[got], size - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // a file that shrank while read: reported below
    got += static_cast<std::size_t>(n);
  }
  const int e = errno;
  ::close(fd);
  if (got != size) {
    out->clear();
    return Status::Error(StatusCode::kIoError, "%s: read %zu of %zu bytes%s%s", path.c_str(), got,
                         size, got < size ? ": " : "", got < size ? std::strerror(e) : "");
  }
  return Status::Ok();
}

Status WriteWholeFile(const std::string& path, const void* data, std::size_t size) {
  const char* bytes = static_cast<const char*>(data);
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    // A FIFO or a device: there is nothing to rename over; write in place, checked.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0)
      return Status::Error(StatusCode::kIoError, "cannot write %s: %s", path.c_str(),
                           std::strerror(errno));
    const bool ok = WriteAll(fd, bytes, size);
    const int e = errno;
    if (::close(fd) != 0 || !ok)
      return Status::Error(StatusCode::kIoError, "cannot write %s: %s", path.c_str(),
                           std::strerror(ok ? errno : e));
    return Status::Ok();
  }
  std::string temp = path + ".XXXXXX";
  const int fd = ::mkstemp(&temp[0]);
  if (fd < 0)
    return Status::Error(StatusCode::kIoError, "cannot write %s: %s", path.c_str(),
                         std::strerror(errno));
  // mkstemp makes the file 0600; give it the mode a plain create would (0666 & ~umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  bool ok = ::fchmod(fd, 0666 & ~mask) == 0 && WriteAll(fd, bytes, size);
  int e = errno;
  if (::close(fd) != 0 && ok) {
    ok = false;
    e = errno;
  }
  if (ok && ::rename(temp.c_str(), path.c_str()) != 0) {
    ok = false;
    e = errno;
  }
  if (!ok) {
    ::unlink(temp.c_str());
    return Status::Error(StatusCode::kIoError, "cannot write %s: %s", path.c_str(),
                         std::strerror(e));
  }
  return Status::Ok();
}

bool SameFile(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace myoface

// FdReader: see fd_reader.h.
#include "fd_reader.h"

#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace myoface::platform {

FdReader::~FdReader() { Close(); }

int FdReader::Open(int fd, bool owns, std::size_t buffer_bytes) {
  Close();
  struct stat st {};
  if (::fstat(fd, &st) != 0) return errno;
  if (buffer_bytes == 0) buffer_bytes = 1;
  if (capacity_ < buffer_bytes) {
    buffer_ = std::make_unique<uint8_t[]>(buffer_bytes);
    capacity_ = buffer_bytes;
  }
  fd_ = fd;
  owns_ = owns;
  regular_ = S_ISREG(st.st_mode);
  begin_ = end_ = 0;
  offset_ = regular_ ? ::lseek(fd, 0, SEEK_CUR) : 0;
  if (offset_ < 0) offset_ = 0;
  error_ = 0;
  return 0;
}

void FdReader::Close() {
  if (fd_ >= 0 && owns_) ::close(fd_);
  fd_ = -1;
  owns_ = false;
  regular_ = false;
  begin_ = end_ = 0;
}

bool FdReader::stop_requested() const {
  if (stop_.load(std::memory_order_acquire)) return true;
  const volatile std::sig_atomic_t* flag = watched_.load(std::memory_order_acquire);
  return flag != nullptr && *flag != 0;
}

ReadStatus FdReader::Wait() {
  if (regular_) return ReadStatus::kOk;
  for (;;) {
    if (stop_requested()) return ReadStatus::kInterrupted;
    pollfd p{};
    p.fd = fd_;
    p.events = POLLIN;
    const int r = ::poll(&p, 1, kStopPollMs);
    // Readable, the writer gone (POLLHUP: read gives the end), or an error read reports.
    if (r > 0) return ReadStatus::kOk;
    if (r < 0 && errno != EINTR) {
      error_ = errno;
      return ReadStatus::kError;
    }
    // A timeout or a signal: look at the flags again.
  }
}

ReadStatus FdReader::ReadSome(uint8_t* dst, std::size_t cap, std::size_t* n) {
  *n = 0;
  for (;;) {
    const ReadStatus w = Wait();
    if (w != ReadStatus::kOk) return w;
    const ssize_t r = ::read(fd_, dst, cap);
    if (r >= 0) {
      *n = static_cast<std::size_t>(r);
      if (regular_) offset_ += r;
      return ReadStatus::kOk;
    }
    // EINTR: back to the flags. EAGAIN: a FIFO opened non-blocking that poll() called
    // readable but another reader emptied first; wait again.
    if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
    error_ = errno;
    return ReadStatus::kError;
  }
}

ReadStatus FdReader::Fill() {
  if (fd_ < 0) {
    error_ = EBADF;
    return ReadStatus::kError;
  }
  std::size_t n = 0;
  const ReadStatus r = ReadSome(buffer_.get(), capacity_, &n);
  if (r != ReadStatus::kOk) return r;
  begin_ = 0;
  end_ = n;
  return n == 0 ? ReadStatus::kEnd : ReadStatus::kOk;
}

ReadStatus FdReader::ReadLine(char* line, std::size_t cap, std::size_t* len) {
  *len = 0;
  if (cap == 0) return ReadStatus::kOk;
  line[0] = '\0';
  std::size_t n = 0;
  while (n + 1 < cap) {
    if (begin_ == end_) {
      const ReadStatus r = Fill();
      if (r != ReadStatus::kOk) {
        line[n] = '\0';
        *len = n;
        return r == ReadStatus::kEnd && n > 0 ? ReadStatus::kOk : r;
      }
    }
    const uint8_t* from = buffer_.get() + begin_;
    const std::size_t take = std::min(end_ - begin_, cap - 1 - n);
    const void* nl = std::memchr(from, '\n', take);
    const std::size_t count =
        nl != nullptr ? static_cast<std::size_t>(static_cast<const uint8_t*>(nl) - from) + 1 : take;
    std::memcpy(line + n, from, count);
    begin_ += count;
    n += count;
    if (nl != nullptr) break;
  }
  line[n] = '\0';
  *len = n;
  return ReadStatus::kOk;
}

ReadStatus FdReader::ReadExact(void* out, std::size_t n, std::size_t* got) {
  uint8_t* dst = static_cast<uint8_t*>(out);
  std::size_t have = 0;
  while (have < n) {
    if (begin_ < end_) {
      const std::size_t take = std::min(end_ - begin_, n - have);
      std::memcpy(dst + have, buffer_.get() + begin_, take);
      begin_ += take;
      have += take;
      continue;
    }
    if (fd_ < 0) {
      error_ = EBADF;
      *got = have;
      return ReadStatus::kError;
    }
    // A frame larger than the buffer goes straight to its destination: no copy.
    std::size_t r = 0;
    const ReadStatus st = n - have >= capacity_ ? ReadSome(dst + have, n - have, &r) : Fill();
    if (st != ReadStatus::kOk) {
      *got = have;
      return st;
    }
    if (n - have >= capacity_) {
      if (r == 0) {
        *got = have;
        return ReadStatus::kEnd;
      }
      have += r;
    }
  }
  *got = have;
  return ReadStatus::kOk;
}

ReadStatus FdReader::SkipLine() {
  for (;;) {
    if (begin_ == end_) {
      const ReadStatus r = Fill();
      if (r != ReadStatus::kOk) return r;
    }
    const uint8_t* from = buffer_.get() + begin_;
    const void* nl = std::memchr(from, '\n', end_ - begin_);
    if (nl != nullptr) {
      begin_ += static_cast<std::size_t>(static_cast<const uint8_t*>(nl) - from) + 1;
      return ReadStatus::kOk;
    }
    begin_ = end_;
  }
}

off_t FdReader::Tell() const {
  if (fd_ < 0 || !regular_) return -1;
  return offset_ - static_cast<off_t>(end_ - begin_);
}

bool FdReader::Seek(off_t offset) {
  if (fd_ < 0 || !regular_) return false;
  if (::lseek(fd_, offset, SEEK_SET) != offset) return false;
  offset_ = offset;
  begin_ = end_ = 0;
  return true;
}

}  // namespace myoface::platform

// iBUG .pts reading and writing. See landmark_pts.h.
#include "myoface/platform/input/landmark_pts.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "myoface/runtime/whole_file.h"

namespace myoface::platform {
namespace {

// Reads the next line into buf without its newline; returns false at end of file.
bool NextLine(std::FILE* f, char* buf, int cap, int* line) {
  if (std::fgets(buf, cap, f) == nullptr) return false;
  ++*line;
  size_t n = std::strlen(buf);
  while (n > 0 && (buf[n - 1] == '\n' || buf[n - 1] == '\r')) buf[--n] = '\0';
  return true;
}

bool IsBlank(const char* s) {
  for (; *s; ++s) {
    if (*s != ' ' && *s != '\t') return false;
  }
  return true;
}

class FileCloser {
 public:
  explicit FileCloser(std::FILE* f) : f_(f) {}
  ~FileCloser() {
    if (f_) std::fclose(f_);
  }
  FileCloser(const FileCloser&) = delete;
  FileCloser& operator=(const FileCloser&) = delete;

 private:
  std::FILE* f_;
};

}  // namespace

Status ReadPts(const char* path, Landmarks* out, float coordinate_offset) {
  // One frame, read once: a regular file only, opened without blocking (a FIFO or a
  // device named .pts is refused, never an open or a read that waits for ever).
  int fd = -1;
  std::size_t size = 0;
  MYOFACE_RETURN_IF_ERROR(OpenInputFile(path, /*allow_fifo=*/false, SIZE_MAX, &fd, &size));
  std::FILE* f = ::fdopen(fd, "r");
  if (f == nullptr) {
    const int err = errno;
    ::close(fd);
    return Status::Error(StatusCode::kIoError, "%s: cannot open: %s", path, std::strerror(err));
  }
  FileCloser closer(f);
  char buf[256];
  int line = 0;
  int n_points = -1;
  bool in_points = false;
  Landmarks result;
  int count = 0;
  while (NextLine(f, buf, sizeof buf, &line)) {
    if (IsBlank(buf)) continue;
    if (!in_points) {
      if (std::strncmp(buf, "version:", 8) == 0) continue;
      if (std::strncmp(buf, "n_points:", 9) == 0) {
        char* end = nullptr;
        const long v = std::strtol(buf + 9, &end, 10);
        if (end == buf + 9 || !IsBlank(end) || v < 1 || v > kMaxLandmarks) {
          return Status::Error(StatusCode::kParseError, "%s:%d: n_points must be 1..%d, got '%s'",
                               path, line, kMaxLandmarks, buf + 9);
        }
        n_points = static_cast<int>(v);
        continue;
      }
      if (buf[0] == '{') {
        if (n_points < 0) {
          return Status::Error(StatusCode::kParseError, "%s:%d: '{' before the n_points line", path,
                               line);
        }
        in_points = true;
        continue;
      }
      return Status::Error(StatusCode::kParseError, "%s:%d: unexpected line '%.60s'", path, line,
                           buf);
    }
    if (buf[0] == '}') {
      if (count != n_points) {
        return Status::Error(StatusCode::kParseError, "%s:%d: %d points listed, n_points says %d",
                             path, line, count, n_points);
      }
      result.count = count;
      result.success = true;
      *out = result;
      return Status::Ok();
    }
    if (count >= n_points) {
      return Status::Error(StatusCode::kParseError, "%s:%d: more points than n_points = %d", path,
                           line, n_points);
    }
    char* end = nullptr;
    const float x = std::strtof(buf, &end);
    char* end2 = nullptr;
    const float y = end != buf ? std::strtof(end, &end2) : 0.0f;
    if (end == buf || end2 == end || !IsBlank(end2) || !std::isfinite(x) || !std::isfinite(y)) {
      return Status::Error(StatusCode::kParseError,
                           "%s:%d: point %d must be two finite numbers 'x y', got '%.60s'", path,
                           line, count, buf);
    }
    result.x_px[count] = x + coordinate_offset;
    result.y_px[count] = y + coordinate_offset;
    result.confidence[count] = 1.0f;
    ++count;
  }
  return Status::Error(StatusCode::kParseError, "%s:%d: file ends before the closing '}'", path,
                       line);
}

Status WritePts(const char* path, const Landmarks& landmarks, float coordinate_offset) {
  if (landmarks.count < 1 || landmarks.count > kMaxLandmarks) {
    return Status::Error(StatusCode::kInvalidArgument, "%s: cannot write %d points", path,
                         landmarks.count);
  }
  for (int i = 0; i < landmarks.count; ++i) {
    if (!std::isfinite(landmarks.x_px[i]) || !std::isfinite(landmarks.y_px[i])) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "%s: point %d is missing; the .pts format cannot express that", path, i);
    }
  }
  std::FILE* f = std::fopen(path, "w");
  if (f == nullptr) {
    return Status::Error(StatusCode::kIoError, "%s: cannot create: %s", path, std::strerror(errno));
  }
  std::fprintf(f, "version: 1\nn_points:  %d\n{\n", landmarks.count);
  for (int i = 0; i < landmarks.count; ++i) {
    std::fprintf(f, "%.3f %.3f\n", landmarks.x_px[i] + coordinate_offset,
                 landmarks.y_px[i] + coordinate_offset);
  }
  std::fprintf(f, "}\n");
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) {
    return Status::Error(StatusCode::kIoError, "%s: write failed", path);
  }
  return Status::Ok();
}

}  // namespace myoface::platform

// Landmark CSV sequences. See landmark_csv.h.
#include "myoface/platform/input/landmark_csv.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "fd_reader.h"
#include "myoface/runtime/whole_file.h"

namespace myoface::platform {
namespace {

// Coordinates beyond this are not pixels of any real image: a corrupt value.
constexpr float kMaxAbsCoordinate = 1.0e6f;

// Strips "\n" / "\r\n" from the `len` bytes read into buf (of `cap`). Returns false if
// the buffer filled without a newline (line too long).
bool TrimLine(char* buf, size_t len, size_t cap) {
  size_t n = len;
  const bool had_newline = n > 0 && buf[n - 1] == '\n';
  if (!had_newline && n + 1 >= cap) return false;
  while (n > 0 && (buf[n - 1] == '\n' || buf[n - 1] == '\r')) buf[--n] = '\0';
  return true;
}

// Parses one CSV value in [begin, end): empty or nan -> NaN (missing). Returns false if
// it is not a number.
bool ParseValue(const char* begin, const char* end, float* out) {
  while (begin < end && *begin == ' ') ++begin;
  while (end > begin && end[-1] == ' ') --end;
  if (begin == end) {
    *out = std::numeric_limits<float>::quiet_NaN();
    return true;
  }
  char tmp[48];
  const size_t n = static_cast<size_t>(end - begin);
  if (n >= sizeof tmp) return false;
  std::memcpy(tmp, begin, n);
  tmp[n] = '\0';
  char* stop = nullptr;
  const float v = std::strtof(tmp, &stop);
  if (stop != tmp + n) return false;
  if (std::isnan(v)) {
    *out = std::numeric_limits<float>::quiet_NaN();
    return true;
  }
  if (!std::isfinite(v) || std::fabs(v) > kMaxAbsCoordinate) return false;
  *out = v;
  return true;
}

}  // namespace

// ---------------------------------------------------------------- LandmarkCsvSource

LandmarkCsvSource::LandmarkCsvSource(std::string path)
    : path_(std::move(path)), reader_(std::make_unique<FdReader>()) {}

LandmarkCsvSource::~LandmarkCsvSource() { Close(); }

Status LandmarkCsvSource::Open() {
  Close();
  // Opened without blocking and checked on the descriptor: a regular file or a FIFO (a
  // tracker's output piped in), read through waits a stop ends (fd_reader.h).
  int fd = -1;
  std::size_t size = 0;
  MYOFACE_RETURN_IF_ERROR(OpenInputFile(path_, /*allow_fifo=*/true, SIZE_MAX, &fd, &size));
  const int err = reader_->Open(fd, /*owns=*/true);
  if (err != 0) {
    ::close(fd);
    return Status::Error(StatusCode::kIoError, "%s: cannot open: %s", path_.c_str(),
                         std::strerror(err));
  }
  line_ = 0;
  last_frame_ = -1;
  std::size_t len = 0;
  const ReadStatus read = reader_->ReadLine(line_buffer_, sizeof line_buffer_, &len);
  if (read != ReadStatus::kOk) {
    Close();
    if (read == ReadStatus::kInterrupted)
      return Status::Error(StatusCode::kUnavailable, "%s: stopped before the header came",
                           path_.c_str());
    return Status::Error(StatusCode::kParseError,
                         "%s:1: empty file, expected the header "
                         "frame,x0,y0,...",
                         path_.c_str());
  }
  line_ = 1;
  if (!TrimLine(line_buffer_, len, sizeof line_buffer_)) {
    Close();
    return Status::Error(StatusCode::kParseError, "%s:1: header longer than %d bytes",
                         path_.c_str(), kMaxLandmarkCsvLine);
  }
  // Header: "frame" then x<i>,y<i> for i = 0, 1, ... in order.
  const char* p = line_buffer_;
  if (std::strncmp(p, "frame", 5) != 0 || (p[5] != ',' && p[5] != '\0')) {
    Close();
    return Status::Error(StatusCode::kParseError,
                         "%s:1: header must start with 'frame,x0,y0', got '%.40s'", path_.c_str(),
                         line_buffer_);
  }
  p += 5;
  int columns = 0;
  while (*p == ',') {
    ++p;
    const char* end = std::strchr(p, ',');
    if (end == nullptr) end = p + std::strlen(p);
    char expected[16];
    std::snprintf(expected, sizeof expected, "%c%d", columns % 2 == 0 ? 'x' : 'y', columns / 2);
    const size_t len = static_cast<size_t>(end - p);
    if (len != std::strlen(expected) || std::memcmp(p, expected, len) != 0) {
      Close();
      return Status::Error(StatusCode::kParseError,
                           "%s:1: header column %d should be '%s', got '%.*s'", path_.c_str(),
                           columns + 2, expected, static_cast<int>(len), p);
    }
    ++columns;
    if (columns > 2 * kMaxLandmarks) {
      Close();
      return Status::Error(StatusCode::kOutOfMemory, "%s:1: more than %d points (kMaxLandmarks)",
                           path_.c_str(), kMaxLandmarks);
    }
    p = end;
  }
  if (*p != '\0' || columns == 0 || columns % 2 != 0) {
    Close();
    return Status::Error(StatusCode::kParseError,
                         "%s:1: header needs pairs x<i>,y<i> after 'frame' (got %d columns)",
                         path_.c_str(), columns);
  }
  point_count_ = columns / 2;
  return Status::Ok();
}

FrameResult LandmarkCsvSource::Next(Landmarks* out, Status* why) {
  if (!reader_->is_open()) {
    if (why) *why = Status::Error(StatusCode::kInvalidArgument, "%s is not open", path_.c_str());
    return FrameResult::kFatal;
  }
  for (;;) {
    // The end of the file, a stop asked for while the read waited (a FIFO), or a read
    // error: the sequence is over (quietly; a stop's status is the run's).
    std::size_t len = 0;
    if (reader_->ReadLine(line_buffer_, sizeof line_buffer_, &len) != ReadStatus::kOk)
      return FrameResult::kEnd;
    ++line_;
    if (!TrimLine(line_buffer_, len, sizeof line_buffer_)) {
      (void)reader_->SkipLine();
      if (why) {
        *why = Status::Error(StatusCode::kParseError, "%s:%d: row longer than %d bytes",
                             path_.c_str(), line_, kMaxLandmarkCsvLine);
      }
      return FrameResult::kSkipped;
    }
    if (line_buffer_[0] != '\0') break;  // blank lines (e.g. a trailing one) are ignored
  }
  const char* p = line_buffer_;
  char* stop = nullptr;
  errno = 0;
  const long long frame = std::strtoll(p, &stop, 10);
  if (stop == p || (*stop != ',' && *stop != '\0') || frame < 0 || errno == ERANGE) {
    if (why) {
      *why = Status::Error(StatusCode::kParseError,
                           "%s:%d: the frame column must be a non-negative integer, got '%.20s'",
                           path_.c_str(), line_, p);
    }
    return FrameResult::kSkipped;
  }
  if (frame <= last_frame_) {
    if (why) {
      *why = Status::Error(StatusCode::kParseError,
                           "%s:%d: frame %lld does not follow frame %lld (frames must increase)",
                           path_.c_str(), line_, frame, last_frame_);
    }
    return FrameResult::kSkipped;
  }
  p = stop;
  int values = 0;
  int present = 0;
  float parsed[2 * kMaxLandmarks];
  while (*p == ',') {
    ++p;
    const char* end = std::strchr(p, ',');
    if (end == nullptr) end = p + std::strlen(p);
    if (values >= 2 * point_count_) {
      values = 2 * point_count_ + 1;  // too many; reported below
      break;
    }
    if (!ParseValue(p, end, &parsed[values])) {
      if (why) {
        *why = Status::Error(StatusCode::kParseError,
                             "%s:%d: column %d (%c%d) is not a number, nan or empty: '%.*s'",
                             path_.c_str(), line_, values + 2, values % 2 == 0 ? 'x' : 'y',
                             values / 2, static_cast<int>(end - p > 20 ? 20 : end - p), p);
      }
      return FrameResult::kSkipped;
    }
    ++values;
    p = end;
  }
  if (values != 2 * point_count_) {
    if (why) {
      *why = Status::Error(StatusCode::kParseError, "%s:%d: %d values, the header has %d",
                           path_.c_str(), line_, values, 2 * point_count_);
    }
    return FrameResult::kSkipped;
  }
  last_frame_ = frame;
  out->count = point_count_;
  for (int i = 0; i < point_count_; ++i) {
    const float x = parsed[2 * i], y = parsed[2 * i + 1];
    const bool missing = std::isnan(x) || std::isnan(y);
    out->x_px[i] = missing ? std::numeric_limits<float>::quiet_NaN() : x;
    out->y_px[i] = missing ? std::numeric_limits<float>::quiet_NaN() : y;
    out->confidence[i] = missing ? 0.0f : 1.0f;
    present += missing ? 0 : 1;
  }
  out->success = present > 0;
  out->tracked = false;
  out->detection_score = 0;
  out->box = FaceBox{};
  out->frame = static_cast<uint64_t>(frame);
  out->time_s = 0;
  return FrameResult::kFrame;
}

void LandmarkCsvSource::Close() { reader_->Close(); }

void LandmarkCsvSource::RequestStop() { reader_->RequestStop(); }

void LandmarkCsvSource::WatchStopFlag(const volatile std::sig_atomic_t* flag) {
  reader_->WatchStopFlag(flag);
}

// ---------------------------------------------------------------- LandmarkFileDetector

LandmarkFileDetector::LandmarkFileDetector(std::string path) : source_(std::move(path)) {}

Status LandmarkFileDetector::Init(int /*max_width*/, int /*max_height*/) {
  has_pending_ = false;
  at_end_ = false;
  return source_.Open();
}

Status LandmarkFileDetector::Detect(const GrayView& frame, Landmarks* out) {
  const uint64_t wanted = frame.frame;
  for (;;) {
    if (!has_pending_) {
      if (at_end_) break;
      Status why;
      const FrameResult r = source_.Next(&pending_, &why);
      if (r == FrameResult::kEnd) {
        at_end_ = true;
        break;
      }
      if (r != FrameResult::kFrame) return why;  // a malformed row is an error for its frame
      has_pending_ = true;
    }
    if (pending_.frame < wanted) {  // a row for a frame nobody asked for: skip it
      has_pending_ = false;
      continue;
    }
    if (pending_.frame == wanted) {
      *out = pending_;
      has_pending_ = false;
      out->image_width = frame.width;
      out->image_height = frame.height;
      out->time_s = frame.time_s;
      return Status::Ok();
    }
    break;  // the next row is for a later frame
  }
  out->count = source_.point_count();
  out->success = false;
  out->tracked = false;
  out->frame = wanted;
  out->time_s = frame.time_s;
  out->image_width = frame.width;
  out->image_height = frame.height;
  for (int i = 0; i < out->count; ++i) {
    out->x_px[i] = std::numeric_limits<float>::quiet_NaN();
    out->y_px[i] = std::numeric_limits<float>::quiet_NaN();
    out->confidence[i] = 0.0f;
  }
  return Status::Ok();
}

void LandmarkFileDetector::Reset() {
  // Landmarks in a file do not depend on tracking state; Reset() keeps the position.
}

}  // namespace myoface::platform

// Y4mSource: YUV4MPEG2 reader. See y4m_source.h.
#include "myoface/platform/input/y4m_source.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include "fd_reader.h"
#include "myoface/runtime/whole_file.h"

namespace myoface::platform {
namespace {

// Longest header/frame line accepted. Real headers are < 100 bytes; frame lines are
// "FRAME" plus optional parameters ffmpeg never writes.
constexpr size_t kMaxLine = 1024;

// Reads one '\n'-terminated line into buf (NUL-terminated). Returns its length including
// the '\n', 0 at clean end of file, or -1 if it is too long / unterminated; *status is the
// reader's (kInterrupted: a stop was asked for while the read waited).
long ReadLine(FdReader* reader, char* buf, size_t cap, ReadStatus* status) {
  size_t n = 0;
  *status = reader->ReadLine(buf, cap, &n);
  if (*status != ReadStatus::kOk && *status != ReadStatus::kEnd) return -1;
  if (n == 0) return 0;
  return buf[n - 1] == '\n' ? static_cast<long>(n) : -1;
}

}  // namespace

Y4mSource::Y4mSource(std::string path, Y4mSourceOptions options)
    : path_(std::move(path)),
      options_(options),
      reader_(std::make_unique<FdReader>()),
      describe_(path_) {
  // What the source is, known before Open() (the run decides from it whether to read the
  // input a second time for detections ahead: a pipe cannot be).
  struct stat st {};
  live_ = path_ == "-" || (::stat(path_.c_str(), &st) == 0 && S_ISFIFO(st.st_mode));
}

Y4mSource::~Y4mSource() { Close(); }

Status Y4mSource::Open() {
  Close();
  int fd = STDIN_FILENO;
  bool owns = false;
  if (path_ != "-") {
    // Opened without blocking and checked on the descriptor: a regular file, or a FIFO
    // the user named (a device such as /dev/zero is refused; a FIFO swapped in for a
    // file is still the user's path).
    std::size_t size = 0;
    Status st = OpenInputFile(path_, /*allow_fifo=*/true, SIZE_MAX, &fd, &size);
    if (!st.ok()) return Status::Error(st.code(), "Y4M %s", st.message());
    owns = true;
  }
  const int err = reader_->Open(fd, owns);
  if (err != 0) {
    if (owns) ::close(fd);
    return Status::Error(StatusCode::kIoError, "Y4M %s: cannot open: %s", path_.c_str(),
                         std::strerror(err));
  }
  char line[kMaxLine];
  ReadStatus read = ReadStatus::kOk;
  const long n = ReadLine(reader_.get(), line, sizeof line, &read);
  if (n <= 0) {
    Close();
    if (read == ReadStatus::kInterrupted)
      return Status::Error(StatusCode::kUnavailable, "Y4M %s: stopped before the header came",
                           path_.c_str());
    return Status::Error(StatusCode::kParseError, "Y4M %s: %s", path_.c_str(),
                         n == 0 ? "empty file" : "header line missing or longer than 1024 bytes");
  }
  Y4mHeader header;
  Status st = ParseY4mHeader(line, static_cast<size_t>(n), path_.c_str(), &header);
  if (!st.ok()) {
    Close();
    return st;
  }
  if (header.width > options_.max_width || header.height > options_.max_height) {
    Close();
    return Status::Error(StatusCode::kOutOfMemory,
                         "Y4M %s: frames are %dx%d, larger than the maximum %dx%d", path_.c_str(),
                         header.width, header.height, options_.max_width, options_.max_height);
  }
  header_ = header;
  // Only a file of our own is rewound (standard input is never looped).
  data_start_ = owns && reader_->regular() ? reader_->Tell() : -1;
  frame_buffer_.assign(header_.frame_bytes(), 0);
  frame_ = 0;
  ended_ = false;
  char desc[64];
  std::snprintf(desc, sizeof desc, " %dx%d", header_.width, header_.height);
  describe_ = path_ + desc;
  return Status::Ok();
}

FrameResult Y4mSource::Next(GrayView* view, Status* why) {
  if (!reader_->is_open()) {
    if (why)
      *why = Status::Error(StatusCode::kInvalidArgument, "Y4M %s is not open", path_.c_str());
    return FrameResult::kFatal;
  }
  if (ended_) return FrameResult::kEnd;
  char line[kMaxLine];
  ReadStatus read = ReadStatus::kOk;
  long n = ReadLine(reader_.get(), line, sizeof line, &read);
  if (n == 0 && options_.loop && data_start_ > 0 && frame_ > 0 && reader_->Seek(data_start_))
    n = ReadLine(reader_.get(), line, sizeof line, &read);
  // A stop asked for while the read waited (stdin, a FIFO): the input ends here, quietly;
  // the run's status says it was the signal.
  if (n == 0 || read == ReadStatus::kInterrupted) {
    ended_ = true;
    return FrameResult::kEnd;
  }
  const unsigned long long frame = frame_;
  if (n < 0 || std::strncmp(line, "FRAME", 5) != 0 || (line[5] != '\n' && line[5] != ' ')) {
    ended_ = true;
    if (why) {
      *why = Status::Error(StatusCode::kCorrupt,
                           "Y4M %s: frame %llu does not start with a FRAME line (stream out of "
                           "sync or not 8-bit %dx%d)",
                           path_.c_str(), frame, header_.width, header_.height);
    }
    return FrameResult::kFatal;
  }
  const size_t want = frame_buffer_.size();
  size_t got = 0;
  read = reader_->ReadExact(frame_buffer_.data(), want, &got);
  if (read == ReadStatus::kInterrupted) {
    ended_ = true;  // stopped while waiting (above)
    return FrameResult::kEnd;
  }
  if (read != ReadStatus::kOk) {
    ended_ = true;  // a short read only happens at the end of the stream
    if (why) {
      *why =
          Status::Error(StatusCode::kCorrupt, "Y4M %s: frame %llu is truncated (%zu of %zu bytes)",
                        path_.c_str(), frame, got, want);
    }
    return FrameResult::kSkipped;
  }
  ++frame_;
  view->data = frame_buffer_.data();
  view->width = header_.width;
  view->height = header_.height;
  view->stride_bytes = header_.width;
  view->frame = frame;
  view->time_s =
      header_.fps_num > 0 ? static_cast<double>(frame) * header_.fps_den / header_.fps_num : 0.0;
  return FrameResult::kFrame;
}

void Y4mSource::Close() { reader_->Close(); }

void Y4mSource::RequestStop() { reader_->RequestStop(); }

void Y4mSource::WatchStopFlag(const volatile std::sig_atomic_t* flag) {
  reader_->WatchStopFlag(flag);
}

const char* Y4mSource::Describe() const { return describe_.c_str(); }

}  // namespace myoface::platform

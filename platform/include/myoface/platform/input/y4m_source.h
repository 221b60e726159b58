#pragma once
// Y4mSource: YUV4MPEG2 video ("ffmpeg -i clip.mp4 -pix_fmt gray out.y4m"), read frame by
// frame; the luma plane is the gray view. One frame buffer and the reader's buffer are
// sized at Open(); Next() reads into them and never allocates. Standard input and FIFOs
// are read through waits in poll() that RequestStop() or the watched stop flag end
// (src/fd_reader.h): a writer that stalls never holds a run that was told to stop.
#include <csignal>
#include <memory>
#include <string>
#include <vector>

#include "myoface/platform/input/y4m_header.h"
#include "myoface/runtime/frame_source.h"

namespace myoface::platform {

class FdReader;

/// Limits and behaviour of a Y4M reader.
struct Y4mSourceOptions {
  int max_width = 1920;  ///< A larger stream fails at Open() naming the file and size.
  int max_height = 1080;
  bool loop = false;  ///< Rewind at the end instead of kEnd (regular files only).
};

/// Frame source over a .y4m file, or standard input when the path is "-".
class Y4mSource final : public FrameSource {
 public:
  explicit Y4mSource(std::string path, Y4mSourceOptions options = {});
  ~Y4mSource() override;

  Status Open() override;
  /// kFrame; kEnd at end of file, and when a stop was asked for while the read waited
  /// (RequestStop, WatchStopFlag); kSkipped for a truncated last frame (then kEnd);
  /// kFatal when a frame marker is missing (the stream lost sync).
  FrameResult Next(GrayView* view, Status* why) override;
  void Close() override;
  const char* Describe() const override;
  /// "-" (standard input) and a FIFO are live: they cannot be read twice.
  bool live() const override { return live_; }
  void RequestStop() override;
  void WatchStopFlag(const volatile std::sig_atomic_t* flag) override;

  /// The stream header (valid after a successful Open()).
  const Y4mHeader& header() const { return header_; }

 private:
  std::string path_;
  Y4mSourceOptions options_;
  Y4mHeader header_;
  bool live_ = false;
  std::unique_ptr<FdReader> reader_;   // made with the source: RequestStop() may come at once
  long long data_start_ = -1;          // file offset of the first FRAME line (for loop)
  std::vector<uint8_t> frame_buffer_;  // frame_bytes(), sized at Open()
  uint64_t frame_ = 0;
  bool ended_ = false;
  std::string describe_;
};

}  // namespace myoface::platform

#pragma once
// ImageSource: still images (PNG, JPEG, BMP, PGM/PPM, TGA) decoded by stb_image, as a
// FrameSource. One file, a directory (all image files in it, sorted by name) or a glob
// pattern ("shots/*.png"). Every image is converted to 8-bit gray into one buffer sized at
// Open() for the largest allowed frame.
#include <memory>
#include <string>
#include <vector>

#include "myoface/runtime/frame_source.h"

namespace myoface::platform {

/// Limits and timing of an image sequence.
struct ImageSourceOptions {
  int max_width = 1920;  ///< Larger images are skipped with an error naming the file.
  int max_height = 1080;
  double frame_interval_s = 1.0 / 30.0;  ///< GrayView::time_s = frame * this.
  bool loop = false;                     ///< Start again at the first file instead of kEnd.
};

/// Frame source over still image files. Next() reads and decodes one file per call.
/// stb_image allocates while decoding (a few blocks per image, see docs/platform.md):
/// file decoding is not the camera path, so this source does not claim zero allocation.
class ImageSource final : public FrameSource {
 public:
  /// `path`: a file, a directory, or a glob pattern (expanded and sorted at Open()).
  ImageSource(std::string path, ImageSourceOptions options = {});
  ~ImageSource() override;

  Status Open() override;
  FrameResult Next(GrayView* view, Status* why) override;
  /// Moves to the next file without reading it (its frame number is used up).
  FrameResult Skip(uint64_t* frame, Status* why) override;
  void Close() override;
  const char* Describe() const override;

  /// The files found at Open(), in the order they are read.
  const std::vector<std::string>& files() const { return files_; }

 private:
  /// Takes the next file and its frame number (Next() and Skip() alike): kFrame, or kEnd
  /// at the end of the list (unless looping), kFatal when not open.
  FrameResult NextFile(size_t* index, uint64_t* frame, Status* why);
  /// Reads `file` into file_bytes_ (refusing files too large for the size limit).
  Status ReadFile(const std::string& file, uint64_t frame);

  std::string path_;
  ImageSourceOptions options_;
  std::vector<std::string> files_;
  std::vector<uint8_t> pixels_;      // max_width * max_height gray bytes, sized at Open()
  std::vector<uint8_t> file_bytes_;  // the current file, read whole; capacity kept
  size_t file_size_ = 0;
  size_t next_index_ = 0;
  uint64_t frame_ = 0;
  bool open_ = false;
  std::string describe_;
};

/// True if `path` names a file whose extension stb_image decodes
/// (.png .jpg .jpeg .bmp .pgm .ppm .pnm .tga, any case).
bool IsImageFileName(const std::string& path);

}  // namespace myoface::platform

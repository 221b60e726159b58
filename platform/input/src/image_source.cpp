// ImageSource: stb_image stills as a frame source. See image_source.h.
#include "myoface/platform/input/image_source.h"

#include "image_format.h"
#include "jpeg_huffman_check.h"
#include "png_chunk_check.h"
#include "pnm_header_check.h"

#include <dirent.h>
#include <glob.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>

#include <stb_image.h>

#include "myoface/runtime/whole_file.h"

namespace myoface::platform {
namespace {

bool IsDirectory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool IsRegularFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool HasGlobCharacters(const std::string& path) {
  return path.find_first_of("*?[") != std::string::npos;
}

}  // namespace

bool IsImageFileName(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos) return false;
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const char* const kExtensions[] = {"png", "jpg", "jpeg", "bmp",
                                            "pgm", "ppm", "pnm",  "tga"};
  for (const char* e : kExtensions) {
    if (ext == e) return true;
  }
  return false;
}

ImageSource::ImageSource(std::string path, ImageSourceOptions options)
    : path_(std::move(path)), options_(options), describe_(path_) {}

ImageSource::~ImageSource() { Close(); }

Status ImageSource::Open() {
  Close();
  if (options_.max_width <= 0 || options_.max_height <= 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "image source %s: max size %dx%d must be positive", path_.c_str(),
                         options_.max_width, options_.max_height);
  }
  files_.clear();
  if (IsDirectory(path_)) {
    DIR* dir = ::opendir(path_.c_str());
    if (dir == nullptr) {
      return Status::Error(StatusCode::kIoError, "image source: cannot read directory %s: %s",
                           path_.c_str(), std::strerror(errno));
    }
    // readdir() returns NULL both at the end and on error; only errno tells them apart.
    errno = 0;
    while (const dirent* entry = ::readdir(dir)) {
      std::string full = path_ + "/" + entry->d_name;
      if (IsImageFileName(entry->d_name) && IsRegularFile(full)) files_.push_back(full);
      errno = 0;
    }
    const int read_error = errno;
    ::closedir(dir);
    if (read_error != 0) {
      files_.clear();
      return Status::Error(StatusCode::kIoError, "image source: cannot list directory %s: %s",
                           path_.c_str(), std::strerror(read_error));
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) {
      return Status::Error(StatusCode::kNotFound,
                           "image source: directory %s holds no image files "
                           "(.png .jpg .jpeg .bmp .pgm .ppm .pnm .tga)",
                           path_.c_str());
    }
  } else if (HasGlobCharacters(path_) && !IsRegularFile(path_)) {
    glob_t matches{};
    const int rc = ::glob(path_.c_str(), 0, nullptr, &matches);
    if (rc == 0) {
      for (size_t i = 0; i < matches.gl_pathc; ++i) {
        if (IsRegularFile(matches.gl_pathv[i])) files_.emplace_back(matches.gl_pathv[i]);
      }
    }
    ::globfree(&matches);
    std::sort(files_.begin(), files_.end());  // glob sorts too; be explicit about the order
    if (files_.empty()) {
      return Status::Error(StatusCode::kNotFound, "image source: no files match %s", path_.c_str());
    }
  } else {
    if (!IsRegularFile(path_)) {
      return Status::Error(StatusCode::kNotFound, "image source: no such file: %s", path_.c_str());
    }
    files_.push_back(path_);
  }
  pixels_.assign(static_cast<size_t>(options_.max_width) * static_cast<size_t>(options_.max_height),
                 0);
  next_index_ = 0;
  frame_ = 0;
  open_ = true;
  describe_ =
      files_.size() == 1 ? files_[0] : path_ + " (" + std::to_string(files_.size()) + " images)";
  return Status::Ok();
}

Status ImageSource::ReadFile(const std::string& file, uint64_t frame) {
  // A file larger than 8 bytes per pixel of the largest image allowed, plus 1 MiB of
  // metadata, is not an image this source would decode: refused before it is read.
  const uint64_t limit = std::min<uint64_t>(
      static_cast<uint64_t>(options_.max_width) * static_cast<uint64_t>(options_.max_height) * 8 +
          (1u << 20),
      static_cast<uint64_t>(INT_MAX));
  // Opened without blocking, then checked on the descriptor: a file replaced by a FIFO
  // after the directory listing blocked fopen() for ever (fstat came after the open).
  int fd = -1;
  std::size_t size = 0;
  Status opened = OpenInputFile(file, /*allow_fifo=*/false, limit, &fd, &size);
  if (!opened.ok()) {
    return Status::Error(opened.code(), "image (frame %llu) %s",
                         static_cast<unsigned long long>(frame), opened.message());
  }
  if (file_bytes_.size() < size + 1) file_bytes_.resize(size + 1);  // +1: never data() of empty
  std::size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, file_bytes_.data() + got, size - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (got != size) {
    return Status::Error(StatusCode::kIoError, "image %s (frame %llu): read %zu of %zu bytes",
                         file.c_str(), static_cast<unsigned long long>(frame), got, size);
  }
  file_size_ = got;
  return Status::Ok();
}

FrameResult ImageSource::NextFile(size_t* index, uint64_t* frame, Status* why) {
  if (!open_) {
    if (why)
      *why =
          Status::Error(StatusCode::kInvalidArgument, "image source %s is not open", path_.c_str());
    return FrameResult::kFatal;
  }
  if (next_index_ >= files_.size()) {
    if (!options_.loop) return FrameResult::kEnd;
    next_index_ = 0;
  }
  *index = next_index_++;
  *frame = frame_++;  // a bad file uses up its number too
  return FrameResult::kFrame;
}

FrameResult ImageSource::Skip(uint64_t* frame, Status* why) {
  size_t index = 0;
  return NextFile(&index, frame, why);  // numbered exactly as Next() numbers it, unread
}

FrameResult ImageSource::Next(GrayView* view, Status* why) {
  size_t index = 0;
  uint64_t frame = 0;
  const FrameResult taken = NextFile(&index, &frame, why);
  if (taken != FrameResult::kFrame) return taken;
  const std::string& file = files_[index];
  // The file is read whole and decoded from memory: stb_image's FILE reader "rewinds" only
  // within its 128-byte buffer, so after a failed JPEG attempt it may parse the next
  // format from the middle of the file (found by fuzz_image_source); from memory every
  // format starts at byte 0, where the guards below look.
  Status read = ReadFile(file, frame);
  if (!read.ok()) {
    if (why) *why = read;
    return FrameResult::kSkipped;
  }
  const uint8_t* bytes = file_bytes_.data();
  const int size = static_cast<int>(file_size_);
  // Guards for three bugs of Debian's stb_image 2.27 (all found by fuzz_image_source), in
  // front of every stb call: stbi_info() already parses a JPEG's Huffman tables (heap
  // overflow), a PNG's chunk lengths (allocation of whatever a chunk claims) and a PNM's
  // header (signed overflow; 16-bit PPM read overflow). Each skips the file with the reason.
  // Only the five formats we support, told by their first bytes (image_format.h): stb
  // would also try GIF, PSD, PIC and HDR, whose readers crash, hang or hand out
  // uninitialised memory on short input.
  const ImageFormat format = SniffImageFormat(bytes, file_size_);
  if (format == ImageFormat::kUnknown) {
    if (why) {
      *why = Status::Error(StatusCode::kParseError,
                           "image %s (frame %llu): not a PNG, JPEG, PGM/PPM, BMP or TGA file",
                           file.c_str(), static_cast<unsigned long long>(frame));
    }
    return FrameResult::kSkipped;
  }
  const char* unsafe = nullptr;
  if (!PixelDataIsPresent(format, bytes, file_size_, &unsafe) ||
      !JpegHuffmanTablesAreSafe(bytes, file_size_, &unsafe) ||
      !PngChunksFitTheFile(bytes, file_size_, &unsafe) ||
      !PnmHeaderIsSafe(bytes, file_size_, &unsafe)) {
    if (why) {
      *why = Status::Error(StatusCode::kParseError, "image %s (frame %llu): %s", file.c_str(),
                           static_cast<unsigned long long>(frame), unsafe);
    }
    return FrameResult::kSkipped;
  }
  // Check the size from the header first, so an oversized image is rejected without
  // decoding (and without stb allocating width*height for it).
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(bytes, size, &w, &h, &channels)) {
    if (why) {
      *why = Status::Error(StatusCode::kParseError, "image %s (frame %llu): cannot decode: %s",
                           file.c_str(), static_cast<unsigned long long>(frame),
                           stbi_failure_reason() ? stbi_failure_reason() : "unknown format");
    }
    return FrameResult::kSkipped;
  }
  // Debian's stb_image 2.27 accepts a PNM header whose height (or width) field is missing
  // or zero ("P5\n1\x96...") and "decodes" a 1x0 image (found by fuzz_image_source): an
  // empty frame must not reach the detector.
  if (w < 1 || h < 1) {
    if (why) {
      *why = Status::Error(StatusCode::kParseError, "image %s (frame %llu) is %dx%d: empty image",
                           file.c_str(), static_cast<unsigned long long>(frame), w, h);
    }
    return FrameResult::kSkipped;
  }
  if (w > options_.max_width || h > options_.max_height) {
    if (why) {
      *why = Status::Error(StatusCode::kOutOfMemory,
                           "image %s (frame %llu) is %dx%d, larger than the maximum %dx%d",
                           file.c_str(), static_cast<unsigned long long>(frame), w, h,
                           options_.max_width, options_.max_height);
    }
    return FrameResult::kSkipped;
  }
  // desired_channels = 1: stb converts to luma itself ((77 R + 150 G + 29 B) >> 8).
  int dw = 0, dh = 0, dc = 0;
  stbi_uc* decoded = stbi_load_from_memory(bytes, size, &dw, &dh, &dc, 1);
  if (decoded == nullptr) {
    if (why) {
      *why = Status::Error(StatusCode::kParseError, "image %s (frame %llu): cannot decode: %s",
                           file.c_str(), static_cast<unsigned long long>(frame),
                           stbi_failure_reason() ? stbi_failure_reason() : "unknown error");
    }
    return FrameResult::kSkipped;
  }
  if (dw != w || dh != h) {  // info and load disagree (a decoder bug): do not trust either
    stbi_image_free(decoded);
    if (why) {
      *why =
          Status::Error(StatusCode::kCorrupt, "image %s (frame %llu): size changed while decoding",
                        file.c_str(), static_cast<unsigned long long>(frame));
    }
    return FrameResult::kSkipped;
  }
  std::memcpy(pixels_.data(), decoded, static_cast<size_t>(w) * static_cast<size_t>(h));
  stbi_image_free(decoded);
  view->data = pixels_.data();
  view->width = w;
  view->height = h;
  view->stride_bytes = w;
  view->frame = frame;
  view->time_s = static_cast<double>(frame) * options_.frame_interval_s;
  return FrameResult::kFrame;
}

void ImageSource::Close() {
  open_ = false;
  // Keep pixels_ allocated: a reopen reuses it (assign() does not shrink capacity).
}

const char* ImageSource::Describe() const { return describe_.c_str(); }

}  // namespace myoface::platform

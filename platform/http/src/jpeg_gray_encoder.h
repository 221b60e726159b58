#pragma once
// JpegGrayEncoder: 8-bit grayscale -> baseline JPEG with libjpeg(-turbo), into a buffer
// sized once. Runs on the page's service thread, never on the frame path.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace myoface::http {

class JpegGrayEncoder {
 public:
  /// Sizes the output for images up to max_width x max_height.
  void Init(int max_width, int max_height, int quality);
  /// Encodes `width` x `height` pixels (rows `stride` bytes apart) into out() + offset.
  /// Returns the JPEG's size, or 0 on a libjpeg error or an overflow (never exits).
  std::size_t Encode(const uint8_t* pixels, int width, int height, int stride);
  /// The output buffer; the JPEG starts at offset() (room before it for message headers).
  uint8_t* out() { return out_.data(); }
  static constexpr std::size_t offset() { return kHeadroom; }

  /// Bytes reserved before the JPEG: libwebsockets' LWS_PRE plus our 5-byte tag + frame.
  static constexpr std::size_t kHeadroom = 64;

 private:
  std::vector<uint8_t> out_;
  int quality_ = 70;
};

}  // namespace myoface::http

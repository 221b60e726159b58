#pragma once
// GrayView: a non-owning view of an 8-bit grayscale image (e.g. the Y plane of a camera
// buffer). Sources hand out views into buffers they own; a view is valid until the next
// call to FrameSource::Next() or Close().
#include <cstdint>

namespace myoface {

/// 8-bit grayscale image view; row r starts at data + r * stride_bytes.
struct GrayView {
  const uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride_bytes = 0;
  uint64_t frame = 0;  ///< Frame number from the source, from 0.
  double time_s = 0;   ///< Capture time, seconds (source clock; monotonic for cameras).
  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
};

}  // namespace myoface

// FrameDigest: see face_detection.h.
#include <cstring>

#include "myoface/platform/input/face_detection.h"

namespace myoface::platform {

uint64_t FrameDigest(const GrayView& frame) {
  // FNV-1a over 8-byte words (then the tail bytes) of each row, with the size mixed in:
  //
  // ~40 us for 640x480 on this machine, paid once per detection, not per frame.
  constexpr uint64_t kPrime = 0x100000001b3ull;
  uint64_t h = 0xcbf29ce484222325ull;
  h = (h ^ static_cast<uint64_t>(frame.width)) * kPrime;
  h = (h ^ static_cast<uint64_t>(frame.height)) * kPrime;
  if (frame.empty()) return h;
  const std::size_t w = static_cast<std::size_t>(frame.width);
  for (int r = 0; r < frame.height; ++r) {
    const uint8_t* row =
        frame.data + static_cast<std::size_t>(r) * static_cast<std::size_t>(frame.stride_bytes);
    std::size_t i = 0;
    for (; i + 8 <= w; i += 8) {
      uint64_t word;
      std::memcpy(&word, row + i, 8);
      h = (h ^ word) * kPrime;
      h ^= h >> 32;  // the multiply only carries upward: fold the high half back down
    }
    for (; i < w; ++i) h = (h ^ row[i]) * kPrime;
  }
  return h;
}

}  // namespace myoface::platform

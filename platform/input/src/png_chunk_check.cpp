#include "png_chunk_check.h"

#include <cstring>

namespace myoface::platform {

bool PngChunksFitTheFile(const uint8_t* data, std::size_t size, const char** reason) {
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (size < 8 || std::memcmp(data, kSignature, 8) != 0) return true;  // not a PNG
  // Each chunk: 4-byte big-endian length, 4-byte type, data, 4-byte CRC. stb stops at IEND.
  std::size_t pos = 8;
  while (size - pos >= 8) {
    const uint8_t* h = data + pos;
    const uint32_t length = static_cast<uint32_t>(h[0]) << 24 | static_cast<uint32_t>(h[1]) << 16 |
                            static_cast<uint32_t>(h[2]) << 8 | static_cast<uint32_t>(h[3]);
    pos += 8;
    if (length > size - pos) {
      if (reason) *reason = "corrupt PNG: a chunk declares more bytes than the file holds";
      return false;
    }
    if (std::memcmp(h + 4, "IEND", 4) == 0) break;
    if (size - pos - length < 4) break;  // no room for the CRC: stb reports the truncation
    pos += length + 4;                   // data + CRC
  }
  return true;
}

}  // namespace myoface::platform

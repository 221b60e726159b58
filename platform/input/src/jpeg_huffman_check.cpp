#include "jpeg_huffman_check.h"

namespace myoface::platform {
namespace {

/// Reads one byte; -1 at end of file.
int Byte(std::FILE* f) { return std::fgetc(f); }

}  // namespace

bool JpegHuffmanTablesAreSafe(const char* path, const char** reason) {
  std::FILE* f = std::fopen(path, "rb");
  if (!f) return true;
  bool safe = true;
  if (Byte(f) != 0xFF || Byte(f) != 0xD8) {  // not a JPEG (no SOI)
    std::fclose(f);
    return true;
  }
  // Walk every marker of the file: DHT segments may also come between the scans of a
  // progressive JPEG, so entropy-coded data is skipped up to the next real marker.
  for (;;) {
    int c = Byte(f);
    if (c < 0) break;
    if (c != 0xFF) continue;  // entropy-coded data (or garbage stb will reject)
    int m = Byte(f);
    while (m == 0xFF) m = Byte(f);  // fill bytes
    if (m < 0 || m == 0xD9) break;  // end of file / EOI
    if (m == 0x00 || m == 0x01 || (m >= 0xD0 && m <= 0xD8)) continue;  // no length field
    int hi = Byte(f), lo = Byte(f);
    if (hi < 0 || lo < 0) break;
    long length = (hi << 8 | lo) - 2;
    if (length < 0) break;
    if (m != 0xC4) {  // not DHT: skip the segment
      if (std::fseek(f, length, SEEK_CUR) != 0) break;
      continue;
    }
    // DHT: repeated {class/id byte, 16 code counts, the codes}.
    while (length > 0) {
      if (Byte(f) < 0) break;
      long n = 0;
      for (int i = 0; i < 16; ++i) {
        int k = Byte(f);
        if (k < 0) break;
        n += k;
      }
      if (n > 256) {
        safe = false;
        if (reason) *reason = "corrupt JPEG: a Huffman table declares more than 256 codes";
        break;
      }
      length -= 17 + n;
      if (std::fseek(f, n, SEEK_CUR) != 0) break;
    }
    if (!safe) break;
  }
  std::fclose(f);
  return safe;
}

}  // namespace myoface::platform

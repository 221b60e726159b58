#include "jpeg_huffman_check.h"

namespace myoface::platform {
namespace {

/// Bytes of a file in memory, read one at a time; -1 at the end (like fgetc's EOF).
struct Reader {
  const uint8_t* data;
  std::size_t size;
  std::size_t pos = 0;
  int Byte() { return pos < size ? data[pos++] : -1; }
  void Skip(long n) { pos = n >= 0 && static_cast<std::size_t>(n) < size - pos ? pos + n : size; }
};

}  // namespace

bool JpegHuffmanTablesAreSafe(const uint8_t* data, std::size_t size, const char** reason) {
  Reader r{data, size};
  // SOI the way stb_image reads every marker: 0xFF, any number of 0xFF fill bytes, then
  // the code. "FF FF D8" is a JPEG to stb (found by fuzz_image_source), so it is one here.
  int soi = -1;
  if (r.Byte() == 0xFF) {
    do soi = r.Byte();
    while (soi == 0xFF);
  }
  if (soi != 0xD8) return true;  // not a JPEG (no SOI)
  // Walk every marker of the file: DHT segments may also come between the scans of a
  // progressive JPEG, so entropy-coded data is skipped up to the next real marker.
  for (;;) {
    int c = r.Byte();
    if (c < 0) break;
    if (c != 0xFF) continue;  // entropy-coded data (or garbage stb will reject)
    int m = r.Byte();
    while (m == 0xFF) m = r.Byte();  // fill bytes
    if (m < 0 || m == 0xD9) break;  // end of file / EOI
    if (m == 0x00 || m == 0x01 || (m >= 0xD0 && m <= 0xD8)) continue;  // no length field
    int hi = r.Byte(), lo = r.Byte();
    if (hi < 0 || lo < 0) break;
    long length = (hi << 8 | lo) - 2;
    if (length < 0) break;
    if (m != 0xC4) {  // not DHT: skip the segment
      r.Skip(length);
      continue;
    }
    // DHT: repeated {class/id byte, 16 code counts, the codes}.
    while (length > 0) {
      if (r.Byte() < 0) break;
      long n = 0;
      for (int i = 0; i < 16; ++i) {
        int k = r.Byte();
        if (k < 0) break;
        n += k;
      }
      if (n > 256) {
        if (reason) *reason = "corrupt JPEG: a Huffman table declares more than 256 codes";
        return false;
      }
      length -= 17 + n;
      r.Skip(n);
    }
  }
  return true;
}

}  // namespace myoface::platform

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
  // stb_image 2.27 mallocs its decoder state without clearing it, so a scan that selects
  // a Huffman table no DHT defined decodes with garbage tables and indexes far outside
  // them (found by fuzz_image_source; 2.28 clears the state). Track which tables exist.
  bool defined[2][4] = {};  // [class: 0 DC, 1 AC][table id]
  bool progressive = false;
  // stb_image 2.27 does not clear a component's sample (baseline) or coefficient
  // (progressive) buffer either: a component no scan decodes (no SOS at all, a scan of
  // another component only, a progressive file with no DC-first scan for it) comes out
  // as uninitialised heap. Track the frame's components and which scans start them.
  int components[4] = {};
  bool started[4] = {};
  int num_components = -1;  // no frame header yet
  for (;;) {
    int c = r.Byte();
    if (c < 0) break;
    if (c != 0xFF) continue;  // entropy-coded data (or garbage stb will reject)
    int m = r.Byte();
    while (m == 0xFF) m = r.Byte();                                    // fill bytes
    if (m < 0 || m == 0xD9) break;                                     // end of file / EOI
    if (m == 0x00 || m == 0x01 || (m >= 0xD0 && m <= 0xD8)) continue;  // no length field
    int hi = r.Byte(), lo = r.Byte();
    if (hi < 0 || lo < 0) break;
    long length = (hi << 8 | lo) - 2;
    if (length < 0) break;
    if (m == 0xC2) progressive = true;  // SOF2; stb reads the frame header the same way
    if ((m == 0xC0 || m == 0xC1 || m == 0xC2) && num_components < 0) {  // P, Y, X, Nf, ...
      const std::size_t end = r.pos + static_cast<std::size_t>(length);
      r.Skip(5);
      const int nf = r.Byte();
      num_components = nf >= 1 && nf <= 4 ? nf : 0;  // stb rejects other counts itself
      for (int i = 0; i < num_components; ++i) {
        components[i] = r.Byte();
        r.Skip(2);
      }
      r.pos = end < r.size ? end : r.size;
      continue;
    }
    if (m == 0xDA) {  // SOS: Ns, Ns x {component, Td/Ta}, Ss, Se, Ah/Al
      const std::size_t end = r.pos + static_cast<std::size_t>(length);
      const int ns = r.Byte();
      int tables[4] = {};
      int ids[4] = {};
      const int count = ns >= 1 && ns <= 4 ? ns : 0;  // stb rejects other counts itself
      for (int i = 0; i < count; ++i) {
        ids[i] = r.Byte();
        tables[i] = r.Byte();
      }
      const int ss = r.Byte(), se = r.Byte(), a = r.Byte();
      if (count > 0 && ss >= 0 && se >= 0 && a >= 0) {
        // A baseline scan fills its components; a progressive DC-first scan clears them.
        if (!progressive || (ss == 0 && (a >> 4) == 0)) {
          for (int i = 0; i < count; ++i)
            for (int k = 0; k < num_components; ++k)
              if (components[k] == ids[i]) started[k] = true;
        }
        // Baseline scans use both tables (stb forces Se = 63); progressive DC first scans
        // (Ss = 0, Ah = 0) the DC table; progressive AC scans (Ss > 0) the AC table.
        const bool uses_dc = !progressive || (ss == 0 && (a >> 4) == 0);
        const bool uses_ac = !progressive || ss > 0;
        for (int i = 0; i < count; ++i) {
          const int td = (tables[i] >> 4) & 15, ta = tables[i] & 15;
          if ((uses_dc && td <= 3 && !defined[0][td]) || (uses_ac && ta <= 3 && !defined[1][ta])) {
            if (reason) *reason = "corrupt JPEG: a scan uses a Huffman table no DHT defined";
            return false;
          }
        }
      }
      r.pos = end < r.size ? end : r.size;
      continue;
    }
    if (m != 0xC4) {  // not DHT: skip the segment
      r.Skip(length);
      continue;
    }
    // DHT: repeated {class/id byte, 16 code counts, the codes}.
    while (length > 0) {
      const int q = r.Byte();
      if (q < 0) break;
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
      if ((q >> 4) <= 1 && (q & 15) <= 3) defined[q >> 4][q & 15] = true;
    }
  }
  for (int k = 0; k < num_components; ++k) {
    if (!started[k]) {
      if (reason) {
        *reason = progressive ? "corrupt JPEG: a component has no DC-first scan (no pixel data)"
                              : "corrupt JPEG: a component has no scan (no pixel data)";
      }
      return false;
    }
  }
  return true;
}

}  // namespace myoface::platform

#include "pnm_header_check.h"

#include <climits>

namespace myoface::platform {
namespace {

bool IsPnmSpace(int c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

struct Reader {
  const uint8_t* data;
  std::size_t size;
  std::size_t pos = 0;
  int Byte() { return pos < size ? data[pos++] : -1; }
};

// stbi__pnm_skip_whitespace: blanks, and '#' comments up to the end of the line.
int SkipWhitespace(Reader* r, int c) {
  for (;;) {
    while (c >= 0 && IsPnmSpace(c)) c = r->Byte();
    if (c != '#') return c;
    while (c >= 0 && c != '\n' && c != '\r') c = r->Byte();
  }
}

}  // namespace

bool PnmHeaderIsSafe(const uint8_t* data, std::size_t size, const char** reason) {
  Reader r{data, size};
  const int p = r.Byte();
  const int t = r.Byte();
  if (p != 'P' || (t != '5' && t != '6')) return true;  // the two PNM kinds stb_image reads
  int c = r.Byte();
  int64_t value = 0;
  for (int field = 0; field < 3; ++field) {  // width, height, maximum value
    c = SkipWhitespace(&r, c);
    value = 0;
    while (c >= '0' && c <= '9') {  // stbi__pnm_getinteger, with the bound it lacks
      value = value * 10 + (c - '0');
      if (value > INT_MAX) {
        if (reason) *reason = "corrupt PNM header: a number is larger than 2147483647";
        return false;
      }
      c = r.Byte();
    }
  }
  // A 16-bit PPM converted to gray: stb 2.27's stbi__pnm_load converts the channels with
  // the 8-bit routine, then reads the result as 16-bit: a heap read overflow (found by
  // fuzz_image_source under ASan; upstream 2.28 uses stbi__convert_format16). 16-bit
  // PGM needs no channel conversion and is fine.
  if (t == '6' && value > 255) {
    if (reason) *reason = "16-bit PPM (maximum value > 255) is not supported";
    return false;
  }
  return true;
}

}  // namespace myoface::platform

#include "image_format.h"

#include <climits>
#include <cstring>

namespace myoface::platform {
namespace {

// stb_image's own size limit (STBI_MAX_DIMENSIONS): larger headers are refused by stb, so
// the length checks below never multiply anything larger.
constexpr uint64_t kStbMaxDimension = 1u << 24;

uint32_t U16(const uint8_t* p) { return static_cast<uint32_t>(p[0] | p[1] << 8); }
uint32_t U32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}

bool Fail(const char** reason, const char* why) {
  if (reason) *reason = why;
  return false;
}

bool IsTgaPixelBits(int bits) {
  return bits == 8 || bits == 15 || bits == 16 || bits == 24 || bits == 32;
}

// stbi__tga_test, byte for byte.
bool PassesStbTgaTest(const uint8_t* d, std::size_t size) {
  if (size < 18) return false;
  const int colormap = d[1], type = d[2];
  if (colormap > 1) return false;
  if (colormap == 1) {
    if (type != 1 && type != 9) return false;
    if (!IsTgaPixelBits(d[7])) return false;
  } else if (type != 2 && type != 3 && type != 10 && type != 11) {
    return false;
  }
  if (U16(d + 12) < 1 || U16(d + 14) < 1) return false;
  const int bits = d[16];
  if (colormap == 1 && bits != 8 && bits != 16) return false;
  return IsTgaPixelBits(bits);
}

bool IsPnmSpace(int c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

// The header the way stbi__pnm_info reads it; the pixels start right after the one
// character that ends the maximum value.
bool PnmDataIsPresent(const uint8_t* d, std::size_t size, const char** reason) {
  std::size_t pos = 2;
  auto next = [&]() -> int { return pos < size ? d[pos++] : -1; };
  int c = next();
  uint64_t field[3] = {};
  for (uint64_t& value : field) {
    for (;;) {  // blanks and '#' comments
      while (c >= 0 && IsPnmSpace(c)) c = next();
      if (c != '#') break;
      while (c >= 0 && c != '\n' && c != '\r') c = next();
    }
    while (c >= '0' && c <= '9') {
      value = value * 10 + static_cast<uint64_t>(c - '0');
      if (value > INT_MAX) return true;  // PnmHeaderIsSafe refuses it, naming the reason
      c = next();
    }
  }
  const uint64_t width = field[0], height = field[1], max_value = field[2];
  if (width > kStbMaxDimension || height > kStbMaxDimension) return true;  // stb refuses
  const uint64_t channels = d[1] == '6' ? 3 : 1;
  const uint64_t need = width * height * channels * (max_value > 255 ? 2 : 1);
  const uint64_t have = c < 0 ? 0 : size - pos;
  if (have < need)
    return Fail(reason, "truncated PNM: the header promises more pixel bytes than the file holds");
  return true;
}

// stbi__bmp_parse_header + stbi__bmp_load: rows of 1/4/8/16/24/32 bits per pixel, each
// padded to 4 bytes, from the header's data offset on.
bool BmpDataIsPresent(const uint8_t* d, std::size_t size, const char** reason) {
  if (size < 30) return Fail(reason, "truncated BMP header");
  const uint32_t offset = U32(d + 10);
  const uint32_t header = U32(d + 14);
  uint64_t width = 0, height = 0;
  uint32_t bits = 0;
  if (header == 12) {
    width = U16(d + 18);
    height = U16(d + 20);
    bits = U16(d + 24);
  } else {
    if (size < 34) return Fail(reason, "truncated BMP header");
    const auto h = static_cast<int32_t>(U32(d + 22));
    // stb takes abs() of the height: INT_MIN would overflow it.
    if (h == INT32_MIN) return Fail(reason, "corrupt BMP: height -2147483648");
    width = U32(d + 18);
    height = static_cast<uint64_t>(h < 0 ? -static_cast<int64_t>(h) : h);
    bits = U16(d + 28);
  }
  if (width > kStbMaxDimension || height > kStbMaxDimension || width == 0 || height == 0)
    return true;                        // stb refuses these itself, or the empty-image check does
  if (offset > INT32_MAX) return true;  // stb: "bad BMP"
  if (offset < 14 + static_cast<uint64_t>(header))
    return Fail(reason, "corrupt BMP: pixel data offset inside the header");
  uint64_t row = 0;
  switch (bits) {
    case 1:
      row = (width + 7) / 8;
      break;
    case 4:
      row = (width + 1) / 2;
      break;
    case 8:
      row = width;
      break;
    case 16:
      row = 2 * width;
      break;
    case 24:
      row = 3 * width;
      break;
    case 32:
      row = 4 * width;
      break;
    default:
      return true;  // stb: "bad bpp"
  }
  const uint64_t padded = (row + 3) / 4 * 4;
  const uint64_t need = offset + padded * (height - 1) + row;
  if (size < need)
    return Fail(reason, "truncated BMP: the header promises more pixel rows than the file holds");
  return true;
}

// stbi__tga_load: after the 18-byte header come the image ID, then (colour-mapped only)
// stb skips "first entry" bytes and reads the palette, then the pixels: raw, or RLE
// packets (a count byte, then one pixel repeated or `count` literal pixels).
bool TgaDataIsPresent(const uint8_t* d, std::size_t size, const char** reason) {
  const bool indexed = d[1] == 1;
  const bool rle = d[2] >= 8;
  const uint64_t width = U16(d + 12), height = U16(d + 14);
  uint64_t pos = 18 + static_cast<uint64_t>(d[0]);
  if (indexed) {
    const uint64_t entries = U16(d + 5);
    if (entries == 0) return true;  // stb: "bad palette"
    pos += U16(d + 3) + entries * ((d[7] + 7u) / 8u);
  }
  const uint64_t pixel_bytes = (d[16] + 7u) / 8u;
  const uint64_t pixels = width * height;
  if (!rle) {
    if (size < pos + pixels * pixel_bytes)
      return Fail(reason, "truncated TGA: the header promises more pixels than the file holds");
    return true;
  }
  for (uint64_t covered = 0; covered < pixels;) {
    if (pos >= size) return Fail(reason, "truncated TGA: RLE data ends before the last pixel");
    const uint8_t packet = d[pos++];
    const uint64_t count = 1u + (packet & 127u);
    pos += (packet & 128u) ? pixel_bytes : count * pixel_bytes;
    if (pos > size) return Fail(reason, "truncated TGA: RLE data ends before the last pixel");
    covered += count;
  }
  return true;
}

}  // namespace

ImageFormat SniffImageFormat(const uint8_t* d, std::size_t size) {
  static const uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (size >= 8 && std::memcmp(d, kPng, 8) == 0) return ImageFormat::kPng;
  if (size >= 2 && d[0] == 'B' && d[1] == 'M') return ImageFormat::kBmp;
  if (size >= 2 && d[0] == 0xFF) {  // stbi__get_marker: 0xFF, fill bytes, the code
    std::size_t i = 1;
    while (i < size && d[i] == 0xFF) ++i;
    if (i < size && d[i] == 0xD8) return ImageFormat::kJpeg;
  }  // else perhaps a TGA with a 255-byte image ID
  if (size >= 2 && d[0] == 'P' && (d[1] == '5' || d[1] == '6')) return ImageFormat::kPnm;
  if (PassesStbTgaTest(d, size)) return ImageFormat::kTga;
  return ImageFormat::kUnknown;
}

const char* ImageFormatName(ImageFormat format) {
  switch (format) {
    case ImageFormat::kPng:
      return "PNG";
    case ImageFormat::kJpeg:
      return "JPEG";
    case ImageFormat::kPnm:
      return "PNM";
    case ImageFormat::kBmp:
      return "BMP";
    case ImageFormat::kTga:
      return "TGA";
    case ImageFormat::kUnknown:
      break;
  }
  return "unknown";
}

bool PixelDataIsPresent(ImageFormat format, const uint8_t* data, std::size_t size,
                        const char** reason) {
  switch (format) {
    case ImageFormat::kPnm:
      return PnmDataIsPresent(data, size, reason);
    case ImageFormat::kBmp:
      return BmpDataIsPresent(data, size, reason);
    case ImageFormat::kTga:
      return TgaDataIsPresent(data, size, reason);
    default:
      return true;
  }
}

}  // namespace myoface::platform

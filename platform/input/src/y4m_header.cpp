// Y4M stream header parsing. Format: "YUV4MPEG2" then space-separated tagged fields:
// W<width> H<height> F<num>:<den> I<p|t|b|m|?> A<n>:<d> C<chroma> X<extension>.
#include "myoface/platform/input/y4m_header.h"

#include <cstdlib>
#include <cstring>

namespace myoface::platform {
namespace {

constexpr char kMagic[] = "YUV4MPEG2";
constexpr int kMaxDimension = 16384;  // guards frame_bytes() against absurd headers

// Parses a positive decimal integer spanning exactly [begin, end).
bool ParsePositive(const char* begin, const char* end, int* out) {
  if (begin == end) return false;
  long value = 0;
  for (const char* p = begin; p < end; ++p) {
    if (*p < '0' || *p > '9') return false;
    value = value * 10 + (*p - '0');
    if (value > kMaxDimension * 1000L) return false;
  }
  *out = static_cast<int>(value);
  return value > 0;
}

bool TagIs(const char* begin, const char* end, const char* text) {
  const size_t n = std::strlen(text);
  return static_cast<size_t>(end - begin) == n && std::memcmp(begin, text, n) == 0;
}

}  // namespace

size_t Y4mHeader::frame_bytes() const {
  const size_t w = static_cast<size_t>(width), h = static_cast<size_t>(height);
  switch (chroma) {
    case Y4mChroma::kMono:
      return w * h;
    case Y4mChroma::k420:
      return w * h + 2 * (((w + 1) / 2) * ((h + 1) / 2));
    case Y4mChroma::k422:
      return w * h + 2 * (((w + 1) / 2) * h);
    case Y4mChroma::k444:
      return 3 * w * h;
  }
  return 0;
}

Status ParseY4mHeader(const char* line, size_t length, const char* name, Y4mHeader* out) {
  if (length > 0 && line[length - 1] == '\n') --length;
  const size_t magic_len = sizeof(kMagic) - 1;
  if (length < magic_len || std::memcmp(line, kMagic, magic_len) != 0 ||
      (length > magic_len && line[magic_len] != ' ')) {
    return Status::Error(StatusCode::kParseError,
                         "%s: not a Y4M file (the first line does not start with YUV4MPEG2)", name);
  }
  Y4mHeader header;
  const char* p = line + magic_len;
  const char* const end = line + length;
  while (p < end) {
    while (p < end && *p == ' ') ++p;
    if (p >= end) break;
    const char* field_end = p;
    while (field_end < end && *field_end != ' ') ++field_end;
    const char tag = *p;
    const char* value = p + 1;
    switch (tag) {
      case 'W':
        if (!ParsePositive(value, field_end, &header.width) || header.width > kMaxDimension) {
          return Status::Error(StatusCode::kParseError, "%s: bad Y4M width field '%.*s'", name,
                               static_cast<int>(field_end - p), p);
        }
        break;
      case 'H':
        if (!ParsePositive(value, field_end, &header.height) || header.height > kMaxDimension) {
          return Status::Error(StatusCode::kParseError, "%s: bad Y4M height field '%.*s'", name,
                               static_cast<int>(field_end - p), p);
        }
        break;
      case 'F': {
        const char* colon = static_cast<const char*>(std::memchr(value, ':', field_end - value));
        if (colon == nullptr || !ParsePositive(value, colon, &header.fps_num) ||
            !ParsePositive(colon + 1, field_end, &header.fps_den)) {
          return Status::Error(StatusCode::kParseError, "%s: bad Y4M frame rate field '%.*s'", name,
                               static_cast<int>(field_end - p), p);
        }
        break;
      }
      case 'I':
        // Only progressive (or unknown, which ffmpeg never writes) is supported: the gray
        // view would otherwise interleave two fields.
        if (!(TagIs(value, field_end, "p") || TagIs(value, field_end, "?"))) {
          return Status::Error(StatusCode::kParseError,
                               "%s: interlaced Y4M ('%.*s') is not supported; deinterlace first "
                               "(ffmpeg -vf yadif)",
                               name, static_cast<int>(field_end - p), p);
        }
        break;
      case 'C':
        if (TagIs(value, field_end, "420") || TagIs(value, field_end, "420jpeg") ||
            TagIs(value, field_end, "420paldv") || TagIs(value, field_end, "420mpeg2")) {
          header.chroma = Y4mChroma::k420;
        } else if (TagIs(value, field_end, "mono")) {
          header.chroma = Y4mChroma::kMono;
        } else if (TagIs(value, field_end, "422")) {
          header.chroma = Y4mChroma::k422;
        } else if (TagIs(value, field_end, "444")) {
          header.chroma = Y4mChroma::k444;
        } else {
          return Status::Error(StatusCode::kParseError,
                               "%s: Y4M colour space '%.*s' is not supported (8-bit mono, 420*, "
                               "422 or 444 only; convert with ffmpeg -pix_fmt gray)",
                               name, static_cast<int>(field_end - p), p);
        }
        break;
      case 'A':  // pixel aspect: irrelevant for landmarks
      case 'X':  // extensions (ffmpeg writes XYSCSS=420JPEG, XCOLORRANGE=...)
        break;
      default:
        return Status::Error(StatusCode::kParseError, "%s: unknown Y4M header field '%.*s'", name,
                             static_cast<int>(field_end - p), p);
    }
    p = field_end;
  }
  if (header.width == 0 || header.height == 0) {
    return Status::Error(StatusCode::kParseError, "%s: Y4M header lacks W (width) or H (height)",
                         name);
  }
  *out = header;
  return Status::Ok();
}

}  // namespace myoface::platform

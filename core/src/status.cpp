#include "myoface/core/status.h"

#include <algorithm>
#include <cstdio>

namespace myoface {

const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kParseError:
      return "parse error";
    case StatusCode::kNotFound:
      return "not found";
    case StatusCode::kOutOfMemory:
      return "out of memory";
    case StatusCode::kIoError:
      return "I/O error";
    case StatusCode::kUnavailable:
      return "unavailable";
    case StatusCode::kCorrupt:
      return "corrupt";
    case StatusCode::kInternal:
      return "internal error";
  }
  return "unknown";
}

Status Status::Error(StatusCode code, const char* fmt, ...) {
  Status s;
  s.code_ = code == StatusCode::kOk ? StatusCode::kInternal : code;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(s.message_, kMaxMessage, fmt, ap);
  va_end(ap);
  return s;
}

Status Status::ErrorV(StatusCode code, const char* prefix, const char* fmt, va_list ap) {
  Status s;
  s.code_ = code == StatusCode::kOk ? StatusCode::kInternal : code;
  std::size_t used = 0;
  if (prefix != nullptr && prefix[0] != '\0') {
    const int n = std::snprintf(s.message_, kMaxMessage, "%s: ", prefix);
    used = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), kMaxMessage - 1);
  }
  if (used < kMaxMessage - 1) std::vsnprintf(s.message_ + used, kMaxMessage - used, fmt, ap);
  return s;
}

Status ErrorPrefix::operator()(const char* fmt, ...) const {
  va_list ap;
  va_start(ap, fmt);
  Status s = Status::ErrorV(code, prefix, fmt, ap);
  va_end(ap);
  return s;
}

}  // namespace myoface

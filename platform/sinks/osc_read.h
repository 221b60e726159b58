#pragma once
// Helpers for the decoders: type-tag pattern checks before any argument is read, so a
// malformed message is rejected with a reason instead of reaching an accessor. Internal.
#include <cmath>
#include <cstddef>
#include <cstring>

namespace myoface::sinks::osc_read {

/// True if every tag in [tags, tags+n) is `c`.
inline bool AllTags(const char* tags, std::size_t n, char c) {
  for (std::size_t i = 0; i < n; ++i) {
    if (tags[i] != c) return false;
  }
  return true;
}

/// Copies an OSC string argument into a fixed buffer; false if it does not fit.
inline bool CopyName(const char* s, char* out, std::size_t capacity) {
  std::size_t len = std::strlen(s);
  if (len + 1 > capacity) return false;
  std::memcpy(out, s, len + 1);
  return true;
}

}  // namespace myoface::sinks::osc_read

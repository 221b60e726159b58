#pragma once
// Helpers for the decoders: type-tag pattern checks before any argument is read, so a
// malformed message is rejected with a reason instead of reaching an accessor. Internal.
#include <cmath>
#include <cstddef>
#include <cstdint>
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

/// Type tags of a message, never null: oscpack's TypeTags() returns null for a message
/// without a type tag string (or an empty one), and strcmp(nullptr, ...) would crash.
inline const char* TagsOrEmpty(const char* tags) { return tags != nullptr ? tags : ""; }

/// Checks the bundle framing of a datagram before oscpack walks it: every element size
/// must be non-negative, a multiple of 4 and fit in what is left of its bundle, and
/// bundles may nest at most `max_depth` levels below the top one. oscpack 1.1.0's
/// ReceivedBundle::Init adds a negative element size to its read pointer and loops
/// forever, so one crafted datagram would hang a receiver (found by fuzz_myoface_decoder).
/// A bare message (no "#bundle" header) is left to oscpack's own checks. The recursion
/// depth is bounded by `max_depth`, not by the input.
inline bool BundleFramingOk(const uint8_t* data, std::size_t size, int max_depth) {
  static const char kBundleTag[8] = {'#', 'b', 'u', 'n', 'd', 'l', 'e', '\0'};
  if (size < 8 || std::memcmp(data, kBundleTag, 8) != 0) return true;
  if (max_depth < 0 || size < 16) return false;
  std::size_t p = 16;  // "#bundle\0" + 8-byte timetag
  while (p < size) {
    if (size - p < 4) return false;
    const uint32_t u = (uint32_t{data[p]} << 24) | (uint32_t{data[p + 1]} << 16) |
                       (uint32_t{data[p + 2]} << 8) | uint32_t{data[p + 3]};
    if (u > 0x7fffffffu || (u & 3u) != 0 || u > size - p - 4) return false;
    if (!BundleFramingOk(data + p + 4, u, max_depth - 1)) return false;
    p += 4 + u;
  }
  return true;
}

}  // namespace myoface::sinks::osc_read

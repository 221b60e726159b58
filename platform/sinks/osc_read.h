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

/// Checks one OSC message's framing before oscpack parses it: a NUL-terminated address and
/// type-tag string, padded to 4 bytes, then every argument the tags name inside the
/// datagram. oscpack 1.1.0's ReceivedMessage::Init trusts a blob's size field and walks
/// past the end of the buffer on a negative or huge one (SEGV, found by fuzz_vmc_decoder);
/// unknown type tags are rejected here too.
inline bool MessageFramingOk(const uint8_t* data, std::size_t size) {
  auto padded_string = [&](std::size_t at, std::size_t* next) {
    for (std::size_t i = at; i < size; ++i) {
      if (data[i] == 0) {
        std::size_t end = (i + 4) & ~std::size_t{3};
        if (end > size) return false;
        *next = end;
        return true;
      }
    }
    return false;
  };
  if (size == 0 || (size & 3u) != 0 || data[0] != '/') return false;
  std::size_t p = 0;
  if (!padded_string(0, &p)) return false;
  if (p == size) return true;  // no type tags: no arguments
  if (data[p] != ',') return false;
  const std::size_t tags = p + 1;
  std::size_t args = 0;
  if (!padded_string(p, &args)) return false;
  for (std::size_t t = tags; data[t] != 0; ++t) {
    std::size_t need = 0;
    switch (data[t]) {
      case 'i': case 'f': case 'c': case 'r': case 'm': need = 4; break;
      case 'h': case 't': case 'd': need = 8; break;
      case 'T': case 'F': case 'N': case 'I': case '[': case ']': need = 0; break;
      case 's': case 'S':
        if (!padded_string(args, &args)) return false;
        continue;
      case 'b': {
        if (size - args < 4) return false;
        const uint32_t n = (uint32_t{data[args]} << 24) | (uint32_t{data[args + 1]} << 16) |
                           (uint32_t{data[args + 2]} << 8) | uint32_t{data[args + 3]};
        // Zero-length blobs are refused too: oscpack 1.1.0 mis-walks them (SEGV in
        // ReceivedMessage::Init, fuzz_vmc_decoder); none of our protocols sends blobs.
        if (n == 0 || n > 0x7fffffffu) return false;
        const std::size_t padded = (std::size_t{n} + 3) & ~std::size_t{3};
        if (padded > size - args - 4) return false;
        args += 4 + padded;
        continue;
      }
      default: return false;
    }
    if (need > size - args) return false;
    args += need;
  }
  return true;
}

/// Checks the bundle framing of a datagram before oscpack walks it: every element size
/// must be non-negative, a multiple of 4 and fit in what is left of its bundle, and
/// bundles may nest at most `max_depth` levels below the top one. oscpack 1.1.0's
/// ReceivedBundle::Init adds a negative element size to its read pointer and loops
/// forever, so one crafted datagram would hang a receiver (found by fuzz_myoface_decoder).
/// A message (bare, or an element) must pass MessageFramingOk. The recursion
/// depth is bounded by `max_depth`, not by the input.
inline bool BundleFramingOk(const uint8_t* data, std::size_t size, int max_depth) {
  static const char kBundleTag[8] = {'#', 'b', 'u', 'n', 'd', 'l', 'e', '\0'};
  if (size < 8 || std::memcmp(data, kBundleTag, 8) != 0) return MessageFramingOk(data, size);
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

#pragma once
// Exact OSC sizes, so the encoders can plan datagrams (how many names or landmarks fit
// one) before writing; OscWriter still refuses anything that would not fit. Internal to
// platform/sinks.
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace myoface::sinks::osc_sizes {

/// Rounds up to the 4-byte OSC alignment.
constexpr std::size_t Pad4(std::size_t n) { return (n + 3) & ~std::size_t{3}; }

/// Bytes of an OSC string argument (NUL included, padded).
inline std::size_t String(const char* s) { return Pad4(std::strlen(s) + 1); }

/// Bytes of a message with this address, `num_tags` type tags and `arg_bytes` of arguments.
inline std::size_t Message(const char* address, std::size_t num_tags, std::size_t arg_bytes) {
  return String(address) + Pad4(num_tags + 2) + arg_bytes;  // ',' + tags + NUL
}

/// "#bundle\0" + 8-byte timetag.
constexpr std::size_t kBundleHeader = 16;
/// Each bundle element is prefixed by its int32 size.
constexpr std::size_t kElementPrefix = 4;

/// OSC/NTP timetag for a Unix time in seconds; 0 or negative -> 1 ("immediately").
inline uint64_t TimeTagFromUnix(double unix_s) {
  if (!(unix_s > 0)) return 1;
  constexpr double kNtpFromUnix = 2208988800.0;  // 1900-01-01 to 1970-01-01, seconds
  double ntp = unix_s + kNtpFromUnix;
  uint64_t secs = static_cast<uint64_t>(ntp);
  uint64_t frac = static_cast<uint64_t>((ntp - static_cast<double>(secs)) * 4294967296.0);
  if (frac > 0xffffffffu) frac = 0xffffffffu;
  return (secs << 32) | frac;
}

}  // namespace myoface::sinks::osc_sizes

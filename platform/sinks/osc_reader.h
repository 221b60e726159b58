#pragma once
// Bounds-checked OSC 1.0 parsing of one received datagram, for the decoders. Nothing is
// trusted: every size word is checked against the bytes left (non-negative, a multiple
// of 4), every string must end in a NUL inside its element, every type tag must be
// known and its argument must fit. A failure returns false with a static reason string
// (the decoders wrap it into their Status with context); no allocation, no exceptions,
// views point into the caller's datagram. Internal to platform/sinks
// (replaces Debian's oscpack: its arm64 build has an 8-byte int32, and 1.1.0 hung or
// crashed on negative element sizes and bad blob sizes, found by our fuzzers).
#include <cstddef>
#include <cstdint>

namespace myoface::sinks {

/// True if the packet starts like a bundle ("#bundle\0").
bool IsOscBundle(const uint8_t* data, std::size_t size);

/// Checks a whole packet before anything is decoded, so a decoder never acts on the
/// first half of a datagram whose second half is broken: a message must pass
/// ParseOscMessage; a bundle's header and every element size must be right, each element
/// a valid packet, and bundles may nest at most `max_depth` levels below this one (the
/// recursion is bounded by max_depth, not by the input). On failure *why says why.
bool CheckOscPacket(const uint8_t* data, std::size_t size, int max_depth, const char** why);

/// One message, its framing fully checked by ParseOscMessage.
struct OscMessage {
  const char* address = "";  ///< NUL-terminated, starts with '/'.
  const char* tags = "";     ///< Type tags without the ',' ("" when none), NUL-terminated.
  std::size_t num_tags = 0;
  const uint8_t* args = nullptr;  ///< First argument byte.
  std::size_t args_size = 0;      ///< Bytes from args to the element's end.
};

/// Parses a message element: a padded address starting with '/', then optionally a
/// padded type-tag string starting with ',' (a message without one has no arguments),
/// then the arguments every tag names, all inside [data, data+size).
/// On failure *why says what is wrong.
bool ParseOscMessage(const uint8_t* data, std::size_t size, OscMessage* out, const char** why);

/// Reads a message's arguments in order, each checked against its type tag.
class OscArgReader {
 public:
  explicit OscArgReader(const OscMessage& m) : m_(m) {}
  /// Each read fails (false, error() says why) when no argument is left or the next
  /// one has another type tag; the reader then stays failed.
  bool Int32(int32_t* v);
  bool Float(float* v);
  bool Double(double* v);
  /// A NUL-terminated string inside the message (ParseOscMessage checked the NUL).
  bool String(const char** s);
  /// Arguments not read yet.
  std::size_t remaining() const { return m_.num_tags - next_; }
  const char* error() const { return error_; }

 private:
  const uint8_t* Take(char tag, std::size_t bytes);
  const OscMessage& m_;
  const char* error_ = nullptr;
  std::size_t next_ = 0;  ///< Next tag index.
  std::size_t at_ = 0;    ///< Next argument byte offset.
};

/// Walks the elements of one bundle. Open() checks the header; each Next() checks the
/// next element's size word against what is left. Nesting is the caller's business
/// (open a new OscBundleReader on an element that IsOscBundle), so the depth is bounded
/// by the caller's limit, never by the input.
class OscBundleReader {
 public:
  /// "#bundle\0", an 8-byte timetag, then elements to the end of [data, data+size).
  bool Open(const uint8_t* data, std::size_t size);
  uint64_t timetag() const { return timetag_; }
  /// The next element's bytes; false at the end (error() null) or on a bad size word
  /// (error() says why).
  bool Next(const uint8_t** element, std::size_t* element_size);
  const char* error() const { return error_; }

 private:
  const char* error_ = nullptr;
  const uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t at_ = 0;
  uint64_t timetag_ = 0;
};

/// Big-endian loads (the caller has checked the bounds).
inline uint32_t OscLoad32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
inline uint64_t OscLoad64(const uint8_t* p) {
  return (uint64_t{OscLoad32(p)} << 32) | OscLoad32(p + 4);
}

}  // namespace myoface::sinks

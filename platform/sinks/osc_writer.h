#pragma once
// OscWriter: writes one OSC 1.0 packet (a message, or a bundle of messages and bundles)
// into a caller's fixed buffer. No exceptions and no allocation: a write that would not
// fit (or a call out of order) puts the writer into a failed state, every later call is
// a no-op, and the caller checks ok() before sending; an overflowing datagram is never
// sent. Big-endian throughout, strings NUL-terminated and padded to 4 bytes, every
// bundle element prefixed by its size (patched in when it ends). Internal to
// platform/sinks (replaces Debian's oscpack, whose arm64 build has an 8-byte int32).
#include <cstddef>
#include <cstdint>

namespace myoface::sinks {

class OscWriter {
 public:
  /// Bundles may nest this deep (the top one counts); deeper is refused.
  static constexpr int kMaxDepth = 8;

  OscWriter(uint8_t* buffer, std::size_t capacity) : buf_(buffer), cap_(capacity) {}

  /// "#bundle\0" + the 64-bit NTP timetag (1 = immediately). Inside a bundle the new
  /// bundle becomes one of its elements.
  void BeginBundle(uint64_t timetag);
  void EndBundle();
  /// Starts a message: its address (must start with '/'), then arguments, then
  /// EndMessage, which inserts the type-tag string (',' + one tag per argument) between
  /// the address and the arguments.
  void BeginMessage(const char* address);
  void EndMessage();

  void Int32(int32_t v);       ///< 'i'
  void Float(float v);         ///< 'f', IEEE 754 single, big-endian
  void Double(double v);       ///< 'd', IEEE 754 double, big-endian
  void String(const char* s);  ///< 's', NUL + padding to 4 bytes
  void TimeTag(uint64_t t);    ///< 't'

  /// False once anything did not fit or was called out of order.
  bool ok() const { return error_ == nullptr; }
  /// Why it failed (null while ok()).
  const char* error() const { return error_; }
  /// Bytes of the packet so far; the packet is complete when ok() and every bundle and
  /// message has ended (complete()).
  std::size_t size() const { return pos_; }
  bool complete() const { return ok() && depth_ == 0 && !in_message_ && pos_ > 0; }

 private:
  void Fail(const char* why);
  bool Reserve(std::size_t n);  ///< Room for n more bytes (before the pending type tags)?
  void Put32(uint32_t v);
  void Put64(uint64_t v);
  bool Arg(char tag, std::size_t bytes);  ///< Checks order + room, records the tag.
  void OpenElement();                     ///< Size placeholder when inside a bundle.

  uint8_t* buf_;
  std::size_t cap_;
  std::size_t pos_ = 0;
  const char* error_ = nullptr;
  int depth_ = 0;                               ///< Open bundles.
  std::size_t bundle_size_at_[kMaxDepth] = {};  ///< Per open bundle: where its size word is,
  bool bundle_has_size_[kMaxDepth] = {};        ///< if it has one (the top bundle has none).
  bool in_message_ = false;
  bool message_has_size_ = false;
  std::size_t message_size_at_ = 0;  ///< The message's size word.
  std::size_t args_at_ = 0;          ///< First argument byte.
  std::size_t num_tags_ = 0;         ///< Tags so far, kept at the end of the buffer, backwards.
};

}  // namespace myoface::sinks

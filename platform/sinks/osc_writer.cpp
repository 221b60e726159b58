// OscWriter. The type tags of the open message are not known until it ends, so they are
// collected at the far end of the buffer (growing backwards, as oscpack does) and moved
// into place by EndMessage; the room check always counts the final tag string, so it
// fits whenever the writes before it did, and the limit is exact: a packet of exactly
// the buffer's size is written.
#include "osc_writer.h"

#include <algorithm>
#include <cstring>

#include "osc_sizes.h"

namespace myoface::sinks {

namespace {
constexpr char kBundleTag[8] = {'#', 'b', 'u', 'n', 'd', 'l', 'e', '\0'};
}  // namespace

void OscWriter::Fail(const char* why) {
  if (error_ == nullptr) error_ = why;
}

bool OscWriter::Reserve(std::size_t n) {
  if (error_ != nullptr) return false;
  // The pending tag string: ',' + tags + NUL, padded (nothing outside a message).
  const std::size_t tags = in_message_ ? osc_sizes::Pad4(num_tags_ + 2) : 0;
  if (pos_ > cap_ || tags > cap_ - pos_ || n > cap_ - pos_ - tags) {
    Fail("OSC packet does not fit its buffer");
    return false;
  }
  return true;
}

void OscWriter::Put32(uint32_t v) {
  buf_[pos_++] = static_cast<uint8_t>(v >> 24);
  buf_[pos_++] = static_cast<uint8_t>(v >> 16);
  buf_[pos_++] = static_cast<uint8_t>(v >> 8);
  buf_[pos_++] = static_cast<uint8_t>(v);
}

void OscWriter::Put64(uint64_t v) {
  Put32(static_cast<uint32_t>(v >> 32));
  Put32(static_cast<uint32_t>(v));
}

void OscWriter::OpenElement() {
  // Called after Reserve() counted the 4 bytes.
  Put32(0);  // patched by the matching End*
}

void OscWriter::BeginBundle(uint64_t timetag) {
  if (error_ != nullptr) return;
  if (in_message_) return Fail("OSC bundle begun inside a message");
  if (depth_ == 0 && pos_ != 0) return Fail("OSC packet already complete");
  if (depth_ >= kMaxDepth) return Fail("OSC bundles nested too deep");
  const bool has_size = depth_ > 0;
  if (!Reserve((has_size ? 4 : 0) + 16)) return;
  bundle_has_size_[depth_] = has_size;
  bundle_size_at_[depth_] = pos_;
  if (has_size) OpenElement();
  std::memcpy(buf_ + pos_, kBundleTag, 8);
  pos_ += 8;
  Put64(timetag);
  ++depth_;
}

void OscWriter::EndBundle() {
  if (error_ != nullptr) return;
  if (in_message_) return Fail("OSC bundle ended inside a message");
  if (depth_ == 0) return Fail("OSC EndBundle without BeginBundle");
  --depth_;
  if (bundle_has_size_[depth_]) {
    const std::size_t at = bundle_size_at_[depth_];
    const std::size_t end = pos_;
    pos_ = at;
    Put32(static_cast<uint32_t>(end - at - 4));
    pos_ = end;
  }
}

void OscWriter::BeginMessage(const char* address) {
  if (error_ != nullptr) return;
  if (in_message_) return Fail("OSC message begun inside a message");
  if (depth_ == 0 && pos_ != 0) return Fail("OSC packet already complete");
  if (address == nullptr || address[0] != '/') return Fail("OSC address must start with '/'");
  const std::size_t len = std::strlen(address);
  const bool has_size = depth_ > 0;
  // The address, and room for the smallest tag string (",\0\0\0").
  if (!Reserve((has_size ? 4 : 0) + osc_sizes::Pad4(len + 1) + 4)) return;
  message_has_size_ = has_size;
  message_size_at_ = pos_;
  if (has_size) OpenElement();
  const std::size_t padded = osc_sizes::Pad4(len + 1);
  std::memcpy(buf_ + pos_, address, len);
  std::memset(buf_ + pos_ + len, 0, padded - len);
  pos_ += padded;
  args_at_ = pos_;
  num_tags_ = 0;
  in_message_ = true;
}

bool OscWriter::Arg(char tag, std::size_t bytes) {
  if (error_ != nullptr) return false;
  if (!in_message_) {
    Fail("OSC argument outside a message");
    return false;
  }
  // The new tag may grow the tag string by 4 bytes.
  const std::size_t grow = osc_sizes::Pad4(num_tags_ + 3) - osc_sizes::Pad4(num_tags_ + 2);
  if (!Reserve(bytes + grow)) return false;
  ++num_tags_;
  buf_[cap_ - num_tags_] = static_cast<uint8_t>(tag);
  return true;
}

void OscWriter::EndMessage() {
  if (error_ != nullptr) return;
  if (!in_message_) return Fail("OSC EndMessage without BeginMessage");
  // [args_at_, cap_) holds: the arguments A, free space, the tags R (backwards). Reserve()
  // kept pos_ + tag_bytes <= cap_, so the final tag string + A fit.
  const std::size_t n = num_tags_;
  const std::size_t tag_bytes = osc_sizes::Pad4(n + 2);
  const std::size_t arg_bytes = pos_ - args_at_;
  uint8_t* const t = buf_ + args_at_;
  if (pos_ + tag_bytes <= cap_ - n) {
    // Usual case: A moved up does not reach R. Move A, then copy the tags out of R.
    std::memmove(t + tag_bytes, t, arg_bytes);
    for (std::size_t i = 0; i < n; ++i) t[1 + i] = buf_[cap_ - 1 - i];
  } else {
    // Nearly full: A moved up would overwrite R. Rotate R to the front (in place, no
    // allocation; only here, it costs a pass over A), put the tags in order, then move A
    // up to leave exactly the tag string's room before it.
    std::rotate(t, buf_ + cap_ - n, buf_ + cap_);   // R, A, free
    std::reverse(t, t + n);                         // tags in order
    std::memmove(t + tag_bytes, t + n, arg_bytes);  // A to its place (tag_bytes > n)
    std::memmove(t + 1, t, n);
  }
  t[0] = ',';
  std::memset(t + 1 + n, 0, tag_bytes - 1 - n);
  pos_ = args_at_ + tag_bytes + arg_bytes;
  in_message_ = false;
  num_tags_ = 0;
  if (message_has_size_) {
    const std::size_t end = pos_;
    pos_ = message_size_at_;
    Put32(static_cast<uint32_t>(end - message_size_at_ - 4));
    pos_ = end;
  }
}

void OscWriter::Int32(int32_t v) {
  if (Arg('i', 4)) Put32(static_cast<uint32_t>(v));
}

void OscWriter::Float(float v) {
  if (!Arg('f', 4)) return;
  uint32_t u;
  std::memcpy(&u, &v, 4);
  Put32(u);
}

void OscWriter::Double(double v) {
  if (!Arg('d', 8)) return;
  uint64_t u;
  std::memcpy(&u, &v, 8);
  Put64(u);
}

void OscWriter::String(const char* s) {
  if (s == nullptr) return Fail("OSC string argument is null");
  const std::size_t len = std::strlen(s);
  const std::size_t padded = osc_sizes::Pad4(len + 1);
  if (!Arg('s', padded)) return;
  std::memcpy(buf_ + pos_, s, len);
  std::memset(buf_ + pos_ + len, 0, padded - len);
  pos_ += padded;
}

void OscWriter::TimeTag(uint64_t t) {
  if (Arg('t', 8)) Put64(t);
}

}  // namespace myoface::sinks

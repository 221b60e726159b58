// Bounds-checked OSC 1.0 parsing. Subsumes the framing checks the decoders ran before
// oscpack (osc_read.h's BundleFramingOk / MessageFramingOk): the same rules, now in the
// only parser, so no later step can walk past what was checked.
#include "osc_reader.h"

#include <cstring>

namespace myoface::sinks {
namespace {

constexpr char kBundleTag[8] = {'#', 'b', 'u', 'n', 'd', 'l', 'e', '\0'};

/// The padded string at [at, size): its end (next 4-byte boundary after the NUL) in
/// *next; false if there is no NUL, or the padding runs past the end.
bool PaddedString(const uint8_t* data, std::size_t size, std::size_t at, std::size_t* next) {
  const void* nul = at < size ? std::memchr(data + at, 0, size - at) : nullptr;
  if (nul == nullptr) return false;
  const std::size_t i = static_cast<std::size_t>(static_cast<const uint8_t*>(nul) - data);
  const std::size_t end = (i + 4) & ~std::size_t{3};
  if (end > size) return false;
  *next = end;
  return true;
}

}  // namespace

bool IsOscBundle(const uint8_t* data, std::size_t size) {
  return size >= 8 && std::memcmp(data, kBundleTag, 8) == 0;
}

bool ParseOscMessage(const uint8_t* data, std::size_t size, OscMessage* out, const char** why) {
  *out = OscMessage{};
  auto fail = [why](const char* reason) {
    *why = reason;
    return false;
  };
  if (size == 0) return fail("empty OSC message");
  if ((size & 3u) != 0) return fail("OSC message size is not a multiple of 4");
  if (data[0] != '/') return fail("OSC message address does not start with '/'");
  std::size_t p = 0;
  if (!PaddedString(data, size, 0, &p))
    return fail("OSC address has no NUL (or its padding is cut off)");
  out->address = reinterpret_cast<const char*>(data);
  if (p == size) {  // no type-tag string (old senders): no arguments
    out->args = data + p;
    return true;
  }
  if (data[p] != ',') return fail("OSC type-tag string does not start with ','");
  const std::size_t tags = p + 1;
  std::size_t args = 0;
  if (!PaddedString(data, size, p, &args))
    return fail("OSC type-tag string has no NUL (or its padding is cut off)");
  out->tags = reinterpret_cast<const char*>(data + tags);
  out->num_tags = std::strlen(out->tags);
  out->args = data + args;
  out->args_size = size - args;
  // Every tag's argument must be inside the message.
  for (std::size_t t = tags; data[t] != 0; ++t) {
    std::size_t need = 0;
    switch (data[t]) {
      case 'i':
      case 'f':
      case 'c':
      case 'r':
      case 'm':
        need = 4;
        break;
      case 'h':
      case 't':
      case 'd':
        need = 8;
        break;
      case 'T':
      case 'F':
      case 'N':
      case 'I':
      case '[':
      case ']':
        need = 0;
        break;
      case 's':
      case 'S':
        if (!PaddedString(data, size, args, &args))
          return fail("OSC string argument has no NUL inside the message");
        continue;
      case 'b': {
        if (size - args < 4) return fail("OSC blob size is cut off");
        const uint32_t n = OscLoad32(data + args);
        if (n > 0x7fffffffu) return fail("OSC blob size is negative");
        const std::size_t padded = (std::size_t{n} + 3) & ~std::size_t{3};
        if (padded > size - args - 4) return fail("OSC blob is longer than the message");
        args += 4 + padded;
        continue;
      }
      default:
        return fail("unknown OSC type tag");
    }
    if (need > size - args) return fail("OSC argument is cut off");
    args += need;
  }
  return true;
}

bool CheckOscPacket(const uint8_t* data, std::size_t size, int max_depth, const char** why) {
  if (!IsOscBundle(data, size)) {
    OscMessage m;
    return ParseOscMessage(data, size, &m, why);
  }
  if (max_depth < 0) {
    *why = "OSC bundles nested too deep";
    return false;
  }
  OscBundleReader b;
  if (!b.Open(data, size)) {
    *why = b.error();
    return false;
  }
  const uint8_t* el = nullptr;
  std::size_t n = 0;
  while (b.Next(&el, &n)) {
    if (!CheckOscPacket(el, n, max_depth - 1, why)) return false;
  }
  if (b.error() != nullptr) {
    *why = b.error();
    return false;
  }
  return true;
}

const uint8_t* OscArgReader::Take(char tag, std::size_t bytes) {
  if (error_ != nullptr) return nullptr;
  if (next_ >= m_.num_tags) {
    error_ = "no OSC argument left";
    return nullptr;
  }
  if (m_.tags[next_] != tag) {
    error_ = "OSC argument has another type tag";
    return nullptr;
  }
  // ParseOscMessage checked this; checked again so a misuse cannot read out of bounds.
  if (bytes > m_.args_size - at_) {
    error_ = "OSC argument is cut off";
    return nullptr;
  }
  const uint8_t* p = m_.args + at_;
  ++next_;
  at_ += bytes;
  return p;
}

bool OscArgReader::Int32(int32_t* v) {
  const uint8_t* p = Take('i', 4);
  if (p == nullptr) return false;
  *v = static_cast<int32_t>(OscLoad32(p));
  return true;
}

bool OscArgReader::Float(float* v) {
  const uint8_t* p = Take('f', 4);
  if (p == nullptr) return false;
  const uint32_t u = OscLoad32(p);
  std::memcpy(v, &u, 4);
  return true;
}

bool OscArgReader::Double(double* v) {
  const uint8_t* p = Take('d', 8);
  if (p == nullptr) return false;
  const uint64_t u = OscLoad64(p);
  std::memcpy(v, &u, 8);
  return true;
}

bool OscArgReader::String(const char** s) {
  if (error_ != nullptr || next_ >= m_.num_tags || m_.tags[next_] != 's') {
    return Take('s', 0) != nullptr;  // sets the reason
  }
  std::size_t end = 0;
  if (!PaddedString(m_.args, m_.args_size, at_, &end)) {
    error_ = "OSC string argument has no NUL inside the message";
    return false;
  }
  *s = reinterpret_cast<const char*>(m_.args + at_);
  ++next_;
  at_ = end;
  return true;
}

bool OscBundleReader::Open(const uint8_t* data, std::size_t size) {
  error_ = nullptr;
  data_ = data;
  size_ = size;
  at_ = 16;
  if (!IsOscBundle(data, size)) {
    error_ = "not an OSC bundle";
    return false;
  }
  if (size < 16) {
    error_ = "OSC bundle timetag is cut off";
    return false;
  }
  if ((size & 3u) != 0) {
    error_ = "OSC bundle size is not a multiple of 4";
    return false;
  }
  timetag_ = OscLoad64(data + 8);
  return true;
}

bool OscBundleReader::Next(const uint8_t** element, std::size_t* element_size) {
  *element = nullptr;
  *element_size = 0;
  if (error_ != nullptr || at_ >= size_) return false;
  if (size_ - at_ < 4) {
    error_ = "OSC bundle element size is cut off";
    return false;
  }
  const uint32_t u = OscLoad32(data_ + at_);
  if (u > 0x7fffffffu) {
    error_ = "OSC bundle element size is negative";
    return false;
  }
  if ((u & 3u) != 0) {
    error_ = "OSC bundle element size is not a multiple of 4";
    return false;
  }
  if (u > size_ - at_ - 4) {
    error_ = "OSC bundle element is longer than its bundle";
    return false;
  }
  *element = data_ + at_ + 4;
  *element_size = u;
  at_ += 4 + u;
  return true;
}

}  // namespace myoface::sinks

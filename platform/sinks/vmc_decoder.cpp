// VMC decoder: walks the bundle tree (bounded depth), validates the known addresses.
#include "myoface/platform/sinks/vmc_decoder.h"

#include <cmath>
#include <cstring>

#include "osc_reader.h"

namespace myoface::sinks {
namespace {

#define BAD(...) Status::Error(StatusCode::kParseError, __VA_ARGS__)
constexpr int kMaxBundleDepth = 4;

/// An argument read failed (unreachable once the type tags were checked; kept explicit).
Status ArgError(const OscArgReader& it, const char* address) {
  return BAD("vmc: %s: %s", address, it.error() != nullptr ? it.error() : "bad argument");
}

Status Floats(OscArgReader& it, int n, float* out, const char* address) {
  for (int i = 0; i < n; ++i) {
    float v = 0;
    if (!it.Float(&v)) return ArgError(it, address);
    if (!std::isfinite(v)) return BAD("vmc: %s argument %d is not finite", address, i);
    out[i] = v;
  }
  return Status::Ok();
}

bool AllTags(const char* tags, std::size_t n, char c) {
  for (std::size_t i = 0; i < n; ++i) {
    if (tags[i] != c) return false;
  }
  return true;
}

Status DecodeMessage(const uint8_t* data, std::size_t size, VmcDatagram* out) {
  OscMessage m;
  const char* why = "";
  if (!ParseOscMessage(data, size, &m, &why)) return BAD("vmc: malformed OSC: %s", why);
  const char* address = m.address;
  const char* tags = m.tags;
  const std::size_t ntags = m.num_tags;
  OscArgReader it(m);
  if (std::strcmp(address, "/VMC/Ext/Blend/Val") == 0) {
    if (std::strcmp(tags, "sf") != 0)
      return BAD("vmc: /VMC/Ext/Blend/Val type tags \",%.40s\" are not ,sf", tags);
    if (out->num_blend >= kMaxVmcBlendValues)
      return BAD("vmc: more than %d blend values", kMaxVmcBlendValues);
    const int i = out->num_blend;
    const char* name = "";
    if (!it.String(&name)) return ArgError(it, address);
    if (std::strlen(name) + 1 > static_cast<std::size_t>(kMaxNameBytes)) {
      return BAD("vmc: blend shape name longer than %d bytes", kMaxNameBytes - 1);
    }
    std::memcpy(out->blend_name[i], name, std::strlen(name) + 1);
    MYOFACE_RETURN_IF_ERROR(Floats(it, 1, &out->blend_value[i], address));
    ++out->num_blend;
  } else if (std::strcmp(address, "/VMC/Ext/Blend/Apply") == 0) {
    if (ntags != 0) return BAD("vmc: /VMC/Ext/Blend/Apply has arguments \",%.40s\"", tags);
    out->applied = true;
  } else if (std::strcmp(address, "/VMC/Ext/Bone/Pos") == 0) {
    if (std::strcmp(tags, "sfffffff") != 0) {
      return BAD("vmc: /VMC/Ext/Bone/Pos type tags \",%.40s\" are not ,sfffffff", tags);
    }
    const char* bone = "";
    if (!it.String(&bone)) return ArgError(it, address);
    if (std::strcmp(bone, "Head") != 0) {
      ++out->other_messages;
      return Status::Ok();
    }
    MYOFACE_RETURN_IF_ERROR(Floats(it, 3, out->head_position, address));
    MYOFACE_RETURN_IF_ERROR(Floats(it, 4, out->head_quat_xyzw, address));
    out->has_head = true;
  } else if (std::strcmp(address, "/VMC/Ext/OK") == 0) {
    if (ntags < 1 || ntags > 4 || !AllTags(tags, ntags, 'i')) {
      return BAD("vmc: /VMC/Ext/OK type tags \",%.40s\" are not 1..4 ints", tags);
    }
    out->num_ok_args = static_cast<int>(ntags);
    for (std::size_t i = 0; i < ntags; ++i) {
      int32_t v = 0;
      if (!it.Int32(&v)) return ArgError(it, address);
      out->ok[i] = v;
    }
    out->has_ok = true;
  } else if (std::strcmp(address, "/VMC/Ext/T") == 0) {
    if (std::strcmp(tags, "f") != 0)
      return BAD("vmc: /VMC/Ext/T type tags \",%.40s\" are not ,f", tags);
    MYOFACE_RETURN_IF_ERROR(Floats(it, 1, &out->time_s, address));
    out->has_time = true;
  } else {
    ++out->other_messages;
  }
  return Status::Ok();
}

/// Depth-first over the elements; the recursion stops at kMaxBundleDepth (the framing
/// check already refused deeper input).
Status DecodeBundle(const uint8_t* data, std::size_t size, int depth, VmcDatagram* out) {
  if (depth > kMaxBundleDepth) return BAD("vmc: bundles nested deeper than %d", kMaxBundleDepth);
  OscBundleReader b;
  if (!b.Open(data, size)) return BAD("vmc: malformed OSC: %s", b.error());
  const uint8_t* el = nullptr;
  std::size_t n = 0;
  while (b.Next(&el, &n)) {
    if (IsOscBundle(el, n)) {
      MYOFACE_RETURN_IF_ERROR(DecodeBundle(el, n, depth + 1, out));
    } else {
      MYOFACE_RETURN_IF_ERROR(DecodeMessage(el, n, out));
    }
  }
  if (b.error() != nullptr) return BAD("vmc: malformed OSC: %s", b.error());
  return Status::Ok();
}

}  // namespace

float VmcDatagram::Blend(const char* name, float fallback) const {
  for (int i = 0; i < num_blend; ++i) {
    if (std::strcmp(blend_name[i], name) == 0) return blend_value[i];
  }
  return fallback;
}

Status DecodeVmc(const uint8_t* data, std::size_t size, VmcDatagram* out) {
  *out = VmcDatagram{};
  if (data == nullptr || size == 0) return BAD("vmc: empty datagram");
  if (size % 4 != 0 || size > 65536)
    return BAD("vmc: datagram size %zu is not a multiple of 4 (or above 64 KiB)", size);
  // The whole datagram's framing first: every size word, string and argument checked,
  // bundles at most kMaxBundleDepth deep, before any message is decoded.
  const char* why = "";
  if (!CheckOscPacket(data, size, kMaxBundleDepth, &why)) return BAD("vmc: malformed OSC: %s", why);
  if (IsOscBundle(data, size)) {
    MYOFACE_RETURN_IF_ERROR(DecodeBundle(data, size, 1, out));
  } else {
    MYOFACE_RETURN_IF_ERROR(DecodeMessage(data, size, out));
  }
  return Status::Ok();
}

}  // namespace myoface::sinks

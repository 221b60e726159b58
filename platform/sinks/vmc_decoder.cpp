// VMC decoder: walks the bundle tree (bounded depth), validates the known addresses.
#include "myoface/platform/sinks/vmc_decoder.h"

#include <cmath>
#include <cstring>

#include <oscpack/osc/OscReceivedElements.h>

#include "osc_read.h"

namespace myoface::sinks {
namespace {

#define BAD(...) Status::Error(StatusCode::kParseError, __VA_ARGS__)
constexpr int kMaxBundleDepth = 4;

Status Floats(osc::ReceivedMessageArgumentIterator& it, int n, float* out, const char* address) {
  for (int i = 0; i < n; ++i, ++it) {
    const float v = it->AsFloatUnchecked();
    if (!std::isfinite(v)) return BAD("vmc: %s argument %d is not finite", address, i);
    out[i] = v;
  }
  return Status::Ok();
}

Status DecodeMessage(const osc::ReceivedMessage& m, VmcDatagram* out) {
  const char* address = m.AddressPattern();
  // oscpack leaves the address null for a zero-length element (the framing allows it).
  if (address == nullptr || address[0] != '/') return BAD("vmc: element without an OSC address");
  const char* tags = osc_read::TagsOrEmpty(m.TypeTags());
  const std::size_t ntags = static_cast<std::size_t>(m.ArgumentCount());
  auto it = m.ArgumentsBegin();
  if (std::strcmp(address, "/VMC/Ext/Blend/Val") == 0) {
    if (std::strcmp(tags, "sf") != 0) return BAD("vmc: /VMC/Ext/Blend/Val type tags \",%.40s\" are not ,sf", tags);
    if (out->num_blend >= kMaxVmcBlendValues) return BAD("vmc: more than %d blend values", kMaxVmcBlendValues);
    const int i = out->num_blend;
    if (!osc_read::CopyName((it++)->AsStringUnchecked(), out->blend_name[i], kMaxNameBytes)) {
      return BAD("vmc: blend shape name longer than %d bytes", kMaxNameBytes - 1);
    }
    MYOFACE_RETURN_IF_ERROR(Floats(it, 1, &out->blend_value[i], address));
    ++out->num_blend;
  } else if (std::strcmp(address, "/VMC/Ext/Blend/Apply") == 0) {
    if (ntags != 0) return BAD("vmc: /VMC/Ext/Blend/Apply has arguments \",%.40s\"", tags);
    out->applied = true;
  } else if (std::strcmp(address, "/VMC/Ext/Bone/Pos") == 0) {
    if (std::strcmp(tags, "sfffffff") != 0) {
      return BAD("vmc: /VMC/Ext/Bone/Pos type tags \",%.40s\" are not ,sfffffff", tags);
    }
    const char* bone = (it++)->AsStringUnchecked();
    if (std::strcmp(bone, "Head") != 0) {
      ++out->other_messages;
      return Status::Ok();
    }
    MYOFACE_RETURN_IF_ERROR(Floats(it, 3, out->head_position, address));
    MYOFACE_RETURN_IF_ERROR(Floats(it, 4, out->head_quat_xyzw, address));
    out->has_head = true;
  } else if (std::strcmp(address, "/VMC/Ext/OK") == 0) {
    if (ntags < 1 || ntags > 4 || !osc_read::AllTags(tags, ntags, 'i')) {
      return BAD("vmc: /VMC/Ext/OK type tags \",%.40s\" are not 1..4 ints", tags);
    }
    out->num_ok_args = static_cast<int>(ntags);
    for (std::size_t i = 0; i < ntags; ++i, ++it) out->ok[i] = it->AsInt32Unchecked();
    out->has_ok = true;
  } else if (std::strcmp(address, "/VMC/Ext/T") == 0) {
    if (std::strcmp(tags, "f") != 0) return BAD("vmc: /VMC/Ext/T type tags \",%.40s\" are not ,f", tags);
    MYOFACE_RETURN_IF_ERROR(Floats(it, 1, &out->time_s, address));
    out->has_time = true;
  } else {
    ++out->other_messages;
  }
  return Status::Ok();
}

Status DecodeBundle(const osc::ReceivedBundle& b, int depth, VmcDatagram* out) {
  if (depth > kMaxBundleDepth) return BAD("vmc: bundles nested deeper than %d", kMaxBundleDepth);
  for (auto el = b.ElementsBegin(); el != b.ElementsEnd(); ++el) {
    if (el->IsBundle()) {
      MYOFACE_RETURN_IF_ERROR(DecodeBundle(osc::ReceivedBundle(*el), depth + 1, out));
    } else {
      MYOFACE_RETURN_IF_ERROR(DecodeMessage(osc::ReceivedMessage(*el), out));
    }
  }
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
  if (size % 4 != 0 || size > 65536) return BAD("vmc: datagram size %zu is not a multiple of 4 (or above 64 KiB)", size);
  if (!osc_read::BundleFramingOk(data, size, kMaxBundleDepth)) {
    return BAD("vmc: bundle element sizes do not add up (negative, unaligned or too long), "
               "or bundles nested deeper than %d", kMaxBundleDepth);
  }
  try {
    osc::ReceivedPacket packet(reinterpret_cast<const char*>(data), static_cast<osc::osc_bundle_element_size_t>(size));
    if (packet.IsBundle()) {
      MYOFACE_RETURN_IF_ERROR(DecodeBundle(osc::ReceivedBundle(packet), 1, out));
    } else {
      MYOFACE_RETURN_IF_ERROR(DecodeMessage(osc::ReceivedMessage(packet), out));
    }
  } catch (const osc::Exception& e) {
    return BAD("vmc: malformed OSC: %s", e.what());
  }
  return Status::Ok();
}

}  // namespace myoface::sinks

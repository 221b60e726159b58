#pragma once
// VMC decoder: reads the marionette-side view of a VMC datagram (a message or a bundle,
// nested up to 4 deep). Hostile input is bounds-checked and rejected with a reason.
#include <cstddef>
#include <cstdint>

#include "myoface/core/limits.h"
#include "myoface/core/status.h"

namespace myoface::sinks {

/// Blend values one datagram may carry.
constexpr int kMaxVmcBlendValues = 64;

/// What one VMC datagram carried.
struct VmcDatagram {
  bool has_ok = false;
  int num_ok_args = 0;
  int32_t ok[4] = {};  ///< loaded, calibration state, calibration mode, tracking status.
  bool has_time = false;
  float time_s = 0;
  bool has_head = false;
  float head_position[3] = {};  ///< metres, Unity frame.
  float head_quat_xyzw[4] = {0, 0, 0, 1};
  int num_blend = 0;
  char blend_name[kMaxVmcBlendValues][kMaxNameBytes] = {};
  float blend_value[kMaxVmcBlendValues] = {};
  bool applied = false;    ///< /VMC/Ext/Blend/Apply seen.
  int other_messages = 0;  ///< Valid OSC messages with other addresses (other bones...).

  /// The value of blend shape `name`, or `fallback` when absent.
  float Blend(const char* name, float fallback = -1.0f) const;
};

/// Decodes one datagram. kParseError with the reason on malformed OSC, wrong type tags on
/// a known address, non-finite floats, more than kMaxVmcBlendValues values or over-long names.
Status DecodeVmc(const uint8_t* data, std::size_t size, VmcDatagram* out);

}  // namespace myoface::sinks

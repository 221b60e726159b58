#pragma once
// Protocol: which wire format a UDP stream speaks. One enum shared by the encoders, the
// sender configuration, `myoface run --protocol` and `myoface receive --protocol`.
#include <cstdint>

namespace myoface::sinks {

/// The three wire formats (see docs/protocol.md).
enum class Protocol : uint8_t {
  kMyoface = 0,   ///< Our own OSC schema: /myoface/* bundles.
  kVmc,           ///< VMC protocol (OSC), VRM 0.x blend shapes + head bone.
  kOpenSeeFace,   ///< OpenSeeFace's binary tracking packet (1 785 bytes per face).
  kIFacialMocap,  ///< The iFacialMocap app's text datagram (ARKit-52 values, head, eyes).
};

/// "myoface", "vmc", "openseeface" or "ifacialmocap".
const char* ProtocolName(Protocol p);

/// Parses a protocol name (exact, lower case); false if unknown.
bool ParseProtocol(const char* name, Protocol* out);

/// The port receivers of that protocol listen on by default (myoface 9000, VMC 39539,
/// OpenSeeFace 11573, iFacialMocap 49983).
uint16_t DefaultPort(Protocol p);

}  // namespace myoface::sinks

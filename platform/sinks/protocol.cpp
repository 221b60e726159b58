#include "myoface/platform/sinks/protocol.h"

#include <cstring>
#include <initializer_list>

namespace myoface::sinks {

const char* ProtocolName(Protocol p) {
  switch (p) {
    case Protocol::kMyoface:
      return "myoface";
    case Protocol::kVmc:
      return "vmc";
    case Protocol::kOpenSeeFace:
      return "openseeface";
    case Protocol::kIFacialMocap:
      return "ifacialmocap";
  }
  return "unknown";
}

bool ParseProtocol(const char* name, Protocol* out) {
  if (name == nullptr) return false;
  for (Protocol p :
       {Protocol::kMyoface, Protocol::kVmc, Protocol::kOpenSeeFace, Protocol::kIFacialMocap}) {
    if (std::strcmp(name, ProtocolName(p)) == 0) {
      *out = p;
      return true;
    }
  }
  return false;
}

uint16_t DefaultPort(Protocol p) {
  switch (p) {
    case Protocol::kMyoface:
      return 9000;
    case Protocol::kVmc:
      return 39539;
    case Protocol::kOpenSeeFace:
      return 11573;
    case Protocol::kIFacialMocap:
      return 49983;
  }
  return 0;
}

}  // namespace myoface::sinks

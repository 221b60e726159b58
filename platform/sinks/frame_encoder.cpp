#include "myoface/platform/sinks/frame_encoder.h"

#include "myoface/platform/sinks/ifacialmocap_encoder.h"
#include "myoface/platform/sinks/myoface_encoder.h"
#include "myoface/platform/sinks/openseeface_encoder.h"
#include "myoface/platform/sinks/vmc_encoder.h"

namespace myoface::sinks {

std::unique_ptr<FrameEncoder> CreateEncoder(Protocol protocol) {
  switch (protocol) {
    case Protocol::kMyoface:
      return std::make_unique<MyofaceEncoder>();
    case Protocol::kVmc:
      return std::make_unique<VmcEncoder>();
    case Protocol::kOpenSeeFace:
      return std::make_unique<OpenSeeFaceEncoder>();
    case Protocol::kIFacialMocap:
      return std::make_unique<IFacialMocapEncoder>();
  }
  return nullptr;
}

}  // namespace myoface::sinks

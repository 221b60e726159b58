#pragma once
// OpenSeeFaceEncoder: fills an OpenSeeFaceFace from our state and serialises it.
// How each field and each of the 14 features is derived: OpenSeeFaceFaceFrom and
// docs/protocol.md.
#include "myoface/platform/sinks/frame_encoder.h"
#include "myoface/platform/sinks/openseeface_packet.h"

namespace myoface::sinks {

/// Converts one frame to the packet's fields (face id 0). Non-finite inputs become 0 and
/// are counted in *nonfinite (may be null).
void OpenSeeFaceFaceFrom(const StreamFrame& frame, OpenSeeFaceFace* face, int* nonfinite);

/// Encoder of the `openseeface` protocol: one 1 785-byte datagram per frame.
class OpenSeeFaceEncoder final : public FrameEncoder {
 public:
  Status Init(const StreamNames& names, const EncoderOptions& options) override;
  Status Encode(const StreamFrame& frame, DatagramBatch* out) override;
  Protocol protocol() const override { return Protocol::kOpenSeeFace; }

 private:
  StreamNames names_;
  OpenSeeFaceFace face_;  ///< Scratch, kept here so Encode uses no large stack frame.
};

}  // namespace myoface::sinks

#pragma once
// VmcEncoder: the VMC protocol (OSC over UDP, default port 39539), as the performer
// side would send it to a marionette (VSeeFace, VMC-compatible apps). One bundle per
// frame: /VMC/Ext/OK, /VMC/Ext/T, /VMC/Ext/Bone/Pos "Head", 12 x /VMC/Ext/Blend/Val,
// /VMC/Ext/Blend/Apply. The blend-shape mapping is VmcBlendShapesFrom (docs/protocol.md).
#include "myoface/platform/sinks/frame_encoder.h"

namespace myoface::sinks {

/// The VRM 0.x preset blend shapes we drive, in the order they are sent.
constexpr int kNumVmcBlendShapes = 12;
/// Their names on the wire: Joy, Angry, Sorrow, Fun, Surprised, A, I, U, E, O, Blink_L, Blink_R.
extern const char* const kVmcBlendShapeNames[kNumVmcBlendShapes];

/// Indices of the rig expressions the VRM emotion presets come from (-1: none).
struct VmcExpressionMap {
  int joy = -1, angry = -1, sorrow = -1, fun = -1, surprised = -1;
};

/// Finds the rig expressions by name: joy <- "happiness"/"joy"/"happy", angry <-
/// "anger"/"angry", sorrow <- "sadness"/"sorrow"/"sad", fun <- "fun", surprised <-
/// "surprise"/"surprised".
VmcExpressionMap MapVmcExpressions(const StreamNames& names);

/// The 12 preset values in 0..1 for one state (non-finite inputs count as 0).
void VmcBlendShapesFrom(const FaceState& state, const VmcExpressionMap& map,
                        float out[kNumVmcBlendShapes]);

/// Encoder of the `vmc` protocol.
class VmcEncoder final : public FrameEncoder {
 public:
  Status Init(const StreamNames& names, const EncoderOptions& options) override;
  Status Encode(const StreamFrame& frame, DatagramBatch* out) override;
  Protocol protocol() const override { return Protocol::kVmc; }

 private:
  StreamNames names_;
  VmcExpressionMap map_;
  EncoderOptions options_;
};

}  // namespace myoface::sinks

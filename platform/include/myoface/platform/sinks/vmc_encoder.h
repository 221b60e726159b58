#pragma once
// VmcEncoder: the VMC protocol (OSC over UDP, default port 39539), as a performer sends
// it to a marionette (EVMC4U, VSeeFace, VNyan, Warudo). Per frame: /VMC/Ext/OK,
// /VMC/Ext/T, optionally /VMC/Ext/Root/Pos, /VMC/Ext/Bone/Pos "Head" (and "LeftEye" /
// "RightEye" when the eyes have a gaze), /VMC/Ext/Blend/Val for every name of the chosen
// set (VRM 0.x, VRM 1.0 or ARKit-52: EncoderOptions::vmc_names), /VMC/Ext/Blend/Apply.
// The values come from the retargeting (retarget.h); this file only serialises them.
#include "myoface/platform/sinks/frame_encoder.h"

namespace myoface::sinks {

/// Encoder of the `vmc` protocol. The VRM sets fit one bundle; ARKit-52's 52 values do
/// not fit one 1 400-byte datagram, so they continue in further bundles of the same
/// frame, /VMC/Ext/Blend/Apply last (receivers apply the values they hold at Apply).
class VmcEncoder final : public FrameEncoder {
 public:
  Status Init(const StreamNames& names, const EncoderOptions& options) override;
  Status Encode(const StreamFrame& frame, DatagramBatch* out) override;
  Protocol protocol() const override { return Protocol::kVmc; }

 private:
  StreamNames names_;
  EncoderOptions options_;
  Retargeter retarget_;
  ReceiverValues values_;
};

}  // namespace myoface::sinks

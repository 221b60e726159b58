#pragma once
// IFacialMocapEncoder: the text datagram the iFacialMocap phone app sends (UDP, its
// port 49983), so receivers that take iFacialMocap (VSeeFace, VNyan, Warudo,
// VMagicMirror) can take this board in its place:
//   name-value|name-value|...|=head#x,y,z|rightEye#x,y,z|leftEye#x,y,z|
// names are ARKit's with a side suffix "_L"/"_R" instead of "Left"/"Right" (eyeBlink_L);
// values are integers 0..100; rotations are Euler angles in degrees (Unity's order, as
// receivers apply them with Quaternion.Euler). The values come from the retargeting.
#include "myoface/platform/sinks/frame_encoder.h"

namespace myoface::sinks {

/// iFacialMocap's name of ARKit shape s ("eyeBlink_L", "jawOpen", "mouthLeft").
const char* IFacialMocapShapeName(int s);

/// Unity's Euler angles (degrees, x then y then z as Quaternion.Euler takes them: the
/// rotation is Ry(y) * Rx(x) * Rz(z)) of a unit quaternion (x, y, z, w).
void UnityEulerDegrees(const float q_xyzw[4], float out[3]);

/// Encoder of the `ifacialmocap` protocol: one ASCII datagram per frame with a face.
class IFacialMocapEncoder final : public FrameEncoder {
 public:
  Status Init(const StreamNames& names, const EncoderOptions& options) override;
  Status Encode(const StreamFrame& frame, DatagramBatch* out) override;
  Protocol protocol() const override { return Protocol::kIFacialMocap; }

 private:
  StreamNames names_;
  Retargeter retarget_;
  ReceiverValues values_;
};

}  // namespace myoface::sinks

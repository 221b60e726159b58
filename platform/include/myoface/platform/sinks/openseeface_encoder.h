#pragma once
// OpenSeeFaceEncoder: our frame as OpenSeeFace's facetracker.py would send it, field by
// field in its frames, units, order and signs (docs/protocol.md, "openseeface").
#include "myoface/platform/sinks/frame_encoder.h"
#include "myoface/platform/sinks/openseeface_packet.h"
#include "myoface/platform/sinks/retarget.h"

namespace myoface::sinks {

/// OpenSeeFace's point k (0..65) is iBUG-68 point kOsfToIbug[k]: iBUG without the inner
/// mouth corners 60 and 64; its mouth runs 48-52 upper outer lip (iBUG 49-53), 53-57 lower
/// outer lip (55-59), 58 right corner (48), 59-61 upper inner lip (61-63), 62 left corner
/// (54), 63-65 lower inner lip (65-67). 66/67 are the right/left pupils, 68/69 (3D only)
/// the right/left eyeball centres.
extern const int kOsfToIbug[66];

/// OpenSeeFace's own 3D face model's sizes the packet's 3D points and translation are in
/// (tracker.py face_3d; 1 unit is about 15 cm): outer eye corners 36-45, and the nose
/// bridge segments and eye/face widths its normalize_pts3d scales to.
constexpr float kOsfOuterCanthi = 0.631810392f;

/// Converts one frame to the packet's fields (face id 0). Non-finite inputs become 0 and
/// are counted in *nonfinite (may be null). `time` is the time to send.
void OpenSeeFaceFaceFrom(const StreamFrame& frame, const ReceiverValues& values, double time,
                         OpenSeeFaceFace* face, int* nonfinite);

/// OpenSeeFace's quaternion of a rotation matrix (tracker.py matrix_to_quaternion, its
/// component order and convention), m row-major.
void OsfMatrixToQuaternion(const double m[9], float out[4]);
/// cv2.RQDecomp3x3's Euler angles (degrees) of a rotation matrix, m row-major.
void OsfRqDecompEuler(const double m[9], float out[3]);

/// Encoder of the `openseeface` protocol: one 1 785-byte datagram per frame with a face
/// (none when the frame has no face to show, as facetracker.py sends nothing then).
class OpenSeeFaceEncoder final : public FrameEncoder {
 public:
  Status Init(const StreamNames& names, const EncoderOptions& options) override;
  Status Encode(const StreamFrame& frame, DatagramBatch* out) override;
  Protocol protocol() const override { return Protocol::kOpenSeeFace; }

 private:
  StreamNames names_;
  Retargeter retarget_;
  ReceiverValues values_;
  OpenSeeFaceFace face_;  ///< Scratch, kept here so Encode uses no large stack frame.
  // Receivers take a packet only if its time is later than the last one's: the time
  // sent is the frame's clock plus an offset that grows whenever that clock steps back.
  bool sent_any_ = false;
  double last_time_ = 0, last_gap_ = 1.0 / 30.0, time_offset_ = 0;
};

}  // namespace myoface::sinks

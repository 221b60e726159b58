#pragma once
// FrameEncoder: turns one StreamFrame into the datagrams of one protocol.
// Init (may allocate, validates names) -> Encode per frame (never allocates, never
// writes NaN/Inf: non-finite inputs become 0 and are counted in the batch).
#include <cstdint>
#include <memory>

#include "myoface/core/status.h"
#include "myoface/platform/sinks/datagram_batch.h"
#include "myoface/platform/sinks/protocol.h"
#include "myoface/platform/sinks/retarget.h"
#include "myoface/runtime/stream_frame.h"

namespace myoface::sinks {

/// Options common to the encoders (each uses the ones that apply to it).
struct EncoderOptions {
  /// myoface: send /myoface/muscle_names + /myoface/expression_names on the first frame
  /// and then every this many frames (0: only on the first frame).
  int names_every_n_frames = 100;
  /// myoface: also send /myoface/landmarks datagrams.
  bool send_landmarks = false;
  /// myoface: /myoface/muscles as c / far bound of each muscle's range (1 = the far
  /// bound, the glTF morph weight; flag kFlagNormalised); needs the ranges in StreamNames.
  bool normalised_contractions = false;
  /// vmc: metres per rig model unit for the head position (rigs are in mm: 0.001).
  float vmc_metres_per_model_unit = 0.001f;
  /// vmc: which blend-shape names the avatar has (VRM 0.x presets, VRM 1.0, ARKit-52).
  VmcNames vmc_names = VmcNames::kVrm0;
  /// vmc: also send the head's offset in the image as /VMC/Ext/Root/Pos (moves the
  /// whole avatar; receivers apply it only with root synchronisation on).
  bool vmc_root_position = false;
  /// vmc: the Head bone's local position sent with its rotation (metres, Unity frame).
  /// Receivers that apply bone positions (EVMC4U's default) put the head there relative
  /// to the neck, so it must be the avatar's own offset, not the face's image position;
  /// 0.1 m up is a typical VRM neck-to-head offset.
  float vmc_head_local_position[3] = {0.0f, 0.1f, 0.0f};
  /// vmc: the RightEye bone's local position (the LeftEye one mirrors x), metres.
  float vmc_eye_local_position[3] = {0.032f, 0.065f, 0.055f};
};

/// Interface of the three protocol encoders.
class FrameEncoder {
 public:
  virtual ~FrameEncoder() = default;
  /// Checks the names against the fixed capacities and keeps the pointers.
  virtual Status Init(const StreamNames& names, const EncoderOptions& options) = 0;
  /// Encodes one frame into `out` (cleared first). Fails only on a bad frame (null
  /// state, counts above the names given at init); never allocates.
  virtual Status Encode(const StreamFrame& frame, DatagramBatch* out) = 0;
  /// Which protocol this encoder speaks.
  virtual Protocol protocol() const = 0;
};

/// Creates the encoder for `protocol` (allocates: init phase only).
std::unique_ptr<FrameEncoder> CreateEncoder(Protocol protocol);

}  // namespace myoface::sinks

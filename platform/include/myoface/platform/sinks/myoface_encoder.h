#pragma once
// MyofaceEncoder: our own OSC schema (myoface_schema.h, docs/protocol.md).
// Per frame: one bundle with /myoface/frame, pose, muscles, expression, au, eyes_jaw
// (fits kSafeDatagramBytes for every size within limits.h); then, when due, bundles of
// muscle/expression names, and optionally landmark bundles, each starting with its own
// /myoface/frame so a receiver can match them to the frame.
#include "myoface/platform/sinks/frame_encoder.h"

namespace myoface::sinks {

/// Encoder of the `myoface` protocol.
class MyofaceEncoder final : public FrameEncoder {
 public:
  Status Init(const StreamNames& names, const EncoderOptions& options) override;
  Status Encode(const StreamFrame& frame, DatagramBatch* out) override;
  Protocol protocol() const override { return Protocol::kMyoface; }

 private:
  StreamNames names_;
  EncoderOptions options_;
  uint32_t sequence_ = 0;  ///< Frames encoded so far; first frame is 0.
  Retargeter retarget_;    ///< For /myoface/arkit when the frame carries no ReceiverValues.
  ReceiverValues values_;
  float far_[kMaxMuscles] = {};  ///< Far bound of each range (normalised_contractions).
};

}  // namespace myoface::sinks

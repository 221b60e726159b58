#pragma once
// FrameStage: a per-frame step between the solver and the sinks that adds derived values
// to the StreamFrame, computed once for every sink (the receivers' retargeting,
// platform/sinks/retarget.h). Same contract as a sink: sized at init, no allocation and
// no blocking in Process(), called on the emitting thread only.
#include "myoface/runtime/stream_frame.h"

namespace myoface {

/// One stage before the sinks.
class FrameStage {
 public:
  virtual ~FrameStage() = default;
  /// Adds this stage's values to `frame` (e.g. sets frame->receiver); the values must stay
  /// valid until the next Process() call.
  virtual void Process(StreamFrame* frame) = 0;
};

}  // namespace myoface

#include "myoface/core/face_state.h"

namespace myoface {

const char* InvalidReasonName(InvalidReason r) {
  switch (r) {
    case InvalidReason::kNone:
      return "none";
    case InvalidReason::kNoFace:
      return "no face";
    case InvalidReason::kNonFiniteLandmarks:
      return "non-finite landmarks";
    case InvalidReason::kTooFewLandmarks:
      return "too few landmarks";
    case InvalidReason::kDegenerateLandmarks:
      return "degenerate landmarks";
    case InvalidReason::kCountMismatch:
      return "landmark count mismatch";
    case InvalidReason::kSolverFailed:
      return "solver failed";
  }
  return "unknown";
}

}  // namespace myoface

#include "myoface/runtime/muscle_kind.h"

namespace myoface {

const char* MuscleKindName(MuscleKind kind) {
  switch (kind) {
    case MuscleKind::kLinear:
      return "linear";
    case MuscleKind::kRadial:
      return "radial";
    case MuscleKind::kGeoface:
      return "geoface";
    case MuscleKind::kSphincter:
      return "sphincter";
    case MuscleKind::kRotation:
      return "rotation";
  }
  return "unknown";
}

}  // namespace myoface

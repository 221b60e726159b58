#pragma once
// The guard that keeps NaN/Inf off the wire: every float an encoder writes goes
// through Finite(), which substitutes 0 and counts the substitution. Internal.
#include <cmath>

#include "myoface/core/face_state.h"

namespace myoface::sinks {

/// v if finite, else 0 with ++*count.
inline float Finite(float v, int* count) {
  if (std::isfinite(v)) return v;
  ++*count;
  return 0.0f;
}
inline double Finite(double v, int* count) {
  if (std::isfinite(v)) return v;
  ++*count;
  return 0.0;
}

/// Intensity of FACS action unit `au` in the state (0 when absent or non-finite).
inline float AuIntensity(const FaceState& s, int au) {
  int n = s.num_action_units < 0
              ? 0
              : (s.num_action_units > kMaxActionUnits ? kMaxActionUnits : s.num_action_units);
  for (int i = 0; i < n; ++i) {
    if (s.au_number[i] == au) return std::isfinite(s.au_intensity[i]) ? s.au_intensity[i] : 0.0f;
  }
  return 0.0f;
}

/// Clamps to [lo, hi]; NaN -> lo.
inline float Clamp(float v, float lo, float hi) {
  if (!(v >= lo)) return lo;
  return v > hi ? hi : v;
}

}  // namespace myoface::sinks

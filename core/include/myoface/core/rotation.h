#pragma once
// Rodrigues' rotation, once. The deformer (which poses the mesh), the solver binding
// (which poses the feature points and differentiates them) and RotatePoint must rotate
// by exactly the same matrix, or the solver fits a face the renderer does not draw; they
// all take it from here. Float, element by element in one fixed order, so the result
// does not depend on who calls it.
#include <cmath>

namespace myoface {

/// Row-major rotation matrix `r` about the unit axis `k` by `angle_rad` (right-handed):
/// R = cos t I + (1 - cos t) k k^T + sin t [k]x, each element formed as
/// c + k_a k_a v on the diagonal and k_a k_b v -+ k_c s off it (v = 1 - c).
inline void RotationMatrix(const float k[3], float angle_rad, float r[9]) {
  const float c = std::cos(angle_rad), s = std::sin(angle_rad), v = 1.0f - c;
  r[0] = c + k[0] * k[0] * v;
  r[1] = k[0] * k[1] * v - k[2] * s;
  r[2] = k[0] * k[2] * v + k[1] * s;
  r[3] = k[1] * k[0] * v + k[2] * s;
  r[4] = c + k[1] * k[1] * v;
  r[5] = k[1] * k[2] * v - k[0] * s;
  r[6] = k[2] * k[0] * v - k[1] * s;
  r[7] = k[2] * k[1] * v + k[0] * s;
  r[8] = c + k[2] * k[2] * v;
}

/// out = pivot + R (p - pivot) for a row-major `r`, each row summed left to right and
/// the pivot added last. `out` may alias `p`.
inline void RotateAboutPivot(const float r[9], const float pivot[3], const float p[3],
                             float out[3]) {
  const float v[3] = {p[0] - pivot[0], p[1] - pivot[1], p[2] - pivot[2]};
  float rv[3];
  for (int a = 0; a < 3; ++a) rv[a] = r[3 * a] * v[0] + r[3 * a + 1] * v[1] + r[3 * a + 2] * v[2];
  for (int a = 0; a < 3; ++a) out[a] = pivot[a] + rv[a];
}

}  // namespace myoface

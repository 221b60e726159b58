#pragma once
// The few UnityEngine types and operations the receivers' C# code uses, as Unity defines
// them (Quaternion x, y, z, w; operator* the Hamilton product; left-handed axes: x right,
// y up, z forward). Test-only: the decoders written from OpenSee.cs and ExternalReceiver.cs
// need them to reproduce what those receivers compute.
#include <cmath>

namespace myoface::sinks::test::unity {

struct Vector3 {
  float x = 0, y = 0, z = 0;
};
struct Vector2 {
  float x = 0, y = 0;
};
struct Quaternion {
  float x = 0, y = 0, z = 0, w = 1;
};

inline Quaternion Mul(const Quaternion& a, const Quaternion& b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z,
      a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
/// Quaternion.Inverse (conjugate over the squared norm).
inline Quaternion Inverse(const Quaternion& q) {
  const float n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  return {-q.x / n, -q.y / n, -q.z / n, q.w / n};
}
/// Quaternion * Vector3.
inline Vector3 Rotate(const Quaternion& q, const Vector3& v) {
  const Quaternion p{v.x, v.y, v.z, 0};
  const Quaternion r = Mul(Mul(q, p), Inverse(q));
  return {r.x, r.y, r.z};
}
/// Quaternion.Angle, degrees.
inline float Angle(const Quaternion& a, const Quaternion& b) {
  const float na = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z + a.w * a.w);
  const float nb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z + b.w * b.w);
  float d = std::fabs(a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w) / (na * nb);
  if (d > 1) d = 1;
  return 2.0f * std::acos(d) * 57.29577951308232f;
}
/// Quaternion.AngleAxis(angle degrees, axis).
inline Quaternion AngleAxis(float deg, Vector3 axis) {
  const float n = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
  const float h = deg * 0.5f / 57.29577951308232f;
  const float s = std::sin(h) / n;
  return {axis.x * s, axis.y * s, axis.z * s, std::cos(h)};
}

}  // namespace myoface::sinks::test::unity
